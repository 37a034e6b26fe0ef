//! Reproduction of the cart-pendulum T-S PDC paper: "Fuzzy Control of Inverter Pendulum Robot via
//! Perturbed Time-Delay Affine T-S Fuzzy Models" (a conference paper; the copy the project works
//! from prints neither its authors, its venue nor its year — see [`CITATION`]).
//!
//! The paper models an inverted pendulum on a cart by the forward-Euler map of its equations of
//! motion at T = 0.1 s (eq. (1)), builds a three-rule affine T-S model of it with a delayed cart
//! position, a perturbation ΔA(t) and a disturbance E v(k) (eq. (2), (3), (18)), designs PDC gains
//! by the iterative LMI of its Theorem 1 for an H∞ bound Σ xᵀS x < γ² Σ vᵀv with γ² = 0.32
//! (eq. (9), (21)), prints the gains (eq. (22)) and claims the closed loop is globally stable.
//!
//! What this module runs, through the library's public API only:
//! - the printed rule matrices (eq. (18)) against the Jacobians of the paper's own Euler map;
//! - the printed gains on the bundled sampled plant (`scenarios/cart_pendulum_pdc_paper.toml`:
//!   physics and analytic twin at 1 ms, the controller at T = 0.1 s with a zero-order hold);
//! - the convergence region over the initial tilt θ₀ (scan, then bisection) for the printed gains
//!   on the paper's discrete Euler model (1), on the printed T-S rule model (18), and on the
//!   sampled continuous plant ([`crate::region::convergence_region`]), beside the sandbox's own
//!   PDC H∞ and ILMI gains;
//! - Theorem 1 as a one-step check of the printed gains on the printed model
//!   (`scenarios/designs/cart_pendulum_pdc_paper_check.toml`), and the least γ that Theorem 1
//!   certifies for the sandbox's committed ILMI gains (a P-step with the gains kept, so the number
//!   does not depend on the path the ILMI's γ-descent took on the machine that wrote them);
//! - the measured Σ xᵀS x / Σ v² under the paper's noise, delay and ΔA on the analytic twin.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};

use super::finite;
use super::report::{Citation, Headline, Reproduction, Verdict};
use crate::design::Spec;
use crate::error::{Error, Result};
use crate::fuzzy::membership::Memberships;
use crate::gains::read_gains;
use crate::models::cart_pendulum::CartPendulum;
use crate::models::euler_step;
use crate::models::ts::TsModel;
use crate::plant::PlantKind;
use crate::region::{convergence_region, RegionResult};
use crate::runner::{run_recording_to, RunReport};
use crate::scenario::Scenario;
use crate::sim::Trace;

/// The paper, as far as the project's copy names it: the title only (no authors, venue or year
/// are printed in it). `year` 0 stands for "not printed".
pub const CITATION: Citation = Citation {
    authors: Cow::Borrowed("authors not printed in the project's copy"),
    title: Cow::Borrowed(
        "Fuzzy Control of Inverter Pendulum Robot via Perturbed Time-Delay Affine T-S Fuzzy Models",
    ),
    venue: Cow::Borrowed("conference paper (venue not printed in the project's copy)"),
    year: 0,
    doi: None,
};

/// Sample period T of the Euler discretisation and of the controller (eq. (1)), s.
pub const PERIOD_S: f64 = 0.1;
/// The off-equilibrium rules' stated operating angle (eq. (18)), degrees.
pub const RULE_ANGLE_DEG: f64 = 88.0;
/// PDC gains of rules 1 and 3 (eq. (22)), u = −Fᵢ x with x = [x, ẋ, θ, θ̇].
pub const GAIN_OUTER: [f64; 4] = [-5.2530, -1.0054, -43.6819, -9.2813];
/// PDC gain of rule 2, the upright rule (eq. (22)).
pub const GAIN_UPRIGHT: [f64; 4] = [-5.1953, -18.5910, -49.8976, -9.2234];
/// The H∞ target γ² of the design (eq. (9), text after eq. (21)).
pub const GAMMA_SQUARED: f64 = 0.32;
/// The weight S of the H∞ bound Σ xᵀS x < γ² Σ vᵀv, a solver output printed in eq. (21).
pub const WEIGHT_S: [[f64; 4]; 4] = [
    [0.0076, 0.0046, 0.0107, 0.0030],
    [0.0046, 0.0059, 0.0092, 0.0034],
    [0.0107, 0.0092, 0.0284, 0.0056],
    [0.0030, 0.0034, 0.0056, 0.0020],
];
/// ILMI iterations to a feasible point, as the paper reports (text after eq. (21)).
pub const ILMI_ITERATIONS: usize = 4;
/// Variance of the disturbance v(k) (text after eq. (22)).
pub const NOISE_VARIANCE: f64 = 1.0;
/// The printed rule matrices A₁, A₂, A₃ (eq. (18)); A(1,1) = 0.998 is ρ of the delay split
/// σ(k) = ρ x₁(k) + (1 − ρ) x₁(k − τ), so the undelayed map has 1 there.
pub const PRINTED_A: [[[f64; 4]; 4]; 3] = [
    [
        [0.998, 0.1, 0.0, 0.0],
        [0.0, 0.0917, 0.035, 0.0],
        [0.0, 0.0, 1.0, 0.1],
        [0.0, 0.0, 0.0, 1.0],
    ],
    [
        [0.998, 0.1, 0.0, 0.0],
        [0.0, 0.0581, -0.0363, 0.0],
        [0.0, 0.0, 1.0, 0.1],
        [0.0, 2.8983, 3.127, 1.0],
    ],
    [
        [0.998, 0.1, 0.0, 0.0],
        [0.0, 0.0917, 0.035, 0.0464],
        [0.0, 0.0, 1.0, 0.1],
        [0.0, 0.0, 0.0, 1.0],
    ],
];
/// The printed B, the same for every rule (eq. (18)).
pub const PRINTED_B: [f64; 4] = [0.0, 0.0726, 0.0, -0.2233];
/// The printed affine terms a₁, a₂, a₃ (eq. (18)).
pub const PRINTED_AFFINE: [[f64; 4]; 3] = [
    [0.0, 0.0549, 0.0, -3.0154],
    [0.0; 4],
    [0.0, -0.0549, 0.0, 3.0154],
];
/// The delay split ρ (eq. (2)): A(1,1) + A_d(1,1) = 1.
const RHO_DELAY: f64 = 0.002;
/// Four printed digits: half a unit of the fourth decimal, with rounding of the inputs.
const PRINT_TOL: f64 = 6e-4;

/// The bundled inputs, relative to the repository root.
pub const PAPER_SCENARIO: &str = "scenarios/cart_pendulum_pdc_paper.toml";
pub const PAPER_PERTURBED_SCENARIO: &str = "scenarios/cart_pendulum_pdc_paper_perturbed.toml";
pub const ILMI_SCENARIO: &str = "scenarios/cart_pendulum_pdc_ilmi.toml";
pub const ILMI_PERTURBED_SCENARIO: &str = "scenarios/cart_pendulum_pdc_ilmi_perturbed.toml";
pub const HINF_SCENARIO: &str = "scenarios/cart_pendulum_pdc_own.toml";
pub const PAPER_CHECK_SPEC: &str = "scenarios/designs/cart_pendulum_pdc_paper_check.toml";
pub const ILMI_SPEC: &str = "scenarios/designs/cart_pendulum_pdc_ilmi.toml";
pub const PAPER_GAINS: &str = "scenarios/gains/cart_pendulum_pdc_paper.toml";
pub const ILMI_GAINS: &str = "scenarios/gains/cart_pendulum_pdc_ilmi.toml";

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The repository root that the bundled paths are relative to.
    pub root: PathBuf,
    /// The region scan over θ₀: first value and step, last value, bisection tolerance (rad), and
    /// the band |θ| must stay in over a run's last second to count as converged.
    pub step: f64,
    pub max: f64,
    pub tol: f64,
    pub band: f64,
    /// Also measure the regions of the sandbox's own PDC H∞ and ILMI gains (two more scans).
    pub own_regions: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            root: PathBuf::from("."),
            step: 0.1,
            max: 1.6,
            tol: 2e-3,
            band: 0.05,
            own_regions: true,
        }
    }
}

/// A convergence region over θ₀: the largest converging tilt and the first failing one (None:
/// no failure up to the scan's limit, so the region is "≥ max").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub largest: f64,
    pub first_failure: Option<f64>,
    pub runs: usize,
}

impl Region {
    fn from_result(r: &RegionResult) -> Self {
        Self {
            largest: r.largest,
            first_failure: r.first_failure,
            runs: r.runs,
        }
    }

    /// The number [`Region::describe`] prints, rad: the largest converging θ₀, or the scan's end
    /// `max` when it found no boundary.
    pub fn value(&self, max: f64) -> f64 {
        match self.first_failure {
            Some(_) => self.largest,
            None => max,
        }
    }

    /// "0.855 rad (49.0°)", or "≥ 1.600 rad" when the scan found no boundary.
    pub fn describe(&self, max: f64) -> String {
        match self.first_failure {
            Some(_) => format!(
                "{:.3} rad ({:.1}°)",
                self.largest,
                self.largest.to_degrees()
            ),
            None => format!("≥ {max:.3} rad"),
        }
    }
}

/// A region table row: (gains label, CSV key), (model label, CSV key), region.
type RegionRow = (
    (&'static str, &'static str),
    (&'static str, &'static str),
    Region,
);

/// The printed rule matrices against the Jacobians of the paper's Euler map: the entries that
/// differ by more than print precision, per rule.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelCheck {
    /// Entries of rule 2 (upright) off by more than print precision (expected none).
    pub upright_mismatches: Vec<String>,
    /// Entries of rules 1 and 3 (at ±88°) off by more than print precision.
    pub outer_mismatches: Vec<String>,
    /// Largest entry difference of A₁ against the Jacobian at +90° (not 88°) and at +88°.
    pub a1_at_90: f64,
    pub a1_at_88: f64,
    /// B(4) of the Euler map at 88° (the printed B₁(4) is the upright one).
    pub b4_at_88: f64,
}

/// Everything the reproduction measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CartPendulumStudy {
    pub options: Options,
    pub model: ModelCheck,
    /// |θ(10 s)| of the printed gains from θ₀ = 0.3 rad: physics, analytic.
    pub final_tilt: (f64, f64),
    /// Regions of the printed gains: Euler model (1) without and with the 100 N bound, the
    /// printed rule model (18) (as printed and with the Jacobian's B), the sampled physics plant
    /// and analytic twin.
    pub euler: Region,
    pub euler_bounded: Region,
    pub printed_rules: Region,
    /// The printed rule model with the Euler map's B in its outer rules.
    pub printed_rules_jacobian_b: Region,
    pub physics: Region,
    pub analytic: Region,
    /// Regions (physics, analytic) of the sandbox's own PDC H∞ and ILMI gains, if measured.
    pub own_hinf: Option<(Region, Region)>,
    pub own_ilmi: Option<(Region, Region)>,
    /// Theorem 1 on the printed model and gains: the least slack t of W ⪯ tI (t < 0 certifies),
    /// or None if the gains were certified.
    pub paper_slack: Option<f64>,
    /// The sandbox's committed ILMI gains: the least γ Theorem 1 certifies (P-step, gains kept),
    /// and the γ their file states.
    pub ilmi_gamma: f64,
    pub ilmi_gamma_stated: Option<f64>,
    /// Σ xᵀS x / Σ v² on the analytic twin under E v(k) (std 0.3), the delay and ΔA: the printed
    /// gains with the printed S, the printed gains with S = I, the ILMI gains with S = I.
    pub paper_ratio_s: f64,
    pub paper_ratio_identity: f64,
    pub ilmi_ratio_identity: f64,
    /// At the paper's unit variance: |θ(60 s)| and the peak force of the printed gains.
    pub unit_variance: (f64, f64),
}

/// Runs everything and writes the report.
pub fn reproduce(opts: &Options) -> Result<Reproduction> {
    Ok(run(opts)?.report())
}

/// Runs everything (about 20–40 s in a release build on two cores, most of it the region scans).
/// The region scans and the runs and designs are tasks of the current thread pool; the error is
/// the first in the order the sequential version met them: the printed gains' run, their sampled
/// regions, their attenuation run, the ILMI run, the ILMI certificate, the discrete regions, the
/// own regions, Theorem 1's slack, the ILMI run's ratio and the unit-variance run.
pub fn run(opts: &Options) -> Result<CartPendulumStudy> {
    check_printed_gains(&opts.root)?;
    let paper = load(opts, PAPER_SCENARIO)?;
    let (scans, runs) = rayon::join(
        || Scans::measure(opts, &paper),
        || Runs::measure(opts, &paper),
    );
    let paper_run = runs.paper_run?;
    let tilt = |k: PlantKind| {
        paper_run
            .trace(k)
            .map_or(f64::NAN, |t| t.final_state()[2].abs())
    };
    let final_tilt = (tilt(PlantKind::Physics), tilt(PlantKind::Analytic));
    let (physics, analytic) = scans.sampled?;
    let (paper_ratio_s, paper_ratio_identity) = runs.paper_attenuation?;
    let ilmi_run = runs.ilmi_run?;
    let (ilmi_gamma, ilmi_gamma_stated) = runs.ilmi_certificate?;
    let [euler, euler_bounded, printed_rules, printed_rules_jacobian_b] = scans.discrete?;
    Ok(CartPendulumStudy {
        options: opts.clone(),
        model: check_printed_model(),
        final_tilt,
        euler,
        euler_bounded,
        printed_rules,
        printed_rules_jacobian_b,
        physics,
        analytic,
        own_hinf: scans.own_hinf?,
        own_ilmi: scans.own_ilmi?,
        paper_slack: runs.paper_slack?,
        ilmi_gamma,
        ilmi_gamma_stated,
        paper_ratio_s,
        paper_ratio_identity,
        ilmi_ratio_identity: attenuation(&ilmi_run.traces[0])?,
        unit_variance: runs.unit_variance?,
    })
}

/// The region scans of [`run`], each kept as its `Result` so that [`run`] reports the error a
/// sequential run would have met first.
struct Scans {
    /// Regions (physics, analytic) of the printed gains on the sampled plant.
    sampled: Result<(Region, Region)>,
    /// Regions on the discrete models: Euler, Euler with 100 N, printed rules, with the Euler B.
    discrete: Result<[Region; 4]>,
    /// Regions (physics, analytic) of the sandbox's own gains, if asked for.
    own_hinf: Result<Option<(Region, Region)>>,
    own_ilmi: Result<Option<(Region, Region)>>,
}

impl Scans {
    /// The scans as parallel tasks.
    fn measure(opts: &Options, paper: &Scenario) -> Self {
        let own = |path: &str| -> Result<Option<(Region, Region)>> {
            if !opts.own_regions {
                return Ok(None);
            }
            Ok(Some(sampled_regions(opts, &load(opts, path)?)?))
        };
        let ((sampled, discrete), (own_hinf, own_ilmi)) = rayon::join(
            || rayon::join(|| sampled_regions(opts, paper), || discrete_regions(opts)),
            || rayon::join(|| own(HINF_SCENARIO), || own(ILMI_SCENARIO)),
        );
        Self {
            sampled,
            discrete,
            own_hinf,
            own_ilmi,
        }
    }
}

/// The four discrete-model regions, in [`Scans::discrete`]'s order.
fn discrete_regions(opts: &Options) -> Result<[Region; 4]> {
    Ok([
        discrete_region(opts, DiscreteModel::Euler { bound: None })?,
        discrete_region(opts, DiscreteModel::Euler { bound: Some(100.0) })?,
        discrete_region(opts, DiscreteModel::PrintedRules { jacobian_b: false })?,
        discrete_region(opts, DiscreteModel::PrintedRules { jacobian_b: true })?,
    ])
}

/// The runs and designs of [`run`], each kept as its `Result` (as [`Scans`]).
struct Runs {
    /// The printed gains on the sampled plant from the scenario's θ₀.
    paper_run: Result<RunReport>,
    paper_attenuation: Result<(f64, f64)>,
    /// The sandbox's ILMI gains under the paper's noise, delay and ΔA.
    ilmi_run: Result<RunReport>,
    ilmi_certificate: Result<(f64, Option<f64>)>,
    paper_slack: Result<Option<f64>>,
    unit_variance: Result<(f64, f64)>,
}

impl Runs {
    /// The runs and designs as parallel tasks.
    fn measure(opts: &Options, paper: &Scenario) -> Self {
        let ilmi = || run_recording_to(&load(opts, ILMI_PERTURBED_SCENARIO)?, None);
        let ((paper_run, paper_attenuation), ((ilmi_run, unit_variance), designs)) = rayon::join(
            || rayon::join(|| run_recording_to(paper, None), || paper_attenuation(opts)),
            || {
                rayon::join(
                    || rayon::join(ilmi, || unit_variance(opts)),
                    || rayon::join(|| ilmi_certificate(opts), || paper_theorem1_slack(opts)),
                )
            },
        );
        let (ilmi_certificate, paper_slack) = designs;
        Self {
            paper_run,
            paper_attenuation,
            ilmi_run,
            ilmi_certificate,
            paper_slack,
            unit_variance,
        }
    }
}

fn load(opts: &Options, rel: &str) -> Result<Scenario> {
    Scenario::load(&opts.root.join(rel))
}

fn attenuation(t: &Trace) -> Result<f64> {
    crate::metrics::attenuation(t).ok_or_else(|| Error::Design {
        message: "the perturbed run recorded no disturbance".into(),
        help: Some("the bundled perturbed scenarios carry a [disturbance]: restore them".into()),
    })
}

/// The printed gains as T-S rule gains, in the bundled rule order (−88°, 0, +88°).
fn printed_gains() -> Vec<DMatrix<f64>> {
    [GAIN_OUTER, GAIN_UPRIGHT, GAIN_OUTER]
        .iter()
        .map(|g| DMatrix::from_row_slice(1, 4, g))
        .collect()
}

/// The bundled gains file must hold the printed gains (eq. (22)) to their four digits.
fn check_printed_gains(root: &Path) -> Result<()> {
    let path = root.join(PAPER_GAINS);
    let (_, gains) = read_gains(&path)?;
    let same = gains.len() == 3
        && gains
            .iter()
            .zip(printed_gains())
            .all(|(a, b)| a.shape() == b.shape() && (a - b).amax() < 1e-12);
    if same {
        Ok(())
    } else {
        Err(Error::input(
            crate::error::Location::file(&path),
            "the gains file does not hold the paper's printed gains (eq. (22))",
            "restore the bundled file: F1 = F3 = [−5.2530, −1.0054, −43.6819, −9.2813], F2 = [−5.1953, −18.5910, −49.8976, −9.2234]",
        ))
    }
}

fn sampled_regions(opts: &Options, s: &Scenario) -> Result<(Region, Region)> {
    let r = convergence_region(s, "theta", opts.band, opts.step, opts.max, opts.tol)?;
    let of = |k: PlantKind| {
        r.iter()
            .find(|x| x.plant == k)
            .map(Region::from_result)
            .ok_or_else(|| Error::Design {
                message: format!("the region scan ran no {} plant", k.name()),
                help: Some("the bundled PDC scenarios run both plants".into()),
            })
    };
    Ok((of(PlantKind::Physics)?, of(PlantKind::Analytic)?))
}

fn triangles(deg: f64) -> Memberships {
    let c = deg.to_radians();
    Memberships::Triangular {
        centers: vec![-c, 0.0, c],
    }
}

/// The paper's own Euler map (1): rules from its Jacobian at θ (J = 0, T = 0.1 s).
fn euler_rule(model: &CartPendulum, theta: f64) -> crate::models::ts::TsRule {
    let point = DVector::from_vec(vec![0.0, 0.0, theta, 0.0]);
    // One rule: its memberships play no part in the discretised matrices.
    let one = Memberships::Triangular {
        centers: vec![theta - 1.0, theta],
    };
    TsModel::from_model(model, &[point], 2, one)
        .discretize(PERIOD_S, false)
        .remove(0)
}

/// Entries of a printed rule (A, B, a) off by more than print precision from `rule`.
fn mismatches(k: usize, rule: &crate::models::ts::TsRule) -> Vec<String> {
    let mut out = Vec::new();
    for i in 0..4 {
        for (j, printed) in PRINTED_A[k][i].iter().enumerate() {
            let ours = rule.a[(i, j)] - if (i, j) == (0, 0) { RHO_DELAY } else { 0.0 };
            if (ours - printed).abs() > PRINT_TOL {
                out.push(format!(
                    "A{}({},{}) printed {printed} vs {ours:.4}",
                    k + 1,
                    i + 1,
                    j + 1,
                ));
            }
        }
        if (rule.b[i] - PRINTED_B[i]).abs() > PRINT_TOL {
            out.push(format!(
                "B{}({}) printed {} vs {:.4}",
                k + 1,
                i + 1,
                PRINTED_B[i],
                rule.b[i]
            ));
        }
        if (rule.affine[i] - PRINTED_AFFINE[k][i]).abs() > PRINT_TOL {
            out.push(format!(
                "a{}({}) printed {} vs {:.4}",
                k + 1,
                i + 1,
                PRINTED_AFFINE[k][i],
                rule.affine[i]
            ));
        }
    }
    out
}

/// The printed rules (rule 1 at +88°, 2 upright, 3 at −88°, as printed) against the Jacobians.
pub fn check_printed_model() -> ModelCheck {
    let model = CartPendulum::paper();
    let deg88 = RULE_ANGLE_DEG.to_radians();
    let upright_mismatches = mismatches(1, &euler_rule(&model, 0.0));
    let mut outer_mismatches = mismatches(0, &euler_rule(&model, deg88));
    outer_mismatches.extend(mismatches(2, &euler_rule(&model, -deg88)));
    let a1 = DMatrix::from_fn(4, 4, |i, j| PRINTED_A[0][i][j]);
    let worst = |theta: f64| {
        let a = euler_rule(&model, theta).a;
        (0..16)
            .skip(1) // A(1,1): the delay split
            .map(|k| (a[(k % 4, k / 4)] - a1[(k % 4, k / 4)]).abs())
            .fold(0.0, f64::max)
    };
    ModelCheck {
        upright_mismatches,
        outer_mismatches,
        a1_at_90: worst(std::f64::consts::FRAC_PI_2),
        a1_at_88: worst(deg88),
        b4_at_88: euler_rule(&model, deg88).b[3],
    }
}

/// A discrete-time closed loop at T = 0.1 s under the printed gains.
#[derive(Clone, Copy, Debug)]
enum DiscreteModel {
    /// The paper's Euler map (1) of the point-mass model, with an optional force bound (N).
    Euler { bound: Option<f64> },
    /// The printed T-S rules (18) blended, undelayed (A(1,1) = 1), rule 1 at +88°; with
    /// `jacobian_b` the outer rules take the Euler map's B at ±88° instead of the printed one.
    PrintedRules { jacobian_b: bool },
}

/// One step of the printed rule model: x⁺ = Σ hᵢ(θ) (Aᵢ x + Bᵢ u + aᵢ), with `b_outer` the B
/// of the outer rules (the printed one, or the Euler map's at ±88°).
fn printed_rules_step(w: &[f64], x: &DVector<f64>, u: f64, b_outer: &DVector<f64>) -> DVector<f64> {
    // Weights come in the membership order −88°, 0, +88°; printed rule 1 is the +88° one.
    let order = [2, 1, 0];
    let mut next = DVector::zeros(4);
    for (h, k) in w.iter().zip(order) {
        let mut a = DMatrix::from_fn(4, 4, |i, j| PRINTED_A[k][i][j]);
        a[(0, 0)] += RHO_DELAY;
        let b = if k == 1 {
            DVector::from_column_slice(&PRINTED_B)
        } else {
            b_outer.clone()
        };
        let aff = DVector::from_column_slice(&PRINTED_AFFINE[k]);
        next += (a * x + b * u + aff) * *h;
    }
    next
}

/// Whether the loop returns to rest from θ₀ within 10 s: finite, |x| ≤ 1e6 throughout (the
/// scenarios' divergence bound) and |θ| ≤ band over the last second, as [`convergence_region`].
fn discrete_converges(model: DiscreteModel, theta0: f64, band: f64) -> bool {
    let plant = CartPendulum::paper();
    let memberships = triangles(RULE_ANGLE_DEG);
    let gains = printed_gains();
    let b_outer = match model {
        // B of the Euler map is even in θ, so the +88° one serves both outer rules.
        DiscreteModel::PrintedRules { jacobian_b: true } => {
            euler_rule(&plant, RULE_ANGLE_DEG.to_radians())
                .b
                .column(0)
                .into_owned()
        }
        _ => DVector::from_column_slice(&PRINTED_B),
    };
    let steps = (10.0 / PERIOD_S).round() as usize;
    let mut x = DVector::from_vec(vec![0.0, 0.0, theta0, 0.0]);
    for k in 1..=steps {
        let w = memberships.weights(x[2]);
        let mut u: f64 = -w
            .iter()
            .zip(&gains)
            .map(|(h, f)| (f * &x)[0] * h)
            .sum::<f64>();
        x = match model {
            DiscreteModel::Euler { bound } => {
                if let Some(b) = bound {
                    u = u.clamp(-b, b);
                }
                euler_step(&plant, &x, &DVector::from_element(1, u), PERIOD_S)
            }
            DiscreteModel::PrintedRules { .. } => printed_rules_step(&w, &x, u, &b_outer),
        };
        if x.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
            return false;
        }
        if k as f64 * PERIOD_S >= 9.0 - 1e-9 && x[2].abs() > band {
            return false;
        }
    }
    true
}

/// Scan then bisection over θ₀, as [`convergence_region`] does for a scenario.
fn discrete_region(opts: &Options, model: DiscreteModel) -> Result<Region> {
    let mut runs = 0;
    let mut ok = |v: f64| {
        runs += 1;
        discrete_converges(model, v, opts.band)
    };
    let (mut lo, mut hi) = (0.0, None);
    let mut v = opts.step;
    while v <= opts.max + 1e-12 {
        if ok(v) {
            lo = v;
            v += opts.step;
        } else {
            hi = Some(v);
            break;
        }
    }
    if let Some(mut h) = hi {
        while h - lo > opts.tol {
            let mid = 0.5 * (lo + h);
            if ok(mid) {
                lo = mid;
            } else {
                h = mid;
            }
        }
        hi = Some(h);
    }
    Ok(Region {
        largest: lo,
        first_failure: hi,
        runs,
    })
}

/// Theorem 1 on the printed model with the printed gains and S at γ² = 0.32 (one P-step with
/// the gains kept): None if certified, else the least slack t the design reports.
fn paper_theorem1_slack(opts: &Options) -> Result<Option<f64>> {
    let spec = Spec::load(&opts.root.join(PAPER_CHECK_SPEC))?;
    match spec.solve() {
        Ok(r) if r.ilmi.as_ref().is_some_and(|d| d.certified()) => Ok(None),
        Ok(r) => Err(Error::Design {
            message: format!(
                "the paper's Theorem 1 check returned no ILMI record: {}",
                r.certificate
            ),
            help: None,
        }),
        Err(Error::Design { message, help }) => {
            let slack = message
                .split("the slack is ")
                .nth(1)
                .and_then(|s| s.split(' ').next())
                .and_then(|s| s.trim_end_matches([',', ';', ')']).parse().ok());
            slack.map(Some).ok_or(Error::Design { message, help })
        }
        Err(e) => Err(e),
    }
}

/// The least γ Theorem 1 certifies for the committed ILMI gains (gains kept, one P-step and the
/// γ LMI), and the γ the gains file states.
fn ilmi_certificate(opts: &Options) -> Result<(f64, Option<f64>)> {
    let mut spec = Spec::load(&opts.root.join(ILMI_SPEC))?;
    let gains = opts.root.join(ILMI_GAINS);
    spec.file.design.keep_gains = true;
    spec.file.design.minimize_gamma = true;
    spec.file.design.initial_gains = Some(
        std::path::absolute(&gains)
            .map_err(|e| Error::io("cannot resolve the ILMI gains file", &gains, e))?,
    );
    let report = spec.solve()?;
    let d = report.ilmi.ok_or_else(|| Error::Design {
        message: "the ILMI check returned no ILMI record".into(),
        help: None,
    })?;
    let stated = read_gains(&gains)?.0.gamma;
    Ok((d.gamma_least, stated))
}

/// Σ xᵀS x / Σ v² at the controller period (the held v sampled once per period).
fn weighted_ratio(t: &Trace, s: &DMatrix<f64>, every: usize) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for k in (0..t.t_s.len()).step_by(every.max(1)) {
        let x = DVector::from_fn(4, |i, _| t.states[i][k]);
        num += (x.transpose() * s * &x)[0];
        den += t.disturbance.get(k).map_or(0.0, |d| d * d);
    }
    num / den
}

/// The printed gains under E v(k) (std 0.3), the delay and ΔA: the ratio with the printed S
/// and with S = I.
fn paper_attenuation(opts: &Options) -> Result<(f64, f64)> {
    let run = run_recording_to(&load(opts, PAPER_PERTURBED_SCENARIO)?, None)?;
    let t = &run.traces[0];
    let s = DMatrix::from_fn(4, 4, |i, j| WEIGHT_S[i][j]);
    let every = (PERIOD_S / run.dt_s).round() as usize;
    Ok((weighted_ratio(t, &s, every), attenuation(t)?))
}

/// The printed gains at the paper's unit variance: |θ(60 s)| and the peak applied force.
fn unit_variance(opts: &Options) -> Result<(f64, f64)> {
    let path = opts.root.join(PAPER_PERTURBED_SCENARIO);
    let text =
        std::fs::read_to_string(&path).map_err(|e| Error::io("cannot read scenario", &path, e))?;
    if !text.contains("std = 0.3") {
        return Err(Error::input(
            crate::error::Location::file(&path),
            "the perturbed scenario no longer has `std = 0.3`",
            "restore the bundled scenario (its noise std is edited to the paper's 1.0 here)",
        ));
    }
    let s = Scenario::parse(&path, text.replacen("std = 0.3", "std = 1.0", 1))?;
    let run = run_recording_to(&s, None)?;
    let t = &run.traces[0];
    Ok((t.final_state()[2].abs(), t.peak_input()[0]))
}

impl CartPendulumStudy {
    /// The report: the body, the measured table and one verdict per published number.
    pub fn report(&self) -> Reproduction {
        Reproduction {
            citation: CITATION,
            markdown: self.markdown(),
            csv: self.csv(),
            headlines: self.headlines(),
        }
    }

    fn region_text(&self, r: &Region) -> String {
        r.describe(self.options.max)
    }

    /// The finite-tilt statement in words (or, if a scan found no boundary, that it found none).
    pub fn finite_tilt_statement(&self) -> String {
        let all_bounded = [self.euler, self.physics, self.analytic]
            .iter()
            .all(|r| r.first_failure.is_some());
        let lead = if all_bounded {
            "The printed T-S PDC gains (eq. (22)) converge only up to a finite initial tilt"
        } else {
            "The printed T-S PDC gains (eq. (22)) were scanned for a finite initial tilt"
        };
        format!(
            "{lead}: θ₀ up to {} on the paper's discrete Euler model (eq. (1), T = 0.1 s, no force \
             bound; {} with the sandbox's 100 N bound), and on the sampled continuous plant up to \
             {} (physics) and {} (analytic twin), where the paper claims global stability. A scan \
             that found no failure up to its limit is given as \"≥ max\".",
            self.region_text(&self.euler),
            self.region_text(&self.euler_bounded),
            self.region_text(&self.physics),
            self.region_text(&self.analytic),
        )
    }

    fn markdown(&self) -> String {
        let o = &self.options;
        let mut s = String::from("## Cart-pendulum: T-S PDC with printed gains\n\n");
        s.push_str(&self.finite_tilt_statement());
        s.push_str("\n\n");
        s.push_str(&format!(
            "Convergence: |θ| ≤ {} rad over the last second of a 10 s run, no divergence; θ₀ \
             scanned from {} to {} rad in steps of {}, then bisected to {} rad.\n\n",
            o.band, o.step, o.max, o.step, o.tol
        ));
        s.push_str("| gains | model | region θ₀ |\n|---|---|---|\n");
        for ((gains, _), (model, _), r) in self.region_rows() {
            s.push_str(&format!(
                "| {gains} | {model} | {} |\n",
                self.region_text(&r)
            ));
        }
        s.push_str(&format!(
            "\nThe printed rule model (eq. (18)) does not describe the Euler map away from upright: \
             A₁ matches the Jacobian at 90° to {:.1e} but differs at the stated 88° by {:.1e}; \
             entries beyond print precision: {}.\n",
            self.model.a1_at_90,
            self.model.a1_at_88,
            self.model.outer_mismatches.join("; ")
        ));
        s.push_str(&format!(
            "\nTheorem 1 on the printed model, gains and S at γ² = {GAMMA_SQUARED}: {}. The \
             sandbox's own ILMI design (rules at ±60°, S = I, delay, ΔA and affine terms) \
             certifies γ = {:.3} for its committed gains (file: {}); under the paper's E v(k) at \
             std 0.3, the delay and ΔA its closed loop measures Σ xᵀx / Σ v² = {:.2} (γ² = {:.1}), \
             the printed gains {:.2} with S = I and {:.4} with the printed S.\n",
            match self.paper_slack {
                Some(t) => format!("not certified, least slack t = {t:+.3e} (t < 0 certifies)"),
                None => "certified".into(),
            },
            self.ilmi_gamma,
            self.ilmi_gamma_stated
                .map_or("no γ stated".into(), |g| format!("γ = {g:.3}")),
            self.ilmi_ratio_identity,
            self.ilmi_gamma * self.ilmi_gamma,
            self.paper_ratio_identity,
            self.paper_ratio_s,
        ));
        s
    }

    /// (gains, model, region) rows of the region table, with their CSV keys.
    fn region_rows(&self) -> Vec<RegionRow> {
        let p = ("printed (eq. (22))", "printed");
        let mut rows = vec![
            (p, ("Euler model (1), no force bound", "euler"), self.euler),
            (
                p,
                ("Euler model (1), 100 N bound", "euler_100n"),
                self.euler_bounded,
            ),
            (
                p,
                ("printed T-S rules (18)", "printed_rules"),
                self.printed_rules,
            ),
            (
                p,
                (
                    "printed T-S rules (18), outer B from the Euler map",
                    "printed_rules_jacobian_b",
                ),
                self.printed_rules_jacobian_b,
            ),
            (p, ("sampled plant, physics", "physics"), self.physics),
            (p, ("sampled plant, analytic", "analytic"), self.analytic),
        ];
        for (name, own) in [
            (("sandbox PDC H∞", "hinf"), self.own_hinf),
            (("sandbox ILMI", "ilmi"), self.own_ilmi),
        ] {
            if let Some((ph, an)) = own {
                rows.push((name, ("sampled plant, physics", "physics"), ph));
                rows.push((name, ("sampled plant, analytic", "analytic"), an));
            }
        }
        rows
    }

    fn csv(&self) -> String {
        let mut s = String::from("quantity,gains,model,value,unit\n");
        for ((_, gains), (_, model), r) in self.region_rows() {
            // An empty first failure: none up to the scan's limit (the region is ≥ max).
            let failure = r.first_failure.map_or(String::new(), |f| f.to_string());
            s.push_str(&format!(
                "region_theta0,{gains},{model},{},rad\n",
                r.largest
            ));
            s.push_str(&format!(
                "region_first_failure,{gains},{model},{failure},rad\n"
            ));
        }
        let rows = [
            (
                "final_abs_theta",
                "printed",
                "physics",
                self.final_tilt.0,
                "rad",
            ),
            (
                "final_abs_theta",
                "printed",
                "analytic",
                self.final_tilt.1,
                "rad",
            ),
            (
                "theorem1_slack",
                "printed",
                "printed_rules",
                self.paper_slack.unwrap_or(f64::NAN),
                "1",
            ),
            ("certified_gamma", "ilmi", "own_rules", self.ilmi_gamma, "1"),
            (
                "ratio_xSx_vv_printed_S",
                "printed",
                "analytic",
                self.paper_ratio_s,
                "1",
            ),
            (
                "ratio_xx_vv",
                "printed",
                "analytic",
                self.paper_ratio_identity,
                "1",
            ),
            (
                "ratio_xx_vv",
                "ilmi",
                "analytic",
                self.ilmi_ratio_identity,
                "1",
            ),
            (
                "unit_variance_final_abs_theta",
                "printed",
                "analytic",
                self.unit_variance.0,
                "rad",
            ),
            (
                "unit_variance_peak_force",
                "printed",
                "analytic",
                self.unit_variance.1,
                "N",
            ),
        ];
        for (q, g, m, v, u) in rows {
            s.push_str(&format!("{q},{g},{m},{v},{u}\n"));
        }
        s
    }
}

impl CartPendulumStudy {
    /// One headline per published number or claim, with its verdict.
    pub fn headlines(&self) -> Vec<Headline> {
        let mut h = vec![self.balance_headline()];
        h.extend(self.region_headlines());
        h.extend(self.model_headlines());
        h.extend(self.gamma_headlines());
        h.push(Headline {
            quantity: "ILMI iterations to a feasible point (text after eq. (21))".into(),
            paper: format!("{ILMI_ITERATIONS}"),
            sandbox: "not counted here".into(),
            paper_value: Some(ILMI_ITERATIONS as f64),
            sandbox_value: None,
            unit: None,
            verdict: Verdict::NotComparable {
                why: "the paper gives neither its starting gains nor its stopping rule, and the \
                      sandbox's own ILMI descent follows the rounding of the BLAS kernel (least γ \
                      8.43–8.77 across OpenBLAS kernels), so a count would compare paths, not \
                      designs"
                    .into(),
            },
        });
        h
    }

    fn balance_headline(&self) -> Headline {
        let (p, a) = self.final_tilt;
        let ok = p < 1e-3 && a < 1e-3;
        Headline {
            quantity: "printed gains (eq. (22)) balance the sampled plant from θ₀ = 0.3 rad".into(),
            paper: "stable (Figs. 3–6)".into(),
            sandbox: format!("|θ(10 s)| = {p:.1e} rad (physics), {a:.1e} rad (analytic)"),
            paper_value: None,
            sandbox_value: finite(p),
            unit: Some("rad".into()),
            verdict: if ok {
                Verdict::Reproduced {
                    tolerance: "|θ(10 s)| < 1e-3 rad on both plants; the paper does not print its \
                                initial state, 0.3 rad is the sandbox's"
                        .into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the pole is not back upright after 10 s".into(),
                }
            },
        }
    }

    fn region_verdict(&self, r: &Region, why: &str) -> Verdict {
        match r.first_failure {
            Some(f) => Verdict::NotReproduced {
                reason: format!("the region is finite: the loop fails from θ₀ = {f:.3} rad; {why}"),
            },
            None => Verdict::Reproduced {
                tolerance: format!(
                    "no failure up to the scan's limit {:.3} rad (not a proof of global stability)",
                    self.options.max
                ),
            },
        }
    }

    fn region_headlines(&self) -> Vec<Headline> {
        let claim = "global stability (after Figs. 3–6)";
        let euler_why = format!(
            "this is the paper's own plant model, and the region is {} with a 100 N force \
             bound too, so neither the sandbox's plant nor saturation explains it: Theorem 1 does \
             not certify the printed gains (below)",
            self.region_text(&self.euler_bounded)
        );
        let plant_why = format!(
            "close to the {} of the paper's own Euler model, so the finite region belongs to the \
             printed gains, not to the sandbox's plant (which adds the hold between samples and \
             the URDF's 100 N bound)",
            self.region_text(&self.euler)
        );
        let q = "convergence region θ₀, printed gains,";
        let mut h: Vec<Headline> = [
            (
                "the paper's discrete Euler model (1)",
                self.euler,
                &euler_why,
            ),
            (
                "sampled continuous plant (physics)",
                self.physics,
                &plant_why,
            ),
            (
                "sampled continuous plant (analytic)",
                self.analytic,
                &plant_why,
            ),
        ]
        .into_iter()
        .map(|(model, r, why)| Headline {
            quantity: format!("{q} {model}"),
            paper: claim.into(),
            sandbox: self.region_text(&r),
            paper_value: None,
            sandbox_value: finite(r.value(self.options.max)),
            unit: Some("rad".into()),
            verdict: self.region_verdict(&r, why),
        })
        .collect();
        let rules_why = format!(
            "on this model only: its outer rules keep the upright B (B₁(4) = {}, the Euler \
             map's is {:.4} at 88°), so the force keeps its upright authority over θ at any \
             tilt; with the Euler map's B there the region is {}",
            PRINTED_B[3],
            self.model.b4_at_88,
            self.region_text(&self.printed_rules_jacobian_b)
        );
        let r = self.printed_rules;
        h.insert(
            1,
            Headline {
                quantity: format!("{q} the printed T-S rule model (18)"),
                paper: claim.into(),
                sandbox: self.region_text(&r),
                paper_value: None,
                sandbox_value: finite(r.value(self.options.max)),
                unit: Some("rad".into()),
                verdict: match self.region_verdict(&r, &rules_why) {
                    Verdict::Reproduced { tolerance } => Verdict::Reproduced {
                        tolerance: format!("{tolerance}; {rules_why}"),
                    },
                    v => v,
                },
            },
        );
        h
    }

    fn model_headlines(&self) -> Vec<Headline> {
        let m = &self.model;
        let upright = Headline {
            quantity: "upright rule A₂, B₂ (eq. (18)) against the Jacobian of the Euler map (1)"
                .into(),
            paper: "printed matrices".into(),
            sandbox: if m.upright_mismatches.is_empty() {
                "every entry within 6e-4".into()
            } else {
                m.upright_mismatches.join("; ")
            },
            paper_value: None,
            sandbox_value: None,
            unit: None,
            verdict: if m.upright_mismatches.is_empty() {
                Verdict::Reproduced {
                    tolerance: "6e-4 per entry (four printed digits)".into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the upright Jacobian differs from the print".into(),
                }
            },
        };
        let outer = Headline {
            quantity: "off-equilibrium rules A₁, A₃, B₁, B₃, a₁, a₃ at ±88° (eq. (18))".into(),
            paper: "printed matrices".into(),
            sandbox: format!("{} entries beyond 6e-4", m.outer_mismatches.len()),
            paper_value: None,
            sandbox_value: Some(m.outer_mismatches.len() as f64),
            unit: None,
            verdict: if m.outer_mismatches.is_empty() {
                Verdict::Reproduced {
                    tolerance: "6e-4 per entry (four printed digits)".into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: format!(
                        "A₁ is the Jacobian at 90° (within {:.1e}), not at 88° ({:.1e} off); \
                         B₁ = B₃ = B₂ ignores the angle; a₁ is the affine term at −90°; \
                         A₃(2,4) = 0.0464 has no counterpart",
                        m.a1_at_90, m.a1_at_88
                    ),
                }
            },
        };
        vec![upright, outer]
    }

    fn gamma_headlines(&self) -> Vec<Headline> {
        let g_paper = GAMMA_SQUARED.sqrt();
        let theorem = Headline {
            quantity: "Theorem 1 certifies the printed gains at γ² = 0.32 with the printed S \
                       (eq. (9), (18)–(22))"
                .into(),
            paper: format!("feasible, γ = {g_paper:.3}"),
            sandbox: match self.paper_slack {
                Some(t) => format!("not certified: least slack t = {t:+.2e}, no γ certifies them"),
                None => "certified".into(),
            },
            // The sandbox certifies no γ: its number is the slack t, another quantity.
            paper_value: Some(g_paper),
            sandbox_value: None,
            unit: None,
            verdict: match self.paper_slack {
                Some(_) => Verdict::NotReproduced {
                    reason: "no common P, P_d across the rule pairs: each printed rule alone is \
                             certified, the pairs are not (the printed rules are not the Euler \
                             map's, see above)"
                        .into(),
                },
                None => Verdict::Reproduced {
                    tolerance: "a certificate (t < 0) at the printed γ".into(),
                },
            },
        };
        let measured = Headline {
            quantity: "Σ xᵀS x / Σ v² of the printed gains under E v(k), the delay and ΔA \
                       (analytic twin, 60 s)"
                .into(),
            paper: format!("< γ² = {GAMMA_SQUARED}"),
            sandbox: format!("{:.4} (noise std 0.3)", self.paper_ratio_s),
            paper_value: Some(GAMMA_SQUARED),
            sandbox_value: finite(self.paper_ratio_s),
            unit: None,
            verdict: if self.paper_ratio_s < GAMMA_SQUARED {
                Verdict::Reproduced {
                    tolerance:
                        "below the bound (a bound: any value under 0.32 agrees); at std 0.3, \
                                not the paper's unit variance"
                            .into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the measured ratio exceeds the claimed bound".into(),
                }
            },
        };
        vec![
            theorem,
            measured,
            self.unit_variance_headline(),
            self.own_gamma_headline(),
        ]
    }

    fn unit_variance_headline(&self) -> Headline {
        let (theta, peak) = self.unit_variance;
        let falls = theta > 1.0;
        Headline {
            quantity: "printed gains under the paper's unit-variance v(k) (analytic twin, 60 s)"
                .into(),
            paper: format!("stable, variance {NOISE_VARIANCE}"),
            sandbox: format!("|θ(60 s)| = {theta:.2} rad, peak force {peak:.1} N"),
            // The paper's number is the noise's variance, not the quantity.
            paper_value: None,
            sandbox_value: finite(theta),
            unit: Some("rad".into()),
            verdict: if falls {
                Verdict::NotReproduced {
                    reason: "the pole falls: kicks of 0.2 rad rms every 0.1 s drive the force to \
                             the sandbox's 100 N bound (the paper states no bound; a run without \
                             it is not part of this report)"
                        .into(),
                }
            } else {
                Verdict::Reproduced {
                    tolerance: "|θ(60 s)| ≤ 1 rad: the pole stays up".into(),
                }
            },
        }
    }

    fn own_gamma_headline(&self) -> Headline {
        Headline {
            quantity: "γ certified by Theorem 1 (sandbox ILMI gains) and the closed loop's \
                       measured Σ xᵀx / Σ v²"
                .into(),
            paper: format!("γ = {:.3} (γ² = {GAMMA_SQUARED})", GAMMA_SQUARED.sqrt()),
            sandbox: format!(
                "γ = {:.3} (γ² = {:.1}), measured {:.2} at noise std 0.3",
                self.ilmi_gamma,
                self.ilmi_gamma * self.ilmi_gamma,
                self.ilmi_ratio_identity
            ),
            paper_value: Some(GAMMA_SQUARED.sqrt()),
            sandbox_value: finite(self.ilmi_gamma),
            unit: None,
            verdict: Verdict::NotComparable {
                why:
                    "the paper's S is a solver output (eq. (21)) that makes its bound as weak as S \
                      is small; the sandbox fixes S = I on its own rules (at ±60°) of the URDF's \
                      model, so the two γ bound different sums"
                        .into(),
            },
        }
    }
}
