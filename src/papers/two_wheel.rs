//! The two-wheel inverted pendulum study of
//!
//! > Farooqui, U. A. and Tiwari, C. M. (2022). A dynamical model of a mobile inverted pendulum
//! > with linear and non linear controllers with time difference. Vol. 71 No. 4, pp. 1044–1062
//! > (published 19 August 2022; the journal's name and a DOI are not in the text).
//!
//! Per controller scenario and loop delay: the indices εe (RMS of one state about 0, the paper's
//! eq. (22)) and εu (RMS input, eq. (23)) of a run, and the convergence region of that state found
//! by search, per plant, beside the paper's experimental averages (its Table 3); and the LQR gain
//! for the paper's W and R (eq. (18)) beside the gain it prints, with the closed-loop eigenvalues
//! of both on the scenario's model and on the paper's own model (eq. (11), printed parameters).

use std::borrow::Cow;
use std::fmt::Write as _;

use nalgebra::{DMatrix, DVector};

use super::controller_kind;
use super::finite;
use super::report::{Citation, Headline, Reproduction, Verdict};
use crate::error::{Error, Result};
use crate::metrics::rms_indices;
use crate::models::two_wheel_pendulum::{TwoWheelPendulum, Variant};
use crate::models::Model;
use crate::region::convergence_region;
use crate::runner::run_recording_to;
use crate::scenario::Scenario;

/// The paper, as its first page gives it.
pub const CITATION: Citation = Citation {
    authors: Cow::Borrowed("Farooqui, U. A. and Tiwari, C. M."),
    title: Cow::Borrowed("A dynamical model of a mobile inverted pendulum with linear and non linear controllers with time difference"),
    venue: Cow::Borrowed("Vol. 71 No. 4, pp. 1044–1062, published 19 August 2022 (the text names no journal)"),
    year: 2022,
    doi: None,
};

/// The bundled scenarios of the comparison (paths from the repository root).
pub const DEFAULT_SCENARIOS: [&str; 3] = [
    "scenarios/two_wheel_pid.toml",
    "scenarios/two_wheel_lqr_kalman.toml",
    "scenarios/two_wheel_fuzzy_pd.toml",
];

/// One row of the paper's Table 3: the average over its 11 experimental runs on the real robot of
/// εe (eq. (22); the table prints no unit, degrees by their size) and εu (eq. (23), % of the motor
/// command).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table3Row {
    /// The scenario `[controller] kind` that plays this controller.
    pub controller: &'static str,
    /// The paper's name of the controller.
    pub label: &'static str,
    pub eps_e: f64,
    pub eps_u_percent: f64,
}

/// The paper's Table 3, as printed.
pub const TABLE3: [Table3Row; 3] = [
    Table3Row {
        controller: "pid",
        label: "PID",
        eps_e: 1.95,
        eps_u_percent: 37.7719,
    },
    Table3Row {
        controller: "lqr",
        label: "LQR with Kalman filter",
        eps_e: 1.1559,
        eps_u_percent: 26.4835,
    },
    Table3Row {
        controller: "fuzzy_pd",
        label: "fuzzy PD",
        eps_e: 0.7689,
        eps_u_percent: 12.4778,
    },
];

/// The paper's Tables 4 and 5: the ratios of the linear controllers' averages to the fuzzy PD's,
/// and the controller each table's last column names as having the least error (Table 4, εe) or
/// the least control effort (Table 5, εu).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatioTable {
    /// "Table 4" or "Table 5".
    pub table: &'static str,
    /// The index the ratios are of.
    pub index: &'static str,
    pub pid_over_fuzzy: f64,
    pub lqr_over_fuzzy: f64,
    /// The controller kind the "least" column names.
    pub least: &'static str,
}

/// The paper's Tables 4 (εe) and 5 (εu), as printed.
pub const RATIO_TABLES: [RatioTable; 2] = [
    RatioTable {
        table: "Table 4",
        index: "εe",
        pid_over_fuzzy: 2.5361,
        lqr_over_fuzzy: 1.5033,
        least: "lqr",
    },
    RatioTable {
        table: "Table 5",
        index: "εu",
        pid_over_fuzzy: 3.0271,
        lqr_over_fuzzy: 2.1224,
        least: "lqr",
    },
];

/// The Table 3 row of a controller kind, if the paper has one.
pub fn table3(controller: &str) -> Option<&'static Table3Row> {
    TABLE3.iter().find(|r| r.controller == controller)
}

/// The paper's printed LQR gain (after its eq. (18): W = diag(1, 190, 1, 0.7), R = 0.1), state
/// order [x, tilt, ẋ, tilt rate], u = −K x with its θ from the horizontal.
pub const PAPER_LQR_K: [f64; 4] = [3.1623, 44.1759, 6.2140, 0.3223];
/// The LQR weights of eq. (18): the diagonal of W and R.
pub const PAPER_LQR_W: [f64; 4] = [1.0, 190.0, 1.0, 0.7];
pub const PAPER_LQR_R: f64 = 0.1;

/// One row: a scenario at one delay on one plant.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub scenario: String,
    /// The scenario's `[controller] kind`.
    pub controller: String,
    /// Actuator delay, s.
    pub delay_s: f64,
    pub plant: &'static str,
    /// RMS of the state, its unit.
    pub eps_e: f64,
    /// RMS of the first input, its unit, and as % of its bound.
    pub eps_u: f64,
    pub eps_u_percent: f64,
    /// Largest converging initial value of the state.
    pub region: f64,
    /// Whether the region scan found a failing initial value (false: `region` is the scan's end,
    /// and the region is at least that).
    pub region_bounded: bool,
}

/// Options of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    pub state: String,
    /// Loop delays to try, s (applied as an actuator delay; whole physics steps).
    pub delays_s: Vec<f64>,
    pub band: f64,
    pub step: f64,
    pub max: f64,
    pub tol: f64,
}

impl Default for StudyOptions {
    /// The options `loopsim reproduce two-wheel` uses by default.
    fn default() -> Self {
        Self {
            state: "tilt".into(),
            delays_s: vec![0.0, 0.002, 0.005],
            band: 0.05,
            step: 0.05,
            max: 1.5,
            tol: 2e-3,
        }
    }
}

/// Runs every scenario at every delay: the run from its own initial state gives εe, εu; the
/// search over the initial value of `state` gives the region. Each (scenario, delay) is a task of
/// the current thread pool; the rows and the error (the first in scenario, then delay order) are
/// those of the loop over scenarios and delays.
pub fn study(scenarios: &[Scenario], opts: &StudyOptions) -> Result<Vec<Row>> {
    let variants: Vec<(&Scenario, f64)> = scenarios
        .iter()
        .flat_map(|s| opts.delays_s.iter().map(move |&delay| (s, delay)))
        .collect();
    let rows = super::map_in_order(&variants, |&(s, delay)| study_one(s, delay, opts))?;
    Ok(rows.into_iter().flatten().collect())
}

/// The rows of one scenario at one delay: its run (εe, εu) and its region search, the two as
/// parallel tasks.
fn study_one(s: &Scenario, delay: f64, opts: &StudyOptions) -> Result<Vec<Row>> {
    let controller = controller_kind(s);
    let mut d = s.clone();
    if d.file.loop_delays.actuator_delay_samples.is_some() {
        return Err(Error::input(
            s.locate(&["loop", "actuator_delay_samples"]),
            "the study sets the actuator delay itself",
            "remove [loop] actuator_delay_samples from the scenario",
        ));
    }
    d.file.loop_delays.actuator_delay_s = Some(delay);
    let (report, regions) = rayon::join(
        || run_recording_to(&d, None),
        || convergence_region(&d, &opts.state, opts.band, opts.step, opts.max, opts.tol),
    );
    // The run's error before the search's, as when the one ran after the other.
    let (report, regions) = (report?, regions?);
    let mut rows = Vec::new();
    for t in &report.traces {
        let i = t
            .state_names
            .iter()
            .position(|n| *n == opts.state)
            .ok_or_else(|| {
                Error::input(
                    s.locate(&["initial"]),
                    format!("unknown state `{}`", opts.state),
                    format!("the model's states are: {}", t.state_names.join(", ")),
                )
            })?;
        let (eps_e, eps_u) = rms_indices(t, i);
        let setup = d.build()?;
        let limit = setup
            .model
            .layout()
            .inputs
            .first()
            .map_or(f64::INFINITY, |u| u.limit);
        let region = regions.iter().find(|r| r.plant == t.plant);
        rows.push(Row {
            scenario: s.name(),
            controller: controller.clone(),
            delay_s: delay,
            plant: t.plant.name(),
            eps_e,
            eps_u,
            eps_u_percent: 100.0 * eps_u / limit,
            region: region.map_or(f64::NAN, |r| r.largest),
            region_bounded: region.is_some_and(|r| r.first_failure.is_some()),
        });
    }
    Ok(rows)
}

/// A row's region as a reader should take it: "≥ max" when the scan found no boundary.
fn region_text(r: &Row) -> String {
    if r.region_bounded || r.region.is_nan() {
        format!("{:.4}", r.region)
    } else {
        format!("≥ {:.4}", r.region)
    }
}

/// The rows as a markdown table with the paper's Table 3 beside them.
pub fn markdown(rows: &[Row], state: &str) -> String {
    let mut s = format!(
        "| scenario | controller | actuator delay (ms) | plant | εe ({state} RMS) | εe (°) | εu (RMS) | εu (% of bound) | region ({state}₀) | paper εe | paper εu (%) |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let (pe, pu) = table3(&r.controller).map_or(("—".to_string(), "—".to_string()), |p| {
            (p.eps_e.to_string(), p.eps_u_percent.to_string())
        });
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4e} | {:.3} | {:.4e} | {:.2} | {} | {pe} | {pu} |",
            r.scenario,
            r.controller,
            r.delay_s * 1e3,
            r.plant,
            r.eps_e,
            r.eps_e.to_degrees(),
            r.eps_u,
            r.eps_u_percent,
            region_text(r)
        );
    }
    s
}

/// The rows as CSV. The paper's εu is written to two decimals, as in earlier releases of this
/// table (Table 3 prints four).
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scenario,controller,delay_s,plant,eps_e,eps_u,eps_u_percent,region,paper_eps_e,paper_eps_u_percent\n",
    );
    for r in rows {
        let (pe, pu) = table3(&r.controller).map_or((String::new(), String::new()), |p| {
            (p.eps_e.to_string(), format!("{:.2}", p.eps_u_percent))
        });
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{pe},{pu}",
            r.scenario,
            r.controller,
            r.delay_s,
            r.plant,
            r.eps_e,
            r.eps_u,
            r.eps_u_percent,
            r.region
        );
    }
    s
}

/// The continuous LQR for the paper's W and R on one model, beside the paper's printed gain.
#[derive(Clone, Debug)]
pub struct LqrComparison {
    /// What the model is ("two_wheel_lqr_kalman", "the paper's eq. (11) model").
    pub model: String,
    /// loopsim's gain (1 × 4) and the Riccati equation's relative residual.
    pub ours: DMatrix<f64>,
    pub residual: f64,
    /// The paper's gain with the sign that makes its first entry act like loopsim's (its tilt is
    /// measured the other way).
    pub paper: DMatrix<f64>,
    /// Closed-loop eigenvalues of A − B K for loopsim's and the paper's gain.
    pub ours_eigenvalues: Vec<nalgebra::Complex<f64>>,
    pub paper_eigenvalues: Vec<nalgebra::Complex<f64>>,
}

impl LqrComparison {
    /// Computes the comparison on `model` linearised at rest (4 states, 1 input).
    pub fn on(model: &dyn Model, name: &str) -> Result<Self> {
        let n = model.state_dim();
        let (a, b) = crate::models::linearize(model, &DVector::zeros(n), &DVector::zeros(1));
        let q = DMatrix::from_diagonal(&DVector::from_row_slice(&PAPER_LQR_W));
        let r = DMatrix::from_element(1, 1, PAPER_LQR_R);
        let sol = crate::synth::riccati::care(&a, &b, &q, &r)?;
        let sign = if sol.k[(0, 0)] < 0.0 { -1.0 } else { 1.0 };
        let paper = DMatrix::from_row_slice(1, 4, &PAPER_LQR_K) * sign;
        let eig = |k: &DMatrix<f64>| {
            (&a - &b * k)
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect()
        };
        Ok(Self {
            model: name.to_string(),
            ours_eigenvalues: eig(&sol.k),
            paper_eigenvalues: eig(&paper),
            ours: sol.k,
            residual: sol.relative_residual,
            paper,
        })
    }

    /// The largest real part of the paper's gain's closed-loop eigenvalues (> 0: unstable).
    pub fn paper_max_real(&self) -> f64 {
        self.paper_eigenvalues
            .iter()
            .fold(f64::NEG_INFINITY, |m, c| m.max(c.re))
    }

    /// The eigenvalues of the paper's gain with a positive real part, as text.
    pub fn paper_unstable_text(&self) -> String {
        let unstable: Vec<_> = self
            .paper_eigenvalues
            .iter()
            .filter(|c| c.re > 0.0)
            .copied()
            .collect();
        eigen_text(&unstable)
    }

    /// The two report lines (loopsim's gain, the paper's), as `loopsim study` printed them.
    pub fn text(&self) -> String {
        let row = |k: &DMatrix<f64>| -> String {
            k.iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "LQR, W = diag(1, 190, 1, 0.7), R = 0.1, continuous, on {}:\n  loopsim K = [{}] (Riccati residual {:.1e}); closed-loop eigenvalues {}\n  paper   K = [{}] (its printed gain, sign matched); closed-loop eigenvalues on this model {}\n",
            self.model,
            row(&self.ours),
            self.residual,
            eigen_text(&self.ours_eigenvalues),
            row(&self.paper),
            eigen_text(&self.paper_eigenvalues)
        )
    }
}

/// Eigenvalues as "-0.54+0.42i, -16.43".
fn eigen_text(e: &[nalgebra::Complex<f64>]) -> String {
    e.iter()
        .map(|c| {
            if c.im.abs() < 1e-9 {
                format!("{:.2}", c.re)
            } else {
                format!("{:.2}{:+.2}i", c.re, c.im)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// loopsim's continuous LQR gain for the paper's W and R on `scenario`'s model linearised at 0,
/// beside the paper's, and the closed-loop eigenvalues of both on that model.
pub fn lqr_comparison(scenario: &Scenario) -> Result<LqrComparison> {
    let setup = scenario.build()?;
    let model = setup.model.as_ref();
    if model.state_dim() != 4 || model.input_dim() != 1 {
        return Err(Error::input(
            scenario.locate(&["model"]),
            "the paper's LQR comparison needs a model with 4 states and 1 input",
            "use a two-wheel pendulum scenario",
        ));
    }
    LqrComparison::on(model, &scenario.name())
}

/// The LQR comparison on `scenario`'s model as report text.
pub fn lqr_gain_report(scenario: &Scenario) -> Result<String> {
    Ok(lqr_comparison(scenario)?.text())
}

/// The same comparison on the paper's own model: eq. (11) (torque on the wheels only) with its
/// printed parameters.
pub fn lqr_on_paper_model() -> Result<LqrComparison> {
    LqrComparison::on(
        &TwoWheelPendulum::paper(Variant::Paper),
        "the paper's own model (eq. (11), its printed parameters)",
    )
}

/// Runs the comparison and returns the report: the table, the LQR gains, and the verdicts.
pub fn reproduce(scenarios: &[Scenario], opts: &StudyOptions) -> Result<Reproduction> {
    let rows = study(scenarios, opts)?;
    let mut body = markdown(&rows, &opts.state);
    let mut lqr = Vec::new();
    for s in scenarios.iter().filter(|s| controller_kind(s) == "lqr") {
        lqr.push(lqr_comparison(s)?);
    }
    if !lqr.is_empty() {
        lqr.push(lqr_on_paper_model()?);
    }
    // The gains follow the table as in earlier releases (the markdown had a blank line first).
    body.push('\n');
    for c in &lqr {
        body += &c.text();
    }
    let mut headlines = ratio_table_headlines();
    headlines.extend(index_headlines(&rows, opts));
    headlines.push(region_headline(&rows, opts));
    headlines.extend(
        lqr.last()
            .map(|paper| lqr_headline(paper, lqr.first().filter(|_| lqr.len() > 1))),
    );
    Ok(Reproduction {
        citation: CITATION,
        markdown: body,
        csv: csv(&rows),
        headlines,
    })
}

/// The rows the verdicts read: the smallest delay (0 by default), on the physics plant when it
/// ran (the paper's numbers are from the real robot), else the analytic one; one per Table 3
/// controller, in the table's order.
fn headline_rows(rows: &[Row]) -> Vec<(&'static Table3Row, &Row)> {
    let delay = rows.iter().map(|r| r.delay_s).fold(f64::INFINITY, f64::min);
    let plant = if rows.iter().any(|r| r.plant == "physics") {
        "physics"
    } else {
        "analytic"
    };
    TABLE3
        .iter()
        .filter_map(|p| {
            rows.iter()
                .find(|r| r.controller == p.controller && r.delay_s == delay && r.plant == plant)
                .map(|r| (p, r))
        })
        .collect()
}

/// Where the headline numbers come from, e.g. "physics, 0 ms added delay".
fn headline_context(rows: &[(&Table3Row, &Row)]) -> String {
    rows.first().map_or(String::new(), |(_, r)| {
        format!("{}, {} ms added delay", r.plant, r.delay_s * 1e3)
    })
}

/// Controllers ordered by a value, smallest first: "fuzzy PD < LQR with Kalman filter < PID".
fn order(mut v: Vec<(&'static str, f64)>) -> String {
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(" < ")
}

/// εe and εu per controller (not comparable in value) and their ranking (comparable).
fn index_headlines(rows: &[Row], opts: &StudyOptions) -> Vec<Headline> {
    let picked = headline_rows(rows);
    let at = headline_context(&picked);
    let mut out = Vec::new();
    for (p, r) in &picked {
        out.push(Headline {
            quantity: format!("εe of the {} (Table 3)", p.label),
            paper: format!("{} (no unit printed; degrees by its size)", p.eps_e),
            sandbox: format!("{:.3}° ({}, {at})", r.eps_e.to_degrees(), opts.state),
            paper_value: finite(p.eps_e),
            sandbox_value: finite(r.eps_e.to_degrees()),
            unit: Some("°".into()),
            verdict: Verdict::NotComparable {
                why: "the paper's value is the average of 11 runs on the real robot; it gives neither their initial tilt, nor their length, nor the disturbances, and the sandbox runs one simulated run from its scenario's initial state".into(),
            },
        });
        out.push(Headline {
            quantity: format!("εu of the {} (Table 3)", p.label),
            paper: format!("{} % of the motor command", p.eps_u_percent),
            sandbox: format!("{:.2} % of the torque bound ({at})", r.eps_u_percent),
            paper_value: finite(p.eps_u_percent),
            sandbox_value: finite(r.eps_u_percent),
            unit: Some("%".into()),
            verdict: Verdict::NotComparable {
                why: "the paper's percentage is of a motor command whose full scale it does not give; the sandbox's is of the model's torque bound".into(),
            },
        });
    }
    if picked.len() == TABLE3.len() {
        out.push(ranking("εe", &picked, &at, |p| p.eps_e, |r| r.eps_e));
        out.push(ranking(
            "εu",
            &picked,
            &at,
            |p| p.eps_u_percent,
            |r| r.eps_u,
        ));
    }
    out
}

/// The paper's ranking of the three controllers by one index against the sandbox's.
fn ranking(
    index: &str,
    picked: &[(&'static Table3Row, &Row)],
    at: &str,
    paper: impl Fn(&Table3Row) -> f64,
    sandbox: impl Fn(&Row) -> f64,
) -> Headline {
    let ours = order(picked.iter().map(|(p, r)| (p.label, sandbox(r))).collect());
    let theirs = order(picked.iter().map(|(p, _)| (p.label, paper(p))).collect());
    let verdict = if ours == theirs {
        Verdict::Reproduced {
            tolerance: "the same order; the values themselves are not comparable".into(),
        }
    } else {
        Verdict::NotReproduced {
            reason: "one simulated run per controller, tuned as its scenario says (the fuzzy PD's scaling is not printed and was chosen here), need not rank as the paper's averages over real runs with disturbances do".into(),
        }
    };
    Headline {
        quantity: format!("ranking of the controllers by {index} (Table 3)"),
        paper: theirs,
        sandbox: format!("{ours} ({at})"),
        paper_value: None,
        sandbox_value: None,
        unit: None,
        verdict,
    }
}

/// The convergence region: Table 6's values are lost from the text, but the paper says the PID's
/// is the smallest.
fn region_headline(rows: &[Row], opts: &StudyOptions) -> Headline {
    let picked = headline_rows(rows);
    let at = headline_context(&picked);
    let list = picked
        .iter()
        .map(|(p, r)| format!("{} {}", p.label, region_text(r)))
        .collect::<Vec<_>>()
        .join(", ");
    let quantity = format!(
        "convergence region of {} (Table 6: the PID's is the smallest)",
        opts.state
    );
    let paper = "PID smallest (Table 6's values are lost from the text)".to_string();
    let sandbox = format!("{list} ({at})");
    let pid = picked.iter().find(|(p, _)| p.controller == "pid");
    let verdict = match pid {
        Some((_, pid)) if picked.len() == TABLE3.len() => {
            if picked.iter().all(|(_, r)| r.region >= pid.region) {
                Verdict::Reproduced {
                    tolerance: "the order only: the paper's values are lost".into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the paper puts the PID's small region down to integral wind-up on the real robot; the sandbox's regions depend on the model's torque bound (the paper gives its command only in %) and on each scenario's tuning, and its PID (Ki = 0.05) winds up little in one run".into(),
                }
            }
        }
        _ => Verdict::NotComparable {
            why: "needs the PID, LQR and fuzzy PD scenarios".into(),
        },
    };
    Headline {
        quantity,
        paper,
        sandbox,
        // The first controller's region, in the unit of the state (rad for the tilt).
        paper_value: None,
        sandbox_value: picked.first().and_then(|(_, r)| finite(r.region)),
        unit: None,
        verdict,
    }
}

/// The printed LQR gain against loopsim's on the paper's own model (and on a scenario's).
fn lqr_headline(paper_model: &LqrComparison, scenario: Option<&LqrComparison>) -> Headline {
    let k = |m: &DMatrix<f64>| {
        m.iter()
            .map(|v| format!("{:.4}", v.abs()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let relative = (&paper_model.ours - &paper_model.paper).norm() / paper_model.paper.norm();
    let verdict = if paper_model.paper_max_real() > 0.0 {
        let also = scenario.map_or(String::new(), |s| {
            format!(
                "; on {} as well ({})",
                s.model,
                if s.paper_max_real() > 0.0 {
                    format!("unstable, {}", s.paper_unstable_text())
                } else {
                    "stable there".into()
                }
            )
        });
        Verdict::NotReproduced {
            reason: format!(
                "the printed gain is unstable on the paper's own model: closed-loop eigenvalues {} with it{also}; only K_x = √(W₁₁/R) = 3.1623 agrees, so the printed gain most likely comes from another model or other weights",
                paper_model.paper_unstable_text()
            ),
        }
    } else if relative <= 1e-3 {
        Verdict::Reproduced {
            tolerance: "within 0.1 % (the printed gain has 4 decimals)".into(),
        }
    } else {
        Verdict::NotReproduced {
            reason: format!(
                "the printed gain stabilises the paper's model but differs from the Riccati solution by {:.0} % (norm)",
                100.0 * relative
            ),
        }
    };
    Headline {
        quantity: "LQR gain for W = diag(1, 190, 1, 0.7), R = 0.1 (eq. (18)), magnitudes".into(),
        paper: format!("K = [{}]", k(&paper_model.paper)),
        sandbox: format!("K = [{}] on {}", k(&paper_model.ours), paper_model.model),
        // K_x, the first entry.
        paper_value: paper_model
            .paper
            .iter()
            .next()
            .and_then(|v| finite(v.abs())),
        sandbox_value: paper_model.ours.iter().next().and_then(|v| finite(v.abs())),
        unit: None,
        verdict,
    }
}

/// Tables 4 and 5 recomputed from Table 3 (a check of the paper against itself): the ratios, and
/// the controller the "least" column names against the smallest of Table 3.
fn ratio_table_headlines() -> Vec<Headline> {
    let [pid, lqr, fuzzy] = TABLE3;
    let mut out = Vec::new();
    for t in &RATIO_TABLES {
        let value = |r: &Table3Row| {
            if t.index == "εe" {
                r.eps_e
            } else {
                r.eps_u_percent
            }
        };
        let ratios = (value(&pid) / value(&fuzzy), value(&lqr) / value(&fuzzy));
        // The printed ratios have four decimals: agreeing to rounding means within 5e-5.
        let agree = (ratios.0 - t.pid_over_fuzzy).abs() <= 5e-5
            && (ratios.1 - t.lqr_over_fuzzy).abs() <= 5e-5;
        let least = TABLE3
            .iter()
            .min_by(|a, b| value(a).total_cmp(&value(b)))
            .expect("three rows");
        let named = table3(t.least).map_or(t.least, |r| r.label);
        out.push(Headline {
            quantity: format!("{} ({} of PID and LQR over the fuzzy PD's) from Table 3", t.table, t.index),
            paper: format!("{}, {}; least: {named}", t.pid_over_fuzzy, t.lqr_over_fuzzy),
            sandbox: format!("{:.4}, {:.4}; least: {} (recomputed from Table 3)", ratios.0, ratios.1, least.label),
            paper_value: finite(t.pid_over_fuzzy),
            sandbox_value: finite(ratios.0),
            unit: None,
            verdict: if agree && least.controller == t.least {
                Verdict::Reproduced {
                    tolerance: "to the printed four decimals".into(),
                }
            } else if agree {
                Verdict::NotReproduced {
                    reason: format!(
                        "the ratios follow from Table 3 to the printed four decimals, but the \"least\" column names the {named} while Table 3's smallest {} is the {}'s",
                        t.index, least.label
                    ),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the printed ratios do not follow from Table 3".into(),
                }
            },
        });
    }
    out
}
