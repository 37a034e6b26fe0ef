//! The IPMSM position servo study of
//!
//! > Azimi, V., Nekoui, M. A. and Fakharian, A. (2012). Robust multi-objective H2/H∞ tracking
//! > control based on the Takagi–Sugeno fuzzy model for a class of nonlinear uncertain drive
//! > systems. Proc. IMechE Part I: Journal of Systems and Control Engineering 226(8), 1107–1118.
//! > doi:10.1177/0959651812443925
//!
//! Its Table 2 compared: per drive scenario, plant and parameter corner (R_s and B_m scaled in
//! the plant, the controller designed on the nominal motor), the peak position error E_max and
//! its peak-to-peak E_p-p over the load window, and the settling time T_s of the step, beside the
//! paper's numbers; with the closed-loop poles of every rule at every corner checked against the
//! design region, and the local matrices A₀ᵢ of the T-S rules beside the printed ones.
//!
//! Definitions (the paper gives none beyond its figures): e = θ − r in degrees; E_max = max |e|
//! and E_p-p = max e − min e over [window_start_s, window_end_s] (the paper's 0.6–1.2 s of its
//! Fig. 11(a), where the bundled scenarios apply the 1 N·m load); T_s the last time before the
//! window at which |e| is above 2 % of the step.

use std::borrow::Cow;
use std::fmt::Write as _;
use std::sync::Arc;

use super::controller_kind;
use super::finite;
use super::report::{Citation, Headline, Reproduction, Verdict};
use crate::actuator::ipmsm::Ipmsm;
use crate::error::{Error, Result};
use crate::models::actuated::ActuatedModel;
use crate::models::ipmsm_ts::{design_rules, mechanics_of, rule_matrix, Mechanics, Premises};
use crate::models::Model;
use crate::runner::run_plants;
use crate::scenario::Setup;
use crate::scenario::{ControllerSection, Scenario};
use crate::sim::Trace;
use crate::synth::regions::Region;
use crate::table::{Column, NumberFormat, Table};

/// One row: a scenario on one plant at one parameter corner.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveRow {
    pub scenario: String,
    /// The scenario's `[controller] kind`.
    pub controller: String,
    pub plant: &'static str,
    pub rs_scale: f64,
    pub bm_scale: f64,
    pub e_max_deg: f64,
    pub e_pp_deg: f64,
    pub settling_s: f64,
    pub peak_current_a: f64,
}

/// The paper, as its first page gives it.
pub const CITATION: Citation = Citation {
    authors: Cow::Borrowed("Azimi, V., Nekoui, M. A. and Fakharian, A."),
    title: Cow::Borrowed("Robust multi-objective H2/H∞ tracking control based on the Takagi–Sugeno fuzzy model for a class of nonlinear uncertain drive systems"),
    venue: Cow::Borrowed("Proc. IMechE Part I: Journal of Systems and Control Engineering 226(8), 1107–1118"),
    year: 2012,
    doi: Some(Cow::Borrowed("10.1177/0959651812443925")),
};

/// The bundled scenarios of the comparison (paths from the repository root).
pub const DEFAULT_SCENARIOS: [&str; 2] = [
    "scenarios/motor_inertia_step_pdc.toml",
    "scenarios/motor_inertia_step_fl.toml",
];

/// One row of the paper's Table 2 ("comparison of disturbance rejection and tracking responses"):
/// the 180° step with the step load torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table2Row {
    /// The scenario `[controller] kind` that plays this method.
    pub controller: &'static str,
    /// The paper's name of the method.
    pub label: &'static str,
    /// Peak position error under the load, degrees.
    pub e_max_deg: f64,
    /// Peak-to-peak position error under the load, degrees.
    pub e_pp_deg: f64,
    /// Settling time of the step, s.
    pub settling_s: f64,
}

/// The paper's Table 2, as printed.
pub const TABLE2: [Table2Row; 2] = [
    Table2Row {
        controller: "drive_pdc",
        label: "proposed H2/H∞ T-S PDC",
        e_max_deg: 0.20,
        e_pp_deg: 0.75,
        settling_s: 0.28,
    },
    Table2Row {
        controller: "drive_fl",
        label: "feedback linearisation",
        e_max_deg: 1.1,
        e_pp_deg: 4.2,
        settling_s: 0.4,
    },
];

impl Table2Row {
    /// Whether the row can describe one error signal: max e − min e ≤ 2 max |e| always, so a
    /// printed E_p-p above 2·E_max cannot come from the same run as its E_max.
    pub fn consistent(&self) -> bool {
        self.e_pp_deg <= 2.0 * self.e_max_deg
    }
}

/// The Table 2 row of a controller kind, if the paper has one.
pub fn table2(controller: &str) -> Option<&'static Table2Row> {
    TABLE2.iter().find(|r| r.controller == controller)
}

/// One printed entry of the local matrix A₀₁ (the rule at ω = 2000, i_q = 12 A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrintedEntry {
    /// What the entry is, in the paper's coefficients h₁…h₁₀.
    pub name: &'static str,
    /// Row and column in the augmented state [θ, ω, i_d, i_q, x₅, x₆].
    pub row: usize,
    pub col: usize,
    /// The value as the text prints it (the extraction lost some minus signs).
    pub printed: f64,
}

/// The corner of the printed A₀₁: ω = 2000 (the paper's bound, in r/min but used as rad/s) and
/// i_q = 12 A.
pub const A01_CORNER: (f64, f64) = (2000.0, 12.0);

/// The entries of A₀₁ the paper prints that depend on the corner or on J_m.
pub const PRINTED_A01: [PrintedEntry; 5] = [
    PrintedEntry {
        name: "A₀₁(ω̇, i_d) = h₁·12",
        row: 1,
        col: 2,
        printed: 1145.0,
    },
    PrintedEntry {
        name: "A₀₁(ω̇, i_q) = h₂",
        row: 1,
        col: 3,
        printed: 1860.0,
    },
    PrintedEntry {
        name: "A₀₁(i̇_d, ω) = h₅·12",
        row: 2,
        col: 1,
        printed: 49.0,
    },
    PrintedEntry {
        name: "A₀₁(i̇_q, ω) = h₇",
        row: 3,
        col: 1,
        printed: 20.0,
    },
    PrintedEntry {
        name: "A₀₁(i̇_q, i_d) = h₈·2000",
        row: 3,
        col: 2,
        printed: 82119.0,
    },
];

/// The load window of the metrics, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub start_s: f64,
    pub end_s: f64,
}

impl Window {
    /// The paper's window of its Fig. 11(a): 0.6–1.2 s, while the step load acts.
    pub const PAPER: Window = Window {
        start_s: 0.6,
        end_s: 1.2,
    };
}

/// The R_s and B_m scales run by default: the paper's ±50 % and the nominal motor.
pub const DEFAULT_SCALES: [f64; 3] = [0.5, 1.0, 1.5];

/// E_max, E_p-p (degrees) and T_s (s) of a trace whose controller records its `reference`.
pub fn drive_metrics(t: &Trace, window: Window) -> Option<(f64, f64, f64)> {
    let theta = &t.states[t.state_names.iter().position(|n| n == "theta")?];
    let (_, r) = t.signals.iter().find(|(n, _)| n == "reference")?;
    let e: Vec<f64> = theta
        .iter()
        .zip(r)
        .map(|(a, b)| (a - b).to_degrees())
        .collect();
    let step = r.iter().fold(0.0_f64, |m, v| m.max(v.abs())).to_degrees();
    let inside: Vec<f64> = e
        .iter()
        .zip(&t.t_s)
        .filter(|(_, s)| **s >= window.start_s && **s <= window.end_s)
        .map(|(e, _)| *e)
        .collect();
    if inside.is_empty() {
        return None;
    }
    let e_max = inside.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let hi = inside.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));
    let lo = inside.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    let settling = e
        .iter()
        .zip(&t.t_s)
        .filter(|(e, s)| **s < window.start_s && e.abs() > 0.02 * step)
        .map(|(_, s)| *s)
        .fold(0.0, f64::max);
    Some((e_max, hi - lo, settling))
}

/// The scenario's motor with R_s and B_m scaled.
fn corner(
    act: &ActuatedModel,
    rs: f64,
    bm: f64,
) -> std::result::Result<Arc<ActuatedModel>, String> {
    let motor = Ipmsm {
        rs: act.motor.rs * rs,
        bm: act.motor.bm * bm,
        ..act.motor.clone()
    };
    let joint = act.layout().states[act.velocity].joint.clone();
    ActuatedModel::new(act.inner.clone(), motor, &joint).map(Arc::new)
}

/// What the study found: the rows, the pole checks (one line per PDC scenario, and whether all
/// poles hold) and the first scenario's motor (for the local matrices).
pub struct DriveStudy {
    pub rows: Vec<DriveRow>,
    pub poles: Vec<(String, bool)>,
    pub motor: Option<Ipmsm>,
}

/// Runs every scenario at every (R_s, B_m) scale pair on its plants (each designed once, on the
/// nominal motor). The scenarios, and each scenario's corners, are tasks of the current thread
/// pool; the rows and the error (the first in scenario, then corner order) are those of the loop
/// over scenarios, R_s scales and B_m scales.
pub fn drive_study(scenarios: &[Scenario], scales: &[f64], window: Window) -> Result<DriveStudy> {
    let studied = super::map_in_order(scenarios, |s| scenario_study(s, scales, window))?;
    let mut out = DriveStudy {
        rows: Vec::new(),
        poles: Vec::new(),
        motor: None,
    };
    for one in studied {
        out.rows.extend(one.rows);
        out.poles.extend(one.poles);
        out.motor = out.motor.or(one.motor);
    }
    Ok(out)
}

/// One scenario's study: its rows at every corner (in R_s, then B_m order), its pole check and
/// its motor.
fn scenario_study(s: &Scenario, scales: &[f64], window: Window) -> Result<DriveStudy> {
    let setup = s.build()?;
    let poles = pole_report(s, &setup, scales);
    let Some(act) = setup.parts.get::<ActuatedModel>() else {
        return Err(Error::input(
            s.locate(&["actuator"]),
            "the drive study needs a scenario with an [actuator]",
            "run it on the motor scenarios (motor_*.toml)",
        ));
    };
    let corners: Vec<(f64, f64)> = scales
        .iter()
        .flat_map(|&rs| scales.iter().map(move |&bm| (rs, bm)))
        .collect();
    let rows = super::map_in_order(&corners, |&corner| {
        corner_rows(s, &setup, &act, corner, window)
    })?;
    Ok(DriveStudy {
        rows: rows.into_iter().flatten().collect(),
        poles: poles.into_iter().collect(),
        motor: Some(act.motor.clone()),
    })
}

/// The rows of one scenario's plants with the motor's R_s and B_m scaled by `(rs, bm)`.
fn corner_rows(
    s: &Scenario,
    setup: &Setup,
    act: &ActuatedModel,
    (rs, bm): (f64, f64),
    window: Window,
) -> Result<Vec<DriveRow>> {
    let m = corner(act, rs, bm).map_err(|why| Error::Design {
        message: format!("cannot scale the motor: {why}"),
        help: None,
    })?;
    let setup = with_model(setup, m);
    let f = &s.file;
    let opts = setup.loop_options(f);
    let controller = controller_kind(s);
    let mut rows = Vec::new();
    for t in run_plants(&setup, &f.physics_settings(), &opts)? {
        let (e_max_deg, e_pp_deg, settling_s) =
            drive_metrics(&t, window).ok_or_else(|| Error::Design {
                message: format!(
                    "{}: no θ, no recorded reference or no sample in the window",
                    s.name()
                ),
                help: Some("use a drive controller and a run that covers the window".into()),
            })?;
        rows.push(DriveRow {
            scenario: s.name(),
            controller: controller.clone(),
            plant: t.plant.name(),
            rs_scale: rs,
            bm_scale: bm,
            e_max_deg,
            e_pp_deg,
            settling_s,
            peak_current_a: peak_current(&t),
        });
    }
    Ok(rows)
}

/// A copy of `setup` whose model, physics side and actuated part are `m`; the controller is a
/// copy of the one designed on the nominal motor.
fn with_model(setup: &Setup, m: Arc<ActuatedModel>) -> Setup {
    let mut parts = setup.parts.clone();
    parts.insert(m.clone());
    Setup {
        robot: setup.robot.clone(),
        model: m.clone(),
        physics: crate::robots::actuator::actuated_physics(m),
        parts,
        x0: setup.x0.clone(),
        controller: setup.controller.clone_box(),
        plants: setup.plants.clone(),
        steps: setup.steps,
        disturbance: setup.disturbance.clone(),
        perturbation: setup.perturbation.clone(),
        sensing: setup.sensing.clone(),
        sensor_delay_steps: setup.sensor_delay_steps,
        actuator_delay_steps: setup.actuator_delay_steps,
        noise: setup.noise.clone(),
        noise_seed: setup.noise_seed,
        memory: setup.memory,
        analytic_substeps: setup.analytic_substeps,
    }
}

/// The largest |i| = √(i_d² + i_q²) of an actuated run, A.
fn peak_current(t: &Trace) -> f64 {
    let col = |name: &str| {
        &t.states[t
            .state_names
            .iter()
            .position(|n| n == name)
            .expect("actuated")]
    };
    col("i_d")
        .iter()
        .zip(col("i_q"))
        .map(|(d, q)| d.hypot(*q))
        .fold(0.0, f64::max)
}

/// The table as markdown, with the paper's Table 2 beside each row.
pub fn markdown(rows: &[DriveRow]) -> String {
    let mut s = String::from(
        "| scenario | controller | plant | R_s × | B_m × | E_max (°) | E_p-p (°) | T_s (s) | peak abs(i) (A) | paper E_max / E_p-p / T_s |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let paper = table2(&r.controller).map_or("—".to_string(), |p| {
            format!("{} / {} / {}", p.e_max_deg, p.e_pp_deg, p.settling_s)
        });
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.2} | {} |",
            r.scenario,
            r.controller,
            r.plant,
            r.rs_scale,
            r.bm_scale,
            r.e_max_deg,
            r.e_pp_deg,
            r.settling_s,
            r.peak_current_a,
            paper
        );
    }
    s
}

/// The rows as a table, the paper's Table 2 beside each.
pub fn table(rows: &[DriveRow]) -> Table {
    use NumberFormat::{Fixed, Shortest};
    let mut t = Table::new(
        "motor drive: load rejection per run",
        vec![
            Column::text("scenario"),
            Column::text("controller"),
            Column::text("plant"),
            Column::number("rs_scale", None, Shortest),
            Column::number("bm_scale", None, Shortest),
            Column::number("e_max_deg", Some("°"), Fixed(6)),
            Column::number("e_pp_deg", Some("°"), Fixed(6)),
            Column::number("settling_s", Some("s"), Fixed(6)),
            Column::number("peak_current_a", Some("A"), Fixed(4)),
            Column::number("paper_e_max_deg", Some("°"), Shortest),
            Column::number("paper_e_pp_deg", Some("°"), Shortest),
            Column::number("paper_settling_s", Some("s"), Shortest),
        ],
    );
    for r in rows {
        let paper = table2(&r.controller);
        t.push(vec![
            r.scenario.as_str().into(),
            r.controller.as_str().into(),
            r.plant.into(),
            r.rs_scale.into(),
            r.bm_scale.into(),
            r.e_max_deg.into(),
            r.e_pp_deg.into(),
            r.settling_s.into(),
            r.peak_current_a.into(),
            paper.map(|p| p.e_max_deg).into(),
            paper.map(|p| p.e_pp_deg).into(),
            paper.map(|p| p.settling_s).into(),
        ]);
    }
    t
}

/// For a `drive_pdc` scenario and its built setup: the closed-loop poles of every rule with its
/// own gain, at every (R_s, B_m) scale pair, against the design region; the report line and
/// whether all hold.
pub fn pole_report(s: &Scenario, setup: &Setup, scales: &[f64]) -> Option<(String, bool)> {
    let ControllerSection::DrivePdc(c) = &s.file.controller else {
        return None;
    };
    let (omega_range_rad_s, iq_range_a, min_decay_per_s, sector_half_angle_deg) = (
        &c.omega_range_rad_s,
        &c.iq_range_a,
        &c.min_decay_per_s,
        &c.sector_half_angle_deg,
    );
    let act = setup.parts.get::<ActuatedModel>()?;
    let gains = setup.controller.rule_gains()?;
    let premises = Premises {
        omega: *omega_range_rad_s,
        iq: *iq_range_a,
    };
    let regions = [
        Region::HalfPlane {
            max_real: -min_decay_per_s,
        },
        Region::Sector {
            half_angle_rad: sector_half_angle_deg.to_radians(),
        },
    ];
    let mech = mechanics_of(&act);
    let (mut all, mut worst_re, mut worst_angle) = (true, f64::NEG_INFINITY, 0.0_f64);
    let mut count = 0;
    for &rs in scales {
        for &bm in scales {
            let motor = Ipmsm {
                rs: act.motor.rs * rs,
                bm: act.motor.bm * bm,
                ..act.motor.clone()
            };
            let m = Mechanics {
                inertia: mech.inertia,
                friction: mech.friction - act.motor.bm + motor.bm,
            };
            for (rule, k) in design_rules(&motor, m, &premises).iter().zip(&gains) {
                for e in (&rule.a - &rule.b2 * k).complex_eigenvalues().iter() {
                    count += 1;
                    worst_re = worst_re.max(e.re);
                    worst_angle = worst_angle.max(e.im.abs().atan2(-e.re).to_degrees());
                    if !regions.iter().all(|r| r.contains(e.re, e.im)) {
                        all = false;
                    }
                }
            }
        }
    }
    let line = format!(
        "{}: {count} closed-loop poles (4 rules × {} corners × 6): {}; largest real part {:.2} (bound −{}), largest angle from the negative real axis {:.1}° (bound {}°)\n",
        s.name(),
        scales.len() * scales.len(),
        if all { "all inside the region" } else { "SOME OUTSIDE the region" },
        worst_re,
        min_decay_per_s,
        worst_angle,
        sector_half_angle_deg
    );
    Some((line, all))
}

/// The local matrix A₀₁ at the paper's corner computed with the scenario's motor (its J_m and
/// B_m are the `[actuator]`'s `rotor_inertia_kg_m2` and `friction_n_m_s`: the motor alone, as the
/// paper's matrices are, without the rig's load), beside the printed entries.
pub fn local_matrices_report(motor: &Ipmsm) -> String {
    let a = local_matrix(motor);
    let mut s = format!(
        "Local matrices at the paper's corner (ω = {} \"rad/s\", i_q = {} A, J_m = {}, B_m = {} from the scenario's [actuator]):\n",
        A01_CORNER.0, A01_CORNER.1, motor.jm, motor.bm
    );
    for e in &PRINTED_A01 {
        let _ = writeln!(
            s,
            "  {:<34} {:>12.2}   paper: {}",
            e.name,
            a[(e.row, e.col)],
            e.printed
        );
    }
    for (name, v, printed) in [
        ("A_Bm·B_m: ω̇ = −B_m/J_m ω", a[(1, 1)], "in A_Bm"),
        ("A_Rs·R_s: i̇_d = −R_s/L_d i_d", a[(2, 2)], "in A_Rs"),
        ("A_Rs·R_s: i̇_q = −R_s/L_q i_q", a[(3, 3)], "in A_Rs"),
    ] {
        let _ = writeln!(s, "  {name:<34} {v:>12.2}   paper: {printed}");
    }
    s
}

/// A₀₁ (augmented, 6 × 6) of `motor` alone at the paper's corner.
fn local_matrix(motor: &Ipmsm) -> nalgebra::DMatrix<f64> {
    let m = Mechanics {
        inertia: motor.jm,
        friction: motor.bm,
    };
    rule_matrix(motor, m, A01_CORNER.0, A01_CORNER.1)
}

/// The relative tolerance of "reproduced" for Table 2: the paper's values are read off its
/// figures to one or two significant digits, from runs with measurement noise of unstated level.
pub const TABLE2_TOLERANCE: f64 = 0.25;

/// Runs the comparison and returns the report: the table, the pole checks, the local matrices and
/// the verdicts.
pub fn reproduce(scenarios: &[Scenario], scales: &[f64], window: Window) -> Result<Reproduction> {
    let study = drive_study(scenarios, scales, window)?;
    let mut body = markdown(&study.rows);
    body.push('\n');
    for (line, _) in &study.poles {
        body += line;
    }
    if let Some(m) = &study.motor {
        body.push('\n');
        body += &local_matrices_report(m);
    }
    let mut headlines = table2_headlines(&study.rows);
    headlines.extend(robustness_headline(&study.poles, scales));
    if let Some(m) = &study.motor {
        headlines.extend(local_matrix_headlines(m));
    }
    Ok(Reproduction {
        citation: CITATION,
        markdown: body,
        table: table(&study.rows),
        headlines,
    })
}

/// The rows the verdicts read: the nominal motor (or the first corner run), on the physics plant
/// when it ran; one per Table 2 method, in the table's order.
fn headline_rows(rows: &[DriveRow]) -> Vec<(&'static Table2Row, &DriveRow)> {
    let nominal = rows.iter().any(|r| r.rs_scale == 1.0 && r.bm_scale == 1.0);
    let plant = if rows.iter().any(|r| r.plant == "physics") {
        "physics"
    } else {
        "analytic"
    };
    TABLE2
        .iter()
        .filter_map(|p| {
            rows.iter()
                .find(|r| {
                    r.controller == p.controller
                        && r.plant == plant
                        && (!nominal || (r.rs_scale == 1.0 && r.bm_scale == 1.0))
                })
                .map(|r| (p, r))
        })
        .collect()
}

/// One Table 2 number against the sandbox's, within [`TABLE2_TOLERANCE`].
fn table2_number(quantity: String, paper: f64, ours: f64, unit: &str, at: &str) -> Headline {
    let verdict = if super::within(ours, paper, TABLE2_TOLERANCE) {
        Verdict::Reproduced {
            tolerance: format!(
                "within {:.0} %: {}",
                100.0 * TABLE2_TOLERANCE,
                super::percent_off(ours, paper)
            ),
        }
    } else {
        Verdict::NotReproduced {
            reason: format!(
                "{} off; the paper prints neither its gains nor its noise level nor the inertia its load acts on, and the sandbox's gains are its own solve of the paper's design problem on the bundled rig",
                super::percent_off(ours, paper)
            ),
        }
    };
    Headline {
        quantity,
        paper: format!("{paper}{unit}"),
        sandbox: format!("{ours:.3}{unit} ({at})"),
        paper_value: finite(paper),
        sandbox_value: finite(ours),
        unit: Some(unit.trim().to_string()),
        verdict,
    }
}

/// E_max, E_p-p and T_s per method, and the ranking of the two methods.
fn table2_headlines(rows: &[DriveRow]) -> Vec<Headline> {
    let picked = headline_rows(rows);
    let mut out = Vec::new();
    for (p, r) in &picked {
        let at = format!("{}, R_s × {}, B_m × {}", r.plant, r.rs_scale, r.bm_scale);
        let q = |what: &str| format!("{what} of the {} (Table 2)", p.label);
        out.push(table2_number(
            q("E_max"),
            p.e_max_deg,
            r.e_max_deg,
            "°",
            &at,
        ));
        if p.consistent() {
            out.push(table2_number(q("E_p-p"), p.e_pp_deg, r.e_pp_deg, "°", &at));
        } else {
            out.push(Headline {
                quantity: q("E_p-p"),
                paper: format!("{}°", p.e_pp_deg),
                sandbox: format!("{:.3}° ({at})", r.e_pp_deg),
                paper_value: finite(p.e_pp_deg),
                sandbox_value: finite(r.e_pp_deg),
                unit: Some("°".into()),
                verdict: Verdict::NotComparable {
                    why: format!(
                        "Table 2 is internally inconsistent here: E_p-p = {}° > 2·E_max = {}°, impossible for one error signal (max e − min e ≤ 2·max |e|); the text's notation suggests E_max is from the step load and E_p-p from the benchmark load of its Fig. 7, which is not modelled here",
                        p.e_pp_deg,
                        2.0 * p.e_max_deg
                    ),
                },
            });
        }
        out.push(table2_number(
            q("T_s"),
            p.settling_s,
            r.settling_s,
            " s",
            &at,
        ));
    }
    if let [(pp, pdc), (pf, fl)] = picked[..] {
        let better = pdc.e_max_deg < fl.e_max_deg && pdc.settling_s < fl.settling_s;
        out.push(Headline {
            quantity:
                "the PDC rejects the load and settles better than feedback linearisation (Table 2)"
                    .into(),
            paper: format!(
                "E_max ratio {:.1}, T_s ratio {:.2}",
                pf.e_max_deg / pp.e_max_deg,
                pf.settling_s / pp.settling_s
            ),
            sandbox: format!(
                "E_max ratio {:.1}, T_s ratio {:.2} ({})",
                fl.e_max_deg / pdc.e_max_deg,
                fl.settling_s / pdc.settling_s,
                pdc.plant
            ),
            paper_value: finite(pf.e_max_deg / pp.e_max_deg),
            sandbox_value: finite(fl.e_max_deg / pdc.e_max_deg),
            unit: None,
            verdict: if better {
                Verdict::Reproduced {
                    tolerance: "the order of both E_max and T_s (ratio > 1)".into(),
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the sandbox's PDC does not beat feedback linearisation on both".into(),
                }
            },
        });
    }
    out
}

/// The paper's robustness claim (its Fig. 12: R_s and B_m varied by ±50 %) against the pole check.
fn robustness_headline(poles: &[(String, bool)], scales: &[f64]) -> Option<Headline> {
    let all = poles.iter().all(|(_, ok)| *ok);
    let (lo, hi) = scales
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    (!poles.is_empty()).then(|| Headline {
        quantity: "closed-loop poles in the design region over the R_s, B_m corners (Fig. 12's robustness)".into(),
        paper: "\"good robustness\" for R_s, B_m ± 50 % (a figure, no number)".into(),
        sandbox: format!(
            "{} at R_s, B_m × {lo}…{hi}",
            if all { "all inside" } else { "some outside" }
        ),
        paper_value: None,
        sandbox_value: None,
        unit: None,
        verdict: if all {
            Verdict::Reproduced {
                tolerance: "every pole of every rule at every corner in Re s < −decay ∩ the sector".into(),
            }
        } else {
            Verdict::NotReproduced {
                reason: "the gains were not designed over these corners (set rs_variation, bm_variation)".into(),
            }
        },
    })
}

/// Each printed entry of A₀₁ against the one computed with the scenario's motor: reproduced when
/// its magnitude rounds to the printed integer (the extraction lost minus signs).
fn local_matrix_headlines(motor: &Ipmsm) -> Vec<Headline> {
    let a = local_matrix(motor);
    PRINTED_A01
        .iter()
        .map(|e| {
            let v = a[(e.row, e.col)];
            let verdict = if (v.abs() - e.printed).abs() <= 0.5 {
                Verdict::Reproduced {
                    tolerance: if v < 0.0 {
                        "in magnitude, to the printed integer (the text lost the minus sign)".into()
                    } else {
                        "to the printed integer".into()
                    },
                }
            } else {
                Verdict::NotReproduced {
                    reason: "the printed entry does not follow from the paper's own coefficients (h₈ = −P₀ L_d/L_q) and Table 1".into(),
                }
            };
            Headline {
                quantity: format!("{} at the paper's corner", e.name),
                paper: format!("{}", e.printed),
                sandbox: format!("{v:.2}"),
                paper_value: finite(e.printed),
                sandbox_value: finite(v),
                unit: None,
                verdict,
            }
        })
        .collect()
}
