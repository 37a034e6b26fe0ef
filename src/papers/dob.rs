//! Reproduction of the disturbance-observer PI paper: "Anti-disturbance Control for T-S Fuzzy
//! Models Using Fuzzy Disturbance Modeling", chapter 17 of a Springer proceedings volume
//! (doi:10.1007/978-3-662-48365-7_17; the project's copy prints neither its authors nor its
//! year — see [`CITATION`]).
//!
//! The paper models a plant by T-S rules with norm-bounded uncertainty ΔA = H F E₁, ΔB = H F E₂
//! (eq. (17.1), (17.5)) and a matched disturbance d₁ by a T-S exosystem ẇ = Σ gⱼ Wⱼ w,
//! d₁ = Σ gⱼ Vⱼ w (eq. (17.3), (17.4)); a composite observer estimates [x; w] from y (eq. (17.11))
//! and the PI law u = −d̂₁ + Σ h_b K_b [x̂; ∫(y − y_d)] (eq. (17.13)) tracks y_d. Theorem 1 gives
//! K_b = R_1b Q₁⁻¹ and L = P₂⁻¹ R₂ from the LMIs (17.16)–(17.19) and concludes that the
//! augmented loop is stable and the tracking error converges to zero. The simulation example
//! (section 17.5) is a three-rule airplane model tracking y_d = 5; it prints the model, the
//! disturbance rules and the initial states, but no gains, no μ, α, β and no measured number
//! (its two figures are not in the project's copy).
//!
//! What this module runs: Theorem 1's LMIs on the printed airplane data (as data below) through
//! `synth::dob_pi`, with the sandbox's choice of the unprinted scalars and a scan over other
//! choices; the bundled `scenarios/airplane_dob_pi.toml` (20 s at 1 ms, analytic plant: a
//! `ts_plant`), and the same with the nominal LMIs and with d₂ switched off, to see what the
//! tracking error is made of.

use std::borrow::Cow;
use std::path::PathBuf;

use nalgebra::DMatrix;
use rayon::prelude::*;

use super::finite;
use super::report::{Citation, Headline, Reproduction, Verdict};
use crate::error::{Error, Result};
use crate::fuzzy::membership::Memberships;
use crate::runner::run_recording_to;
use crate::scenario::Scenario;
use crate::sim::Trace;
use crate::synth::dob_pi::{theorem1, DobPiDesign, ExoRule, NormBounded, Theorem1Scalars, TsRule};

/// The paper, as far as the project's copy and its DOI name it. `year` 0 stands for "not
/// printed".
pub const CITATION: Citation = Citation {
    authors: Cow::Borrowed("authors not printed in the project's copy"),
    title: Cow::Borrowed(
        "Anti-disturbance Control for T-S Fuzzy Models Using Fuzzy Disturbance Modeling",
    ),
    venue: Cow::Borrowed("Chapter 17 of a Springer proceedings volume"),
    year: 0,
    doi: Some(Cow::Borrowed("10.1007/978-3-662-48365-7_17")),
};

/// The airplane's rule matrices A₀₁, A₀₂, A₀₃ (section 17.5).
pub const PLANT_A: [[[f64; 2]; 2]; 3] = [
    [[-0.833, 1.0], [-2.175, -1.392]],
    [[-1.134, 1.0], [-4.341, -2.003]],
    [[-1.644, 1.0], [-22.547, -3.607]],
];
/// B₀₁, B₀₂, B₀₃ (section 17.5). B₀₃'s second entry is garbled in the project's copy
/// ("−32.… (0.813)"): −32.0813 is the reading used.
pub const PLANT_B: [[f64; 2]; 3] = [
    [-0.1671, -10.9160],
    [-0.2128, -19.8350],
    [-0.2110, -32.0813],
];
/// C₀₁ = C₀₂ = C₀₃ (section 17.5).
pub const PLANT_C: [f64; 2] = [1.0, 1.0];
/// Plant memberships: normalised Gaussians on y with these centres and σ (section 17.5).
pub const PLANT_CENTERS: [f64; 3] = [-1.0, 1.0, 0.0];
pub const PLANT_SIGMA: f64 = 0.8;
/// ΔA = H F E₁, ΔB = H F E₂ with F = diag(sin t / 2, cos t / 2) (eq. (17.5), section 17.5).
pub const UNCERTAINTY_H: [[f64; 2]; 2] = [[1.0, 0.0], [0.0, 1.0]];
pub const UNCERTAINTY_E1: [[f64; 2]; 2] = [[0.2, 0.0], [0.0, 0.2]];
pub const UNCERTAINTY_E2: [f64; 2] = [0.1, 0.1];
/// d₂(t) = [0.1, 0.1]ᵀ sin(0.1πt) (section 17.5).
pub const D2_AMPLITUDE: [f64; 2] = [0.1, 0.1];
/// Disturbance rules W₁, V₁, W₂, V₂ (section 17.5).
pub const EXO_W: [[[f64; 2]; 2]; 2] = [[[-1.0, 2.0], [-5.0, 0.0]], [[0.0, -6.0], [4.0, 0.0]]];
pub const EXO_V: [[f64; 2]; 2] = [[0.0, 4.0], [0.0, 4.0]];
/// Disturbance memberships: normalised Gaussians on w₁, centres 1.2 and 1, σ² = 0.5 and 1.
pub const EXO_CENTERS: [f64; 2] = [1.2, 1.0];
pub const EXO_SIGMA_SQUARED: [f64; 2] = [0.5, 1.0];
/// Initial states x₀, x̂₀, w₀, ŵ₀ and the reference y_d (section 17.5).
pub const X0: [f64; 2] = [2.0, 3.0];
pub const X0_HAT: [f64; 2] = [-2.0, -2.0];
pub const W0: [f64; 2] = [2.0, 1.0];
pub const W0_HAT: [f64; 2] = [1.0, 1.0];
pub const Y_D: f64 = 5.0;

/// The sandbox's choices where the paper gives none: Theorem 1's μ, α, β, and the decay rates
/// (1/s) added to the controller and observer LMIs (as in the bundled scenario).
pub const SANDBOX_SCALARS: Theorem1Scalars = Theorem1Scalars {
    mu: [10.0, 10.0, 10.0],
    alpha: [1.0, 1.0],
    beta: [1.0, 1.0],
};
pub const SANDBOX_DECAY: (f64, f64) = (0.5, 0.0);

/// The bundled scenario, relative to the repository root.
pub const SCENARIO: &str = "scenarios/airplane_dob_pi.toml";

/// "Converges to zero", read as: the peak |y − y_d| over the last 10 s below 1e-3 · y_d.
const CONVERGED_FRACTION: f64 = 1e-3;

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The repository root that [`SCENARIO`] is relative to.
    pub root: PathBuf,
    /// The feasibility scan over Theorem 1's unprinted scalars: the values tried for the μᵢ (all
    /// alike) and for the αᵢ and the βᵢ (each group alike): |mu| · |lemma|² designs; empty for
    /// no scan.
    pub mu_values: Vec<f64>,
    pub lemma_values: Vec<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            root: PathBuf::from("."),
            mu_values: vec![1.0, 10.0, 100.0],
            lemma_values: vec![0.1, 1.0, 10.0],
        }
    }
}

/// What a run of the airplane shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Tracking {
    /// The last time |y − y_d| > 0.5 (s).
    pub settle_s: f64,
    /// Mean of y − y_d and peak |y − y_d| over the last 10 s.
    pub mean_error: f64,
    pub peak_error: f64,
    /// RMS of d̂₁ − d₁ over the last 5 s.
    pub estimate_rms: f64,
}

/// Everything the reproduction measured.
#[derive(Clone, Debug)]
pub struct DobStudy {
    pub options: Options,
    /// Theorem 1 with the sandbox's scalars (robust terms) and without them (nominal).
    pub robust: DobPiDesign,
    pub nominal: DobPiDesign,
    /// The scalar choices tried and how many were feasible.
    pub scan_tried: usize,
    pub scan_feasible: usize,
    /// The bundled run, the same with the nominal LMIs, and with d₂ = 0.
    pub run: Tracking,
    pub run_nominal: Tracking,
    pub run_without_d2: Tracking,
    /// Without the uncertainty ΔA, ΔB (in the plant, and so in the design), and without both it
    /// and d₂.
    pub run_without_uncertainty: Tracking,
    pub run_without_both: Tracking,
    /// Without both, at a quarter of the step and controller period (0.25 ms).
    pub run_without_both_fine: Tracking,
}

/// Runs everything and writes the report.
pub fn reproduce(opts: &Options) -> Result<Reproduction> {
    Ok(run(opts)?.report())
}

/// Runs everything (a few seconds in a release build, most of it the scalar scan). The designs,
/// the scan's designs and the tracking runs are tasks of the current thread pool; the error is
/// the first in the order the steps are listed here (each design, the bundled gain, its check,
/// then the runs in the report's order).
pub fn run(opts: &Options) -> Result<DobStudy> {
    let ((robust, nominal), ((scan_tried, scan_feasible), (scenario_l, runs))) = rayon::join(
        || rayon::join(|| design(Some(&SANDBOX_SCALARS)), || design(None)),
        || {
            rayon::join(
                || scalar_scan(&opts.mu_values, &opts.lemma_values),
                || rayon::join(|| bundled_observer_gain(opts), || tracking_runs(opts)),
            )
        },
    );
    let (robust, nominal, scenario_l) = (robust?, nominal?, scenario_l?);
    let ours: Vec<String> = robust.l.iter().map(|v| format!("{v:.3}")).collect();
    if scenario_l != ours.join(", ") {
        return Err(Error::design(
            format!(
                "the bundled scenario's observer gain [{scenario_l}] is not Theorem 1's on the \
                 printed data [{}]",
                ours.join(", ")
            ),
            format!("restore {SCENARIO} (μ = 10, α = β = 1, decay 0.5 and 0 1/s)"),
        ));
    }
    let [bundled, nominal_lmis, no_d2, no_uncertainty, neither, neither_fine] = runs?;
    Ok(DobStudy {
        options: opts.clone(),
        robust,
        nominal,
        scan_tried,
        scan_feasible,
        run: bundled,
        run_nominal: nominal_lmis,
        run_without_d2: no_d2,
        run_without_uncertainty: no_uncertainty,
        run_without_both: neither,
        run_without_both_fine: neither_fine,
    })
}

/// The report's runs, in its order, as parallel tasks: the bundled scenario, the nominal LMIs,
/// d₂ = 0, no ΔA, ΔB, neither, and neither at a quarter of the step and controller period. The
/// error is the first in that order.
fn tracking_runs(opts: &Options) -> Result<[Tracking; 6]> {
    let run = |edits: &[(&str, &str)]| tracking(opts, edits);
    let ((a, b), ((c, d), (e, f))) = rayon::join(
        || rayon::join(|| run(&[]), || run(&[THEOREM1_OFF])),
        || {
            rayon::join(
                || rayon::join(|| run(&[D2_OFF]), || run(&[UNCERTAINTY_OFF])),
                || {
                    rayon::join(
                        || run(&[UNCERTAINTY_OFF, D2_OFF]),
                        || run(&[UNCERTAINTY_OFF, D2_OFF, DT_FINE, PERIOD_FINE]),
                    )
                },
            )
        },
    );
    Ok([a?, b?, c?, d?, e?, f?])
}

fn matrix2(m: &[[f64; 2]; 2]) -> DMatrix<f64> {
    DMatrix::from_fn(2, 2, |i, j| m[i][j])
}

/// Theorem 1 on the printed airplane data, with `scalars` (robust terms) or nominal.
fn design(scalars: Option<&Theorem1Scalars>) -> Result<DobPiDesign> {
    let rules: Vec<TsRule> = PLANT_A
        .iter()
        .zip(&PLANT_B)
        .map(|(a, b)| TsRule {
            a: matrix2(a),
            b: DMatrix::from_column_slice(2, 1, b),
        })
        .collect();
    let exo: Vec<ExoRule> = EXO_W
        .iter()
        .zip(&EXO_V)
        .map(|(w, v)| ExoRule {
            w: matrix2(w),
            v: DMatrix::from_row_slice(1, 2, v),
        })
        .collect();
    let unc = NormBounded {
        h: matrix2(&UNCERTAINTY_H),
        e1: matrix2(&UNCERTAINTY_E1),
        e2: DMatrix::from_column_slice(2, 1, &UNCERTAINTY_E2),
    };
    let c = DMatrix::from_row_slice(1, 2, &PLANT_C);
    theorem1(&rules, &c, &exo, Some(&unc), scalars, SANDBOX_DECAY).map_err(|e| {
        Error::design(
            format!("Theorem 1 on the printed airplane data: {e}"),
            "the printed data are fixed; this is a solver failure worth reporting",
        )
    })
}

/// Every combination of μ (all three alike) from `mu` and α, β (each pair alike) from `lemma`:
/// (tried, feasible). The designs are tasks of the current thread pool.
fn scalar_scan(mu_values: &[f64], lemma: &[f64]) -> (usize, usize) {
    let choices: Vec<Theorem1Scalars> = mu_values
        .iter()
        .flat_map(|&mu| {
            lemma.iter().flat_map(move |&alpha| {
                lemma.iter().map(move |&beta| Theorem1Scalars {
                    mu: [mu; 3],
                    alpha: [alpha; 2],
                    beta: [beta; 2],
                })
            })
        })
        .collect();
    let feasible = choices
        .par_iter()
        .filter(|s| design(Some(s)).is_ok())
        .count();
    (choices.len(), feasible)
}

/// The observer gain the bundled scenario's controller reports ("observer L = [...]", 3 digits).
fn bundled_observer_gain(opts: &Options) -> Result<String> {
    let s = Scenario::load(&opts.root.join(SCENARIO))?;
    let text = s.build()?.controller.describe();
    text.split("observer L = [")
        .nth(1)
        .and_then(|r| r.split(']').next())
        .map(str::to_string)
        .ok_or_else(|| {
            Error::design(
                format!("the bundled scenario's controller is not the DOB-PI: {text}"),
                format!("restore {SCENARIO}"),
            )
        })
}

/// Text edits of the bundled scenario: the nominal LMIs, d₂ = 0, no ΔA, ΔB.
const THEOREM1_OFF: (&str, &str) = ("theorem1 = ", "# theorem1 = ");
const D2_OFF: (&str, &str) = (
    "d2 = { amplitude = [0.1, 0.1]",
    "d2 = { amplitude = [0.0, 0.0]",
);
const UNCERTAINTY_OFF: (&str, &str) = ("uncertainty = {", "# uncertainty = {");
const DT_FINE: (&str, &str) = ("dt_s = 0.001", "dt_s = 0.00025");
const PERIOD_FINE: (&str, &str) = ("period_s = 0.001", "period_s = 0.00025");

/// Runs the bundled scenario with text edits (each must match) and measures its tracking.
fn tracking(opts: &Options, edits: &[(&str, &str)]) -> Result<Tracking> {
    let path = opts.root.join(SCENARIO);
    let mut text =
        std::fs::read_to_string(&path).map_err(|e| Error::io("cannot read scenario", &path, e))?;
    for &(from, to) in edits {
        if !text.contains(from) {
            return Err(Error::input(
                crate::error::Location::file(&path),
                format!("the scenario no longer contains `{from}`"),
                "restore the bundled scenario (this reproduction edits that line)",
            ));
        }
        text = text.replacen(from, to, 1);
    }
    let run = run_recording_to(&Scenario::parse(&path, text)?, None)?;
    measure(&run.traces[0])
}

fn column<'a>(t: &'a Trace, name: &str) -> Result<&'a [f64]> {
    t.state_names
        .iter()
        .position(|n| n == name)
        .map(|i| t.states[i].as_slice())
        .ok_or_else(|| {
            Error::design(
                format!("the run has no state `{name}`"),
                "restore the bundled scenario",
            )
        })
}

/// d₁ = Σ gⱼ Vⱼ w with the printed Gaussian weights on w₁.
fn disturbance(w1: f64, w2: f64) -> f64 {
    let g = Memberships::Gaussian {
        centers: EXO_CENTERS.to_vec(),
        sigmas: EXO_SIGMA_SQUARED.iter().map(|s| s.sqrt()).collect(),
    }
    .weights(w1);
    g.iter()
        .zip(&EXO_V)
        .map(|(g, v)| g * (v[0] * w1 + v[1] * w2))
        .sum()
}

fn measure(t: &Trace) -> Result<Tracking> {
    let (x1, x2, w1, w2) = (
        column(t, "x1")?,
        column(t, "x2")?,
        column(t, "w1")?,
        column(t, "w2")?,
    );
    let e: Vec<f64> = x1
        .iter()
        .zip(x2)
        .map(|(a, b)| PLANT_C[0] * a + PLANT_C[1] * b - Y_D)
        .collect();
    let late: Vec<f64> = (0..e.len())
        .filter(|i| t.t_s[*i] >= 10.0)
        .map(|i| e[i])
        .collect();
    let d_hat = t
        .signals
        .iter()
        .find(|(n, _)| n == "d_hat1")
        .map(|(_, v)| v)
        .ok_or_else(|| Error::design("the run recorded no d̂₁", "restore the bundled scenario"))?;
    let est: Vec<f64> = (0..e.len())
        .filter(|i| t.t_s[*i] >= 15.0)
        .map(|i| d_hat[i] - disturbance(w1[i], w2[i]))
        .collect();
    Ok(Tracking {
        settle_s: (0..e.len())
            .filter(|i| e[*i].abs() > 0.5)
            .map(|i| t.t_s[i])
            .fold(0.0, f64::max),
        mean_error: late.iter().sum::<f64>() / late.len() as f64,
        peak_error: late.iter().fold(0.0, |m, v| m.max(v.abs())),
        estimate_rms: (est.iter().map(|v| v * v).sum::<f64>() / est.len() as f64).sqrt(),
    })
}

/// The smallest re-checked eigenvalue margin of a design's strict LMIs.
fn least_margin(m: &[crate::synth::lmi::LmiMargin]) -> f64 {
    m.iter()
        .filter(|m| m.strict)
        .map(|m| m.min_eigenvalue)
        .fold(f64::INFINITY, f64::min)
}

fn format_row(m: &DMatrix<f64>) -> String {
    let v: Vec<String> = m.iter().map(|v| format!("{v:.3}")).collect();
    format!("[{}]", v.join(", "))
}

impl DobStudy {
    /// The report: the body, the measured table and one verdict per published claim.
    pub fn report(&self) -> Reproduction {
        Reproduction {
            citation: CITATION,
            markdown: self.markdown(),
            csv: self.csv(),
            headlines: self.headlines(),
        }
    }

    fn gains_text(&self) -> String {
        let k: Vec<String> = self.robust.k.iter().map(format_row).collect();
        format!(
            "K_b = {} (u = −d̂₁ + Σ h_b K_b [x̂; ∫e]), L = {}ᵀ",
            k.join(", "),
            format_row(&self.robust.l.transpose())
        )
    }

    fn markdown(&self) -> String {
        let s = &SANDBOX_SCALARS;
        let row = |name: &str, t: &Tracking| {
            format!(
                "| {name} | {:.2} | {:+.2e} | {:.4} | {:.4} |\n",
                t.settle_s, t.mean_error, t.peak_error, t.estimate_rms
            )
        };
        let mut out = String::from("## Disturbance-observer PI on the T-S airplane\n\n");
        out.push_str(&format!(
            "Theorem 1 (eq. (17.16)–(17.19)) on the printed airplane data with the sandbox's \
             μ = {:?}, α = {:?}, β = {:?} and decay rates {} / {} 1/s: {}; least LMI margins \
             {:.2e} (controller), {:.2e} (observer). The paper imposes Σ_a Σ_j Ξ_aj ≺ 0 (17.17), \
             which does not bound the error for arbitrary weights; the sandbox imposes every \
             Ξ_aj ≺ 0. Of {} choices of μ from {:?} and α, β from {:?}, {} are feasible.\n\n",
            s.mu,
            s.alpha,
            s.beta,
            SANDBOX_DECAY.0,
            SANDBOX_DECAY.1,
            self.gains_text(),
            least_margin(&self.robust.controller_margins),
            least_margin(&self.robust.observer_margins),
            self.scan_tried,
            self.options.mu_values,
            self.options.lemma_values,
            self.scan_feasible,
        ));
        out.push_str(
            "Tracking of y_d = 5 from the printed initial states (20 s at 1 ms; errors e = y − y_d \
             over the last 10 s, the estimate over the last 5 s):\n\n\
             | run | last |e| > 0.5 (s) | mean e | peak |e| | RMS d̂₁ − d₁ |\n|---|---|---|---|---|\n",
        );
        out.push_str(&row("Theorem 1 with its robust terms", &self.run));
        out.push_str(&row("nominal LMIs", &self.run_nominal));
        out.push_str(&row("robust terms, d₂ = 0", &self.run_without_d2));
        out.push_str(&row(
            "robust terms, ΔA = ΔB = 0",
            &self.run_without_uncertainty,
        ));
        out.push_str(&row(
            "robust terms, ΔA = ΔB = 0, d₂ = 0",
            &self.run_without_both,
        ));
        out.push_str(&row(
            "robust terms, ΔA = ΔB = 0, d₂ = 0, step and period 0.25 ms",
            &self.run_without_both_fine,
        ));
        out
    }

    fn csv(&self) -> String {
        let mut s = String::from("run,settle_s,mean_error,peak_error,estimate_rms\n");
        for (name, t) in [
            ("robust", &self.run),
            ("nominal", &self.run_nominal),
            ("robust_without_d2", &self.run_without_d2),
            ("robust_without_uncertainty", &self.run_without_uncertainty),
            ("robust_without_uncertainty_and_d2", &self.run_without_both),
            (
                "robust_without_uncertainty_and_d2_0.25ms",
                &self.run_without_both_fine,
            ),
        ] {
            s.push_str(&format!(
                "{name},{},{},{},{}\n",
                t.settle_s, t.mean_error, t.peak_error, t.estimate_rms
            ));
        }
        s
    }

    /// One headline per published claim, with its verdict.
    pub fn headlines(&self) -> Vec<Headline> {
        let bound = CONVERGED_FRACTION * Y_D;
        let r = &self.run;
        let feasible = Headline {
            quantity: "Theorem 1's LMIs (17.16)–(17.19) feasible for the airplane example".into(),
            paper: "feasible (gains used in section 17.5; μ, α, β not given)".into(),
            sandbox: format!(
                "feasible at μ = 10, α = β = 1 (least margins {:.1e}, {:.1e}); {} of {} scalar \
                 choices",
                least_margin(&self.robust.controller_margins),
                least_margin(&self.robust.observer_margins),
                self.scan_feasible,
                self.scan_tried
            ),
            paper_value: None,
            sandbox_value: finite(least_margin(&self.robust.controller_margins)),
            unit: None,
            verdict: Verdict::Reproduced {
                tolerance: "a certificate: every strict LMI re-checked negative definite at the \
                            solution by its eigenvalues; with every Ξ_aj ≺ 0 instead of their sum"
                    .into(),
            },
        };
        let gains = Headline {
            quantity: "gains K_b and L".into(),
            paper: "—".into(),
            sandbox: self.gains_text(),
            // Matrices, not one number.
            paper_value: None,
            sandbox_value: None,
            unit: None,
            verdict: Verdict::NotComparable {
                why:
                    "the paper prints no gains, and they depend on μ, α, β, which it does not give"
                        .into(),
            },
        };
        let mean = Headline {
            quantity: "mean tracking error y − y_d over the last 10 s".into(),
            paper: "→ 0 (Theorem 1)".into(),
            sandbox: format!("{:+.2e}", r.mean_error),
            paper_value: Some(0.0),
            sandbox_value: finite(r.mean_error),
            unit: None,
            verdict: if r.mean_error.abs() < bound {
                Verdict::Reproduced {
                    tolerance: format!(
                        "|mean e| < {bound:.0e} (1e-3 of y_d): the integral action removes the offset"
                    ),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "an offset remains".into(),
                }
            },
        };
        vec![
            feasible,
            gains,
            mean,
            self.convergence_headline(),
            self.figure_headline(),
        ]
    }

    fn convergence_headline(&self) -> Headline {
        let bound = CONVERGED_FRACTION * Y_D;
        let r = &self.run;
        let peak = |t: &Tracking| format!("{:.4}", t.peak_error);
        Headline {
            quantity: "tracking error converges to zero (Theorem 1; Fig. 17.2): peak |y − y_d| \
                       over the last 10 s"
                .into(),
            paper: "→ 0".into(),
            sandbox: peak(r),
            paper_value: Some(0.0),
            sandbox_value: finite(r.peak_error),
            unit: None,
            verdict: if r.peak_error < bound {
                Verdict::Reproduced {
                    tolerance: format!("peak |e| < {bound:.0e} (1e-3 of y_d)"),
                }
            } else {
                Verdict::NotReproduced {
                    reason: format!(
                        "a bounded ripple stays; measured without d₂ {}, without ΔA, ΔB {}, \
                         without both {} and, at a quarter of the 1 ms step and period, {}: the \
                         time-varying uncertainty F(t), d₂ and the hold of a disturbance that \
                         oscillates at 0.78 Hz each leave some; Theorem 1 weighs d₂ and bounds \
                         F (μ, α, β) but does not reject them, and its proof is not printed",
                        peak(&self.run_without_d2),
                        peak(&self.run_without_uncertainty),
                        peak(&self.run_without_both),
                        peak(&self.run_without_both_fine),
                    ),
                }
            },
        }
    }

    fn figure_headline(&self) -> Headline {
        Headline {
            quantity: "disturbance estimate d̂₁ against d₁ (Fig. 17.1), RMS over the last 5 s"
                .into(),
            paper: "\"satisfactory\" (figure only)".into(),
            sandbox: format!(
                "{:.4} (d₁ of amplitude about 4); y within ±0.5 of y_d from {:.2} s",
                self.run.estimate_rms, self.run.settle_s
            ),
            paper_value: None,
            sandbox_value: finite(self.run.estimate_rms),
            unit: None,
            verdict: Verdict::NotComparable {
                why: "the paper's figures are not in its text and it prints no number for them"
                    .into(),
            },
        }
    }
}
