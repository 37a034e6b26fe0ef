//! The 3-RRR parallel robot tracking study of
//!
//! > Salas, F. G., Orrante-Sakanassi, J., Juarez-del-Toro, R. and Parada, R. P. (2019). A stable
//! > proportional–proportional integral tracking controller with self-organizing fuzzy-tuned
//! > gains for parallel robots. International Journal of Advanced Robotic Systems,
//! > January–February 2019, 1–16. doi:10.1177/1729881418819956
//!
//! Per tracking scenario and plant: the peak tracking error per joint (over the run and over the
//! steady window), the L2 norm sqrt(1/(T − t₀) ∫ q̃ᵢ² dt) over the window (the paper's 2.5–8 s of
//! its Table 6), the peak torque and the loop-closure drift, beside the peaks of its Simulations
//! section; and the smallest reciprocal condition number σ_min/σ_max of J_x (the differential
//! kinematics ẋ = J_x q̇) along the scenario's ellipse, and where on it that minimum lies.

use std::borrow::Cow;
use std::fmt::Write as _;

use super::report::{Citation, Headline, Reproduction, Verdict};
use super::{controller_kind, finite, within};
use crate::error::{Error, Result};
use crate::models::three_rrr::ThreeRrr;
use crate::runner::run_recording_to;
use crate::scenario::{ControllerSection, Scenario};
use crate::sim::Trace;
use crate::table::{Column, NumberFormat, Table};

/// One row: a scenario on one plant; per joint (peak over the run, peak over the window, L2 over
/// the window, peak |τ|).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingRow {
    pub scenario: String,
    /// The controller: its `[controller] kind`, or "fpd" for a `joint_pid` with `fuzzy` gains.
    pub controller: String,
    pub plant: &'static str,
    pub joints: Vec<[f64; 4]>,
    /// Largest loop-closure gap, m (physics only).
    pub closure_drift_m: Option<f64>,
}

/// The paper, as its first page gives it.
pub const CITATION: Citation = Citation {
    authors: Cow::Borrowed("Salas, F. G., Orrante-Sakanassi, J., Juarez-del-Toro, R. and Parada, R. P."),
    title: Cow::Borrowed("A stable proportional–proportional integral tracking controller with self-organizing fuzzy-tuned gains for parallel robots"),
    venue: Cow::Borrowed("International Journal of Advanced Robotic Systems, January–February 2019, 1–16"),
    year: 2019,
    doi: Some(Cow::Borrowed("10.1177/1729881418819956")),
};

/// The bundled scenarios of the comparison (paths from the repository root).
pub const DEFAULT_SCENARIOS: [&str; 3] = [
    "scenarios/three_rrr_pid.toml",
    "scenarios/three_rrr_fpd.toml",
    "scenarios/three_rrr_sof_p_pi.toml",
];

/// The largest tracking error peaks of one controller, joints 1–3 (rad), as the paper's
/// Simulations section states them (read off its Figs. 6–8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperPeaks {
    /// The controller as [`TrackingRow::controller`] names it.
    pub controller: &'static str,
    /// The paper's name of the controller.
    pub label: &'static str,
    pub peaks_rad: [f64; 3],
    /// What the paper leaves out of this controller's set-up (said in a "not reproduced" verdict).
    pub unprinted: &'static str,
}

/// The paper's peaks, in its order PID, FPD, SOF-P-PI.
pub const PAPER_PEAKS: [PaperPeaks; 3] = [
    PaperPeaks {
        controller: "pid",
        label: "PID",
        peaks_rad: [0.2, 0.18, 0.0055],
        unprinted: "its gains are the paper's Table 4, so the difference lies in the model or in the interval",
    },
    PaperPeaks {
        controller: "fpd",
        label: "FPD",
        peaks_rad: [0.06, 0.02, 0.0053],
        unprinted: "the input partitions of its fuzzy engine are not printed and were chosen here",
    },
    PaperPeaks {
        controller: "sof_p_pi",
        label: "SOF-P-PI",
        peaks_rad: [0.01, 0.01, 0.005],
        unprinted: "the scaling factors and k_r of its self-organizing tuner are not printed and were chosen here",
    },
];

/// The paper's smallest reciprocal condition number of J_x along its desired ellipse (the
/// paragraph before its Simulations section; it says neither where nor when it occurs).
pub const PAPER_MIN_RECIPROCAL_CONDITION: f64 = 0.1117;

/// The start of the steady window of the L2 norm (Table 6: 2.5 s to the end of the 8 s run).
pub const STEADY_WINDOW_START_S: f64 = 2.5;

/// The paper's peaks of a controller, if it has them.
pub fn paper_peaks(controller: &str) -> Option<[f64; 3]> {
    PAPER_PEAKS
        .iter()
        .find(|p| p.controller == controller)
        .map(|p| p.peaks_rad)
}

/// The controller's name in the table: the kind, with a fuzzy-gain `joint_pid` as "fpd" and a
/// plain one as "pid".
fn kind(s: &Scenario) -> String {
    match controller_kind(s).as_str() {
        "joint_pid" if matches!(&s.file.controller, ControllerSection::JointPid(c) if c.fuzzy.is_some()) => {
            "fpd".into()
        }
        "joint_pid" => "pid".into(),
        other => other.into(),
    }
}

/// Runs every scenario once, the scenarios as tasks of the current thread pool; the window
/// starts at `window_start_s`. The rows and the error (the first in scenario order) are those of
/// the loop over the scenarios.
pub fn tracking_study(scenarios: &[Scenario], window_start_s: f64) -> Result<Vec<TrackingRow>> {
    let rows = super::map_in_order(scenarios, |s| scenario_rows(s, window_start_s))?;
    Ok(rows.into_iter().flatten().collect())
}

/// One scenario's run: a row per plant.
fn scenario_rows(s: &Scenario, window_start_s: f64) -> Result<Vec<TrackingRow>> {
    let report = run_recording_to(s, None)?;
    let mut rows = Vec::new();
    for t in &report.traces {
        let joints = joint_errors(s, t, window_start_s)?;
        let drift = t
            .plant_signals
            .iter()
            .find(|(n, _)| n == "closure_drift")
            .map(|(_, d)| d.iter().fold(0.0_f64, |m, v| m.max(*v)));
        rows.push(TrackingRow {
            scenario: s.name(),
            controller: kind(s),
            plant: t.plant.name(),
            joints,
            closure_drift_m: drift,
        });
    }
    Ok(rows)
}

/// Per joint of one trace: (peak over the run, peak over the window, L2 over the window, peak
/// |τ|), from the controller's recorded `error1`, `error2`, … signals.
fn joint_errors(s: &Scenario, t: &Trace, window_start_s: f64) -> Result<Vec<[f64; 4]>> {
    let mut joints = Vec::new();
    for j in 1.. {
        let Some((_, e)) = t.signals.iter().find(|(n, _)| *n == format!("error{j}")) else {
            break;
        };
        let peak = e.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let window: Vec<f64> = e
            .iter()
            .zip(&t.t_s)
            .filter(|(_, s)| **s >= window_start_s)
            .map(|(v, _)| *v)
            .collect();
        if window.is_empty() {
            return Err(Error::Design {
                message: format!("{}: no sample after {window_start_s} s", s.name()),
                help: Some("lower --window-start-s or run longer".into()),
            });
        }
        let late = window.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let l2 = (window.iter().map(|v| v * v).sum::<f64>() / window.len() as f64).sqrt();
        let tau = t
            .inputs
            .get(j - 1)
            .map_or(f64::NAN, |u| u.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        joints.push([peak, late, l2, tau]);
    }
    if joints.is_empty() {
        return Err(Error::Design {
            message: format!("{}: the controller records no tracking errors", s.name()),
            help: Some("run the 3-RRR tracking scenarios (kind = \"joint_pid\")".into()),
        });
    }
    Ok(joints)
}

/// The table as markdown, the paper's peaks beside.
pub fn markdown(rows: &[TrackingRow], window_start_s: f64) -> String {
    let mut s = format!(
        "| scenario | controller | plant | peak abs(q̃) (rad) | peak from {window_start_s} s (rad) | L2 from {window_start_s} s (rad) | peak abs(τ) (N·m) | closure drift (m) | paper peak (rad) |\n|---|---|---|---|---|---|---|---|---|\n"
    );
    let list = |r: &TrackingRow, k: usize, f: &dyn Fn(f64) -> String| {
        r.joints
            .iter()
            .map(|j| f(j[k]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for r in rows {
        let paper = paper_peaks(&r.controller).map_or("—".into(), |p| {
            p.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        });
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scenario,
            r.controller,
            r.plant,
            list(r, 0, &|v| format!("{v:.4}")),
            list(r, 1, &|v| format!("{v:.3e}")),
            list(r, 2, &|v| format!("{v:.3e}")),
            list(r, 3, &|v| format!("{v:.2}")),
            r.closure_drift_m.map_or("—".into(), |d| format!("{d:.2e}")),
            paper
        );
    }
    s
}

/// The rows as a table, one row per joint, the paper's peak beside each.
pub fn table(rows: &[TrackingRow]) -> Table {
    use NumberFormat::{Exp, Fixed, Shortest};
    let mut t = Table::new(
        "3-RRR: tracking errors per run and joint",
        vec![
            Column::text("scenario"),
            Column::text("controller"),
            Column::text("plant"),
            Column::number("joint", None, Shortest),
            Column::number("peak_rad", Some("rad"), Exp(6)),
            Column::number("window_peak_rad", Some("rad"), Exp(6)),
            Column::number("window_l2_rad", Some("rad"), Exp(6)),
            Column::number("peak_torque_n_m", Some("N·m"), Fixed(4)),
            Column::number("closure_drift_m", Some("m"), Exp(3)),
            Column::number("paper_peak_rad", Some("rad"), Shortest),
        ],
    );
    for r in rows {
        for (j, v) in r.joints.iter().enumerate() {
            let paper = paper_peaks(&r.controller).map(|p| p[j.min(2)]);
            t.push(vec![
                r.scenario.as_str().into(),
                r.controller.as_str().into(),
                r.plant.into(),
                ((j + 1) as f64).into(),
                v[0].into(),
                v[1].into(),
                v[2].into(),
                v[3].into(),
                r.closure_drift_m.into(),
                paper.into(),
            ]);
        }
    }
    t
}

/// Where along the ellipse J_x is closest to singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConditionMinimum {
    /// The smallest σ_min/σ_max of J_x (720 samples per period).
    pub value: f64,
    /// The time of the sample, s (in the first period, from the ellipse's start at +x).
    pub t_s: f64,
    /// The ellipse's phase ωt there, degrees.
    pub phase_deg: f64,
}

impl ConditionMinimum {
    /// The report line, with the paper's value beside it.
    pub fn text(&self, scenario: &str) -> String {
        format!(
            "{scenario}: smallest reciprocal condition number of J_x along the ellipse {:.4} at t = {:.3} s (ωt = {:.1}°) (paper {PAPER_MIN_RECIPROCAL_CONDITION})\n",
            self.value, self.t_s, self.phase_deg
        )
    }
}

/// The smallest reciprocal condition number of J_x along a scenario's ellipse (720 samples per
/// period) and when it occurs; None for a scenario without an ellipse or a 3-RRR model.
pub fn condition_minimum(s: &Scenario) -> Result<Option<ConditionMinimum>> {
    let ellipse = match &s.file.controller {
        ControllerSection::JointPid(c) => c.ellipse.as_ref(),
        ControllerSection::SofPPi(c) => Some(&c.ellipse),
        _ => None,
    };
    let Some(ellipse) = ellipse else {
        return Ok(None);
    };
    let setup = s.build()?;
    let Some(m) = setup.parts.get::<ThreeRrr>() else {
        return Ok(None);
    };
    Ok(min_reciprocal_condition_at(&m, ellipse))
}

/// The report line of [`condition_minimum`], if the scenario has one.
pub fn condition_report(s: &Scenario) -> Result<Option<String>> {
    Ok(condition_minimum(s)?.map(|c| c.text(&s.name())))
}

/// The smallest σ_min/σ_max of J_x over one period of the ellipse (720 samples).
pub fn min_reciprocal_condition(m: &ThreeRrr, e: &crate::models::three_rrr::Ellipse) -> f64 {
    min_reciprocal_condition_at(m, e).map_or(f64::INFINITY, |c| c.value)
}

/// The sample of one period of the ellipse (720 samples) where σ_min/σ_max of J_x is smallest
/// (the first such sample; None if no pose of the ellipse is reachable).
pub fn min_reciprocal_condition_at(
    m: &ThreeRrr,
    e: &crate::models::three_rrr::Ellipse,
) -> Option<ConditionMinimum> {
    let mut best: Option<ConditionMinimum> = None;
    for k in 0..720 {
        let t = e.period_s * k as f64 / 720.0;
        if let Some(v) = m.reciprocal_condition(e.at(t).0) {
            if best.is_none_or(|b| v < b.value) {
                best = Some(ConditionMinimum {
                    value: v,
                    t_s: t,
                    phase_deg: 360.0 * k as f64 / 720.0,
                });
            }
        }
    }
    best
}

/// The relative tolerance of "reproduced" for a peak: the paper prints one or two significant
/// digits read off its figures of a simulation of the same model.
pub const PEAK_TOLERANCE: f64 = 0.25;

/// The tolerance of "reproduced" for the minimum of 1/cond(J_x): the paper prints four decimals;
/// 720 samples per period resolve the minimum to better than 1e-4.
pub const CONDITION_TOLERANCE: f64 = 5e-4;

/// Runs the comparison and returns the report: the table, the condition number and the verdicts.
pub fn reproduce(scenarios: &[Scenario], window_start_s: f64) -> Result<Reproduction> {
    // The condition number beside the runs; the runs' error first, as when it came after them.
    let (rows, condition) = rayon::join(
        || tracking_study(scenarios, window_start_s),
        || {
            let s = scenarios.first()?;
            Some(condition_minimum(s).map(|c| c.map(|c| (s.name(), c))))
        },
    );
    let rows = rows?;
    let condition = condition.transpose()?.flatten();
    let mut body = markdown(&rows, window_start_s);
    body.push('\n');
    if let Some((name, c)) = &condition {
        body += &c.text(name);
    }
    let mut headlines = peak_headlines(&rows, window_start_s);
    headlines.extend(l2_headline(&rows, window_start_s));
    headlines.extend(condition.map(|(_, c)| condition_headline(&c)));
    Ok(Reproduction {
        citation: CITATION,
        markdown: body,
        table: table(&rows),
        headlines,
    })
}

/// The rows the verdicts read: the physics plant when it ran; one per paper controller.
fn headline_rows(rows: &[TrackingRow]) -> Vec<(&'static PaperPeaks, &TrackingRow)> {
    let plant = if rows.iter().any(|r| r.plant == "physics") {
        "physics"
    } else {
        "analytic"
    };
    PAPER_PEAKS
        .iter()
        .filter_map(|p| {
            rows.iter()
                .find(|r| r.controller == p.controller && r.plant == plant)
                .map(|r| (p, r))
        })
        .collect()
}

/// One column of a row's joints as "a, b, c" in `{:.3e}`.
fn joints_text(r: &TrackingRow, k: usize) -> String {
    r.joints
        .iter()
        .map(|j| format!("{:.3e}", j[k]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The paper's peaks per controller against the sandbox's from the window's start, and the
/// paper's ranking SOF-P-PI < FPD < PID (by the largest joint peak).
fn peak_headlines(rows: &[TrackingRow], window_start_s: f64) -> Vec<Headline> {
    let picked = headline_rows(rows);
    let mut out = Vec::new();
    for (p, r) in &picked {
        let ok = r
            .joints
            .iter()
            .zip(p.peaks_rad)
            .all(|(j, paper)| within(j[1], paper, PEAK_TOLERANCE));
        let verdict = if ok {
            Verdict::Reproduced {
                tolerance: format!("within {:.0} % on every joint", 100.0 * PEAK_TOLERANCE),
            }
        } else {
            Verdict::NotReproduced {
                reason: format!(
                    "the paper does not say over which interval it takes its peaks, and over the whole run the sandbox's are the start transient ({} rad: the robot starts 0.08 m from the ellipse); {}",
                    joints_text(r, 0),
                    p.unprinted
                ),
            }
        };
        out.push(Headline {
            quantity: format!(
                "largest tracking error peaks of the {}, joints 1–3 (Simulations section)",
                p.label
            ),
            paper: format!("{:?} rad", p.peaks_rad),
            sandbox: format!(
                "{} rad from {window_start_s} s ({})",
                joints_text(r, 1),
                r.plant
            ),
            paper_value: finite(p.peaks_rad[0]),
            sandbox_value: r.joints.first().and_then(|j| finite(j[1])),
            unit: Some("rad".into()),
            verdict,
        });
    }
    if picked.len() == PAPER_PEAKS.len() {
        let worst = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(*x));
        let order = |mut v: Vec<(&'static str, f64)>| {
            v.sort_by(|a, b| a.1.total_cmp(&b.1));
            v.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(" < ")
        };
        let theirs = order(
            picked
                .iter()
                .map(|(p, _)| (p.label, worst(&p.peaks_rad)))
                .collect(),
        );
        let ours = order(
            picked
                .iter()
                .map(|(p, r)| {
                    (
                        p.label,
                        worst(&r.joints.iter().map(|j| j[1]).collect::<Vec<_>>()),
                    )
                })
                .collect(),
        );
        out.push(Headline {
            quantity: "ranking of the controllers by their largest joint peak".into(),
            paper: theirs.clone(),
            sandbox: format!("{ours} (from {window_start_s} s)"),
            paper_value: None,
            sandbox_value: None,
            unit: None,
            verdict: if ours == theirs {
                Verdict::Reproduced {
                    tolerance: "the same order".into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the fuzzy engines' unprinted partitions and scaling (chosen here) decide how the FPD and the SOF-P-PI compare".into(),
                }
            },
        });
    }
    out
}

/// The L2 norms of Table 6, whose values the text lacks.
fn l2_headline(rows: &[TrackingRow], window_start_s: f64) -> Option<Headline> {
    let picked = headline_rows(rows);
    (!picked.is_empty()).then(|| Headline {
        quantity: format!("L2 norm of the joint errors from {window_start_s} s (Table 6)"),
        paper: "—".into(),
        sandbox: picked
            .iter()
            .map(|(p, r)| format!("{} {} rad", p.label, joints_text(r, 2)))
            .collect::<Vec<_>>()
            .join("; "),
        paper_value: None,
        sandbox_value: picked
            .first()
            .and_then(|(_, r)| r.joints.first())
            .and_then(|j| finite(j[2])),
        unit: Some("rad".into()),
        verdict: Verdict::NotComparable {
            why: "Table 6's values are missing from the paper's text".into(),
        },
    })
}

/// The smallest 1/cond(J_x) along the ellipse against the paper's.
fn condition_headline(c: &ConditionMinimum) -> Headline {
    let verdict = if (c.value - PAPER_MIN_RECIPROCAL_CONDITION).abs() <= CONDITION_TOLERANCE {
        Verdict::Reproduced {
            tolerance: format!("within {CONDITION_TOLERANCE:e}"),
        }
    } else {
        Verdict::NotReproduced {
            reason: "J_x mixes metres (x_p, y_p) and radians (φ), so σ_min/σ_max depends on the units and row scaling, which the paper does not state; the sandbox's J_x is unscaled, in SI units".into(),
        }
    };
    Headline {
        quantity: "smallest reciprocal condition number of J_x along the ellipse".into(),
        paper: format!("{PAPER_MIN_RECIPROCAL_CONDITION} (no time given)"),
        sandbox: format!(
            "{:.4} at t = {:.3} s (ωt = {:.1}°)",
            c.value, c.t_s, c.phase_deg
        ),
        paper_value: Some(PAPER_MIN_RECIPROCAL_CONDITION),
        sandbox_value: finite(c.value),
        unit: None,
        verdict,
    }
}
