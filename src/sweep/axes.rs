//! The points of a sweep: the grid axes' values combined as a product (the first axis varies
//! slowest), each grid point run with every draw of the random axes.
//!
//! Run `i` is grid point `i / samples` with draw `i % samples`. The draws are made once, up
//! front, from the sweep's seed, so that a run's values depend on its index only: the same on
//! any thread, in any shard.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal as NormalDist};

use super::spec::{AxisSection, Range, Spaced, SweepSpec, MAX_RUNS};
use crate::error::Result;

/// How one axis chooses its values.
#[derive(Clone, Debug, PartialEq)]
pub enum Choice {
    /// Given values (a list, a linspace or a logspace).
    Grid(Vec<toml::Value>),
    /// Drawn, `samples` times.
    Random(Dist),
}

/// A random axis' distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    Uniform(f64, f64),
    Normal(f64, f64),
    LogUniform(f64, f64),
    Latin(f64, f64),
}

/// One axis: its key, its values, and whether they scale the base value.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub choice: Choice,
    pub relative: bool,
}

/// Every point of a sweep.
#[derive(Clone, Debug)]
pub struct Points {
    pub axes: Vec<Axis>,
    /// Draws of the random axes (1 when there are none).
    pub samples: usize,
    grid_len: usize,
    /// `draws[s][k]`: draw `s` of the k-th random axis.
    draws: Vec<Vec<f64>>,
}

impl Points {
    /// The axes of a sweep file, checked, with the random axes drawn from its seed.
    pub fn of(spec: &SweepSpec) -> Result<Self> {
        let axes = spec
            .file
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| axis(spec, i, a))
            .collect::<Result<Vec<Axis>>>()?;
        let random: Vec<Dist> = axes
            .iter()
            .filter_map(|a| match a.choice {
                Choice::Random(d) => Some(d),
                Choice::Grid(_) => None,
            })
            .collect();
        let samples =
            match (spec.file.sweep.samples, random.is_empty()) {
                (Some(0), _) => {
                    return Err(spec.error(
                        &["sweep", "samples"],
                        "samples = 0 runs nothing",
                        "give the number of draws, e.g. samples = 200",
                    ))
                }
                (Some(n), false) => n,
                (None, false) => {
                    return Err(spec.error(
                        &["sweep"],
                        "random axes need a number of draws",
                        "add samples = N to [sweep]",
                    ))
                }
                (Some(_), true) => return Err(spec.error(
                    &["sweep", "samples"],
                    "samples counts the draws of random axes, and this sweep has none",
                    "drop samples, or make an axis random (uniform, normal, log_uniform, latin)",
                )),
                (None, true) => 1,
            };
        let grid_len = axes
            .iter()
            .filter_map(|a| match &a.choice {
                Choice::Grid(v) => Some(v.len()),
                Choice::Random(_) => None,
            })
            .try_fold(1usize, |n, k| n.checked_mul(k))
            .and_then(|n| n.checked_mul(samples))
            .filter(|n| *n <= MAX_RUNS)
            .map(|n| n / samples)
            .ok_or_else(|| {
                spec.error(
                    &["axis"],
                    format!("the sweep has more than {MAX_RUNS} runs"),
                    "coarsen the grid or draw fewer samples, or split the study into several sweeps",
                )
            })?;
        let draws = draw(&random, samples, spec.file.sweep.seed);
        Ok(Self {
            axes,
            samples,
            grid_len,
            draws,
        })
    }

    /// Runs in the sweep.
    pub fn len(&self) -> usize {
        self.grid_len * self.samples
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of run `i`, one per axis in axis order.
    pub fn values(&self, i: usize) -> Vec<toml::Value> {
        let (mut g, s) = (i / self.samples, i % self.samples);
        let mut grid: Vec<toml::Value> = Vec::new();
        for a in self.axes.iter().rev() {
            if let Choice::Grid(v) = &a.choice {
                grid.push(v[g % v.len()].clone());
                g /= v.len();
            }
        }
        let mut drawn = self.draws[s].iter();
        self.axes
            .iter()
            .map(|a| match a.choice {
                Choice::Grid(_) => grid.pop().expect("one value per grid axis"),
                Choice::Random(_) => {
                    toml::Value::Float(*drawn.next().expect("one draw per random axis"))
                }
            })
            .collect()
    }

    /// Whether the sweep is a 2-D grid (a region map): two grid axes, no random ones.
    pub fn map_axes(&self) -> Option<(&[toml::Value], &[toml::Value])> {
        match self.axes.as_slice() {
            [Axis {
                choice: Choice::Grid(a),
                ..
            }, Axis {
                choice: Choice::Grid(b),
                ..
            }] => Some((a, b)),
            _ => None,
        }
    }
}

/// One `[[axis]]` checked: exactly one value form, sane ranges.
fn axis(spec: &SweepSpec, i: usize, a: &AxisSection) -> Result<Axis> {
    let at = |form: &str| -> Vec<String> { vec!["axis".into(), i.to_string(), form.into()] };
    let bad = |form: &str, message: String, help: &str| {
        let keys = at(form);
        let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
        spec.error(&keys, message, help)
    };
    let forms = [
        a.values.is_some(),
        a.linspace.is_some(),
        a.logspace.is_some(),
        a.uniform.is_some(),
        a.normal.is_some(),
        a.log_uniform.is_some(),
        a.latin.is_some(),
    ];
    if forms.iter().filter(|f| **f).count() != 1 {
        return Err(bad("key", format!("axis `{}` needs exactly one of values, linspace, logspace, uniform, normal, log_uniform, latin", a.key), "for example linspace = { from = -1.0, to = 1.0, n = 21 } or uniform = { low = 0.7, high = 1.3 }"));
    }
    let choice = if let Some(v) = &a.values {
        if v.is_empty() {
            return Err(bad(
                "values",
                format!("axis `{}` has no values", a.key),
                "list at least one value",
            ));
        }
        Choice::Grid(v.clone())
    } else if let Some(s) = a.linspace {
        Choice::Grid(
            spaced(s, false).map_err(|m| bad("linspace", m, "n ≥ 1 values; n = 1 gives `from`"))?,
        )
    } else if let Some(s) = a.logspace {
        Choice::Grid(spaced(s, true).map_err(|m| bad("logspace", m, "from and to > 0, n ≥ 1"))?)
    } else {
        let (form, dist) = random(a);
        check_dist(dist)
            .map_err(|m| bad(form, m, "low < high (both > 0 for log_uniform); std ≥ 0"))?;
        Choice::Random(dist)
    };
    Ok(Axis {
        key: a.key.clone(),
        choice,
        relative: a.relative,
    })
}

/// The random form an axis uses (called once exactly one form is known to be given).
fn random(a: &AxisSection) -> (&'static str, Dist) {
    let r = |r: Range| (r.low, r.high);
    if let Some(u) = a.uniform {
        ("uniform", Dist::Uniform(r(u).0, r(u).1))
    } else if let Some(n) = a.normal {
        ("normal", Dist::Normal(n.mean, n.std))
    } else if let Some(u) = a.log_uniform {
        ("log_uniform", Dist::LogUniform(u.low, u.high))
    } else {
        let u = a.latin.expect("one form given");
        ("latin", Dist::Latin(u.low, u.high))
    }
}

fn check_dist(d: Dist) -> std::result::Result<(), String> {
    match d {
        Dist::Uniform(lo, hi) | Dist::Latin(lo, hi) if lo < hi => Ok(()),
        Dist::LogUniform(lo, hi) if 0.0 < lo && lo < hi => Ok(()),
        Dist::Normal(_, std) if std >= 0.0 => Ok(()),
        Dist::Normal(_, std) => Err(format!("a standard deviation of {std} is negative")),
        Dist::Uniform(lo, hi) | Dist::Latin(lo, hi) | Dist::LogUniform(lo, hi) => {
            Err(format!("the range [{lo}, {hi}) is empty or not positive"))
        }
    }
}

/// `n` values from `from` to `to`, evenly spaced (in log if `log`).
fn spaced(s: Spaced, log: bool) -> std::result::Result<Vec<toml::Value>, String> {
    if s.n == 0 || s.n > MAX_RUNS {
        return Err(format!("n = {} values", s.n));
    }
    if log && !(s.from > 0.0 && s.to > 0.0) {
        return Err(format!(
            "a logspace from {} to {} crosses zero",
            s.from, s.to
        ));
    }
    let (a, b) = if log {
        (s.from.ln(), s.to.ln())
    } else {
        (s.from, s.to)
    };
    Ok((0..s.n)
        .map(|k| {
            // The ends exactly as written; between them a + k·(b − a)/(n − 1) (in log if `log`).
            let v = match k {
                0 => s.from,
                k if k + 1 == s.n => s.to,
                k => {
                    let x = a + (b - a) * k as f64 / (s.n - 1) as f64;
                    if log {
                        x.exp()
                    } else {
                        x
                    }
                }
            };
            toml::Value::Float(v)
        })
        .collect())
}

/// `samples` draws of every random axis from `seed` (draw by draw, axis by axis; a Latin axis'
/// stratum permutation is drawn first).
fn draw(dists: &[Dist], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let strata: Vec<Vec<usize>> = dists
        .iter()
        .map(|d| match d {
            Dist::Latin(..) => permutation(&mut rng, samples),
            _ => Vec::new(),
        })
        .collect();
    (0..samples)
        .map(|s| {
            dists
                .iter()
                .zip(&strata)
                .map(|(d, strata)| sample(&mut rng, *d, s, strata, samples))
                .collect()
        })
        .collect()
}

fn sample(rng: &mut ChaCha8Rng, d: Dist, s: usize, strata: &[usize], n: usize) -> f64 {
    let u: f64 = rng.random();
    match d {
        Dist::Uniform(lo, hi) => lo + (hi - lo) * u,
        Dist::LogUniform(lo, hi) => (lo.ln() + (hi.ln() - lo.ln()) * u).exp(),
        Dist::Latin(lo, hi) => lo + (hi - lo) * (strata[s] as f64 + u) / n as f64,
        Dist::Normal(mean, std) => match NormalDist::new(mean, std) {
            Ok(nd) => nd.sample(rng),
            Err(_) => mean,
        },
    }
}

/// A uniformly random permutation of 0..n (Fisher–Yates).
fn permutation(rng: &mut ChaCha8Rng, n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        p.swap(i, rng.random_range(0..=i));
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floats(v: &[toml::Value]) -> Vec<f64> {
        v.iter().map(|x| x.as_float().unwrap()).collect()
    }

    #[test]
    fn spaced_values_keep_their_ends_exactly() {
        let lin = spaced(
            Spaced {
                from: -1.5,
                to: 1.5,
                n: 31,
            },
            false,
        )
        .unwrap();
        let lin = floats(&lin);
        assert_eq!((lin[0], lin[30]), (-1.5, 1.5));
        assert!(
            (lin[10] - -0.5).abs() < 1e-15 && lin[15].abs() < 1e-15,
            "{lin:?}"
        );
        let log = floats(
            &spaced(
                Spaced {
                    from: 1e-3,
                    to: 1e-1,
                    n: 5,
                },
                true,
            )
            .unwrap(),
        );
        assert_eq!((log[0], log[4]), (1e-3, 1e-1));
        assert!((log[2] - 1e-2).abs() < 1e-17, "{log:?}");
        assert!(spaced(
            Spaced {
                from: -1.0,
                to: 1.0,
                n: 3
            },
            true
        )
        .is_err());
        assert!(spaced(
            Spaced {
                from: 0.0,
                to: 1.0,
                n: 0
            },
            false
        )
        .is_err());
    }

    #[test]
    fn a_latin_hypercube_puts_one_draw_in_each_stratum() {
        let n = 50;
        let d = draw(&[Dist::Latin(2.0, 4.0), Dist::Latin(-1.0, 0.0)], n, 9);
        for k in 0..2 {
            let (lo, hi) = [(2.0, 4.0), (-1.0, 0.0)][k];
            let mut strata: Vec<usize> = d
                .iter()
                .map(|s| ((s[k] - lo) / (hi - lo) * n as f64).floor() as usize)
                .collect();
            strata.sort();
            assert_eq!(strata, (0..n).collect::<Vec<_>>(), "axis {k}");
        }
        // The two axes are permuted independently (not the same stratum order).
        let order = |k: usize| -> Vec<usize> {
            let mut i: Vec<usize> = (0..n).collect();
            i.sort_by(|a, b| d[*a][k].total_cmp(&d[*b][k]));
            i
        };
        assert_ne!(order(0), order(1));
    }

    #[test]
    fn draws_follow_the_seed_and_their_distribution() {
        let dists = [
            Dist::Normal(1.0, 0.5),
            Dist::LogUniform(1e-2, 1.0),
            Dist::Uniform(0.0, 1.0),
        ];
        let a = draw(&dists, 4000, 3);
        assert_eq!(a, draw(&dists, 4000, 3));
        assert_ne!(a, draw(&dists, 4000, 4));
        let mean = |k: usize| a.iter().map(|s| s[k]).sum::<f64>() / a.len() as f64;
        // Standard errors over 4000 draws: normal 0.5/√4000 = 0.008; uniform 0.29/√4000 = 0.005;
        // log10 of the log-uniform: 0.58/√4000 = 0.009. Bounds at about 5 standard errors.
        assert!((mean(0) - 1.0).abs() < 0.04, "{}", mean(0));
        assert!((mean(2) - 0.5).abs() < 0.025, "{}", mean(2));
        let log_mean = a.iter().map(|s| s[1].log10()).sum::<f64>() / a.len() as f64;
        assert!((log_mean - -1.0).abs() < 0.045, "{log_mean}");
        assert!(a
            .iter()
            .all(|s| (1e-2..1.0).contains(&s[1]) && (0.0..1.0).contains(&s[2])));
    }
}
