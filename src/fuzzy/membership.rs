//! Membership functions on one premise variable and their normalised rule weights hᵢ(z).

use serde::Deserialize;

/// A family of memberships, one per rule, on a scalar premise z.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Memberships {
    /// Triangles peaking at each centre and reaching zero at the neighbouring centres; the outer
    /// ones saturate at 1 beyond the first and last centre (a partition of unity).
    Triangular { centers: Vec<f64> },
    /// Trapezoids: for rule i, zero below a, rising to 1 at b, 1 up to c, falling to zero at d.
    Trapezoidal { corners: Vec<[f64; 4]> },
    /// Gaussians exp(−(z − cᵢ)²/(2σᵢ²)), normalised to sum to one.
    Gaussian { centers: Vec<f64>, sigmas: Vec<f64> },
}

impl Memberships {
    pub fn rules(&self) -> usize {
        match self {
            Memberships::Triangular { centers } => centers.len(),
            Memberships::Trapezoidal { corners } => corners.len(),
            Memberships::Gaussian { centers, .. } => centers.len(),
        }
    }

    /// Checks the parameters; returns what is wrong.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Memberships::Triangular { centers } => {
                if centers.len() < 2
                    || centers
                        .windows(2)
                        .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
                {
                    return Err(
                        "triangular memberships need at least two strictly increasing centres"
                            .into(),
                    );
                }
            }
            Memberships::Trapezoidal { corners } => {
                if corners.is_empty()
                    || corners
                        .iter()
                        .any(|c| !(c[0] <= c[1] && c[1] <= c[2] && c[2] <= c[3]))
                {
                    return Err("each trapezoid needs corners a ≤ b ≤ c ≤ d".into());
                }
            }
            Memberships::Gaussian { centers, sigmas } => {
                if centers.is_empty()
                    || centers.len() != sigmas.len()
                    || sigmas
                        .iter()
                        .any(|s| s.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
                {
                    return Err("Gaussian memberships need one positive sigma per centre".into());
                }
            }
        }
        Ok(())
    }

    /// Normalised weights hᵢ(z) ≥ 0 with Σ hᵢ = 1.
    pub fn weights(&self, z: f64) -> Vec<f64> {
        let mut w = Vec::new();
        self.weights_into(z, &mut w);
        w
    }

    /// [`Self::weights`] into a reused buffer (no allocation once it has the rules' length).
    pub fn weights_into(&self, z: f64, w: &mut Vec<f64>) {
        w.clear();
        match self {
            Memberships::Triangular { centers } => {
                let n = centers.len();
                w.extend((0..n).map(|i| {
                    let c = centers[i];
                    if z <= c {
                        if i == 0 {
                            1.0
                        } else {
                            ((z - centers[i - 1]) / (c - centers[i - 1])).max(0.0)
                        }
                    } else if i == n - 1 {
                        1.0
                    } else {
                        ((centers[i + 1] - z) / (centers[i + 1] - c)).max(0.0)
                    }
                }));
            }
            Memberships::Trapezoidal { corners } => w.extend(corners.iter().map(|&[a, b, c, d]| {
                if z < a || z > d {
                    0.0
                } else if z < b {
                    (z - a) / (b - a)
                } else if z <= c {
                    1.0
                } else {
                    (d - z) / (d - c)
                }
            })),
            Memberships::Gaussian { centers, sigmas } => w.extend(
                centers
                    .iter()
                    .zip(sigmas)
                    .map(|(c, s)| (-(z - c).powi(2) / (2.0 * s * s)).exp()),
            ),
        }
        let sum: f64 = w.iter().sum();
        if sum > 0.0 {
            for v in w.iter_mut() {
                *v /= sum;
            }
        } else {
            // Outside every trapezoid: fall back to the nearest rule.
            w.fill(0.0);
            if let Memberships::Trapezoidal { corners } = self {
                let nearest = (0..corners.len())
                    .min_by(|&i, &j| dist(corners[i], z).total_cmp(&dist(corners[j], z)))
                    .unwrap_or(0);
                w[nearest] = 1.0;
            }
        }
    }
}

fn dist(c: [f64; 4], z: f64) -> f64 {
    if z < c[0] {
        c[0] - z
    } else {
        z - c[3]
    }
}
