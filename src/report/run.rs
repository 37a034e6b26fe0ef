//! The page of one run, from its recording: the summary (per plant: status, settling, final
//! state, peak inputs; the physics − analytic differences), then one time plot per state with
//! both plants, one per state of their difference, and one per input with its limits.

use std::path::Path;

use super::html::Page;
use super::plot::{self, Level, Line};
use super::source::Source;
use super::Built;
use crate::error::{Error, Location, Result};
use crate::metrics::{max_state_differences, settling_time_s, state_difference, PlantSummary};
use crate::plant::PlantKind;
use crate::record::read::RecordingContents;
use crate::sim::Trace;

/// The plant's colour in every plot.
pub fn color(plant: PlantKind) -> plot::RGBColor {
    match plant {
        PlantKind::Physics => plot::PHYSICS,
        PlantKind::Analytic => plot::ANALYTIC,
    }
}

/// The plant's stroke width in time plots, px: physics wide under the analytic line.
pub fn width(plant: PlantKind) -> u32 {
    match plant {
        PlantKind::Physics => 3,
        PlantKind::Analytic => 2,
    }
}

/// The page of the recording `rec` read from `path`.
pub fn page(path: &Path, rec: &RecordingContents) -> Result<Built> {
    let traces = rec.traces();
    if traces.is_empty() {
        return Err(Error::input(
            Location::file(path),
            "the recording holds no loopsim run: no meta/layout and no series/{plant}/state/… series",
            "report a recording written by `loopsim run SCENARIO --out FILE.rrd`",
        ));
    }
    let text = |key: &str| rec.texts.get(key).map(String::as_str);
    let source = Source::of(path, text("meta/scenario"), text("meta/scenario_path"));
    let mut page = Page::new(&format!("Run report: {}", source.name()));
    page.paragraph(&format!(
        "Recording {} ({}).",
        path.display(),
        rec.texts
            .get("meta/loopsim")
            .map_or("not written by loopsim", String::as_str)
    ));
    if let Some(d) = source
        .scenario
        .as_ref()
        .and_then(|s| s.file.description.clone())
    {
        page.paragraph(&d);
    }
    summary(&mut page, &source, rec, &traces);
    let svgs = plots(&mut page, &source, &traces)?;
    Ok(Built {
        html: page.render(),
        plots: svgs,
    })
}

/// The plant's status: diverged (its event, or samples that stop before the run's end),
/// converged (|state| within the band over the last second, for the settling states) or not.
fn status(
    t: &Trace,
    rec: &RecordingContents,
    source: &Source,
    band: f64,
    states: &[String],
) -> String {
    let end = t.t_s.last().copied().unwrap_or(0.0);
    let event = rec
        .texts
        .get("events")
        .filter(|e| e.starts_with(&format!("{} diverged", t.plant.name())));
    let short = match (source.duration_s(), source.dt_s()) {
        (Some(d), Some(dt)) => end < d - 1.5 * dt,
        _ => false,
    };
    if let Some(e) = event {
        return e.clone();
    }
    if short {
        return format!("diverged: its samples stop at t = {end:.3} s");
    }
    let inside = states.iter().all(|s| {
        t.state_names.iter().position(|n| n == s).is_some_and(|i| {
            t.t_s
                .iter()
                .zip(&t.states[i])
                .filter(|(time, _)| **time >= end - 1.0)
                .all(|(_, v)| v.abs() <= band)
        })
    });
    if inside {
        format!(
            "converged (|{}| ≤ {band} over the last second)",
            states.join("|, |")
        )
    } else {
        format!(
            "not converged (|{}| ≤ {band} over the last second fails)",
            states.join("|, |")
        )
    }
}

/// The summary tables.
fn summary(page: &mut Page, source: &Source, rec: &RecordingContents, traces: &[Trace]) {
    page.heading("Summary");
    let (band, states) = source.settling(&traces[0].state_names);
    let rows: Vec<Vec<String>> = traces
        .iter()
        .map(|t| {
            let settle: Vec<String> = states
                .iter()
                .filter_map(|s| settling_time_s(t, s, band).map(|v| format!("{s}: {v:.3} s")))
                .collect();
            vec![
                t.plant.name().to_string(),
                t.t_s.len().to_string(),
                format!(
                    "{:.3} … {:.3}",
                    t.t_s.first().copied().unwrap_or(0.0),
                    t.t_s.last().copied().unwrap_or(0.0)
                ),
                status(t, rec, source, band, &states),
                settle.join(", "),
            ]
        })
        .collect();
    let settling = format!("settling (last |state| > {band})");
    let header = ["plant", "samples", "t [s]", "status", &settling];
    page.table(&header.map(String::from), &rows);
    let summaries: Vec<PlantSummary> = traces.iter().map(PlantSummary::of).collect();
    let unit = |name: &str| {
        source
            .model
            .as_ref()
            .and_then(|m| m.state_unit(name))
            .unwrap_or("")
    };
    let mut header = vec!["final state".to_string(), "unit".into()];
    header.extend(traces.iter().map(|t| t.plant.name().to_string()));
    let rows: Vec<Vec<String>> = traces[0]
        .state_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut r = vec![name.clone(), unit(name).to_string()];
            r.extend(summaries.iter().map(|s| format!("{:.6}", s.final_state[i])));
            r
        })
        .collect();
    page.table(&header, &rows);
    input_table(page, source, traces, &summaries);
    diff_table(page, traces);
}

/// Peak |applied input| per plant beside the limit.
fn input_table(page: &mut Page, source: &Source, traces: &[Trace], summaries: &[PlantSummary]) {
    let mut header = vec!["peak |input|".to_string(), "unit".into()];
    header.extend(traces.iter().map(|t| t.plant.name().to_string()));
    header.push("limit".into());
    let rows: Vec<Vec<String>> = traces[0]
        .input_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let info = source.model.as_ref().and_then(|m| m.input(name));
            let mut r = vec![name.clone(), info.map_or("", |(u, _)| u).to_string()];
            r.extend(summaries.iter().map(|s| format!("{:.4}", s.peak_input[i])));
            r.push(info.map_or("unknown".into(), |(_, l)| format!("{l}")));
            r
        })
        .collect();
    page.table(&header, &rows);
    match &source.model {
        Some(m) => page.note(&format!(
            "Units and limits from the scenario's model, its files resolved as if the scenario were {}.",
            m.resolved_from.display()
        )),
        None => page.note(
            "Units and actuator limits are left out: the scenario's robot could not be rebuilt from where the recording says the scenario was, beside the recording, scenarios/ or the working directory (the scenario or its URDF moved: run `loopsim report` from where the scenario's relative paths resolve).",
        ),
    }
}

/// The physics − analytic table, when both plants ran.
fn diff_table(page: &mut Page, traces: &[Trace]) {
    let (Some(p), Some(a)) = (
        trace(traces, PlantKind::Physics),
        trace(traces, PlantKind::Analytic),
    ) else {
        return;
    };
    let rows: Vec<Vec<String>> = max_state_differences(p, a)
        .iter()
        .map(|d| {
            vec![
                d.name.clone(),
                format!("{:.3e}", d.max_abs),
                format!("{:.3}", d.at_s),
            ]
        })
        .collect();
    page.table(
        &[
            "physics − analytic".into(),
            "max |Δ|".into(),
            "at t [s]".into(),
        ],
        &rows,
    );
}

fn trace(traces: &[Trace], plant: PlantKind) -> Option<&Trace> {
    traces.iter().find(|t| t.plant == plant)
}

/// `name [unit]`, or `name` when the unit is unknown.
fn labelled(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) if !u.is_empty() => format!("{name} [{u}]"),
        _ => name.to_string(),
    }
}

/// One line per plant, in its colour and width, of the series `values` picks from its trace.
fn plant_lines<'a>(traces: &'a [Trace], values: impl Fn(&'a Trace) -> &'a [f64]) -> Vec<Line<'a>> {
    traces
        .iter()
        .map(|t| Line {
            label: t.plant.name().into(),
            color: color(t.plant),
            width: width(t.plant),
            t_s: &t.t_s,
            values: values(t),
        })
        .collect()
}

/// The plots: states, differences, inputs; returns how many.
fn plots(page: &mut Page, source: &Source, traces: &[Trace]) -> Result<usize> {
    let names: Vec<(&str, plot::RGBColor)> = traces
        .iter()
        .map(|t| (t.plant.name(), color(t.plant)))
        .collect();
    let key: Vec<(&str, (u8, u8, u8))> = names.iter().map(|(n, c)| (*n, (c.0, c.1, c.2))).collect();
    let unit = |name: &str| source.model.as_ref().and_then(|m| m.state_unit(name));
    let first = &traces[0];
    page.heading("States");
    page.plant_key(&key);
    let mut states = Vec::new();
    for (i, name) in first.state_names.iter().enumerate() {
        let lines = plant_lines(traces, |t| &t.states[i]);
        states.push(plot::time_plot(
            name,
            &labelled(name, unit(name)),
            &lines,
            &[],
        )?);
    }
    page.plots(&states);
    let mut count = states.len();
    if let (Some(p), Some(a)) = (
        trace(traces, PlantKind::Physics),
        trace(traces, PlantKind::Analytic),
    ) {
        page.heading("Differences (physics − analytic)");
        let mut diffs = Vec::new();
        for (i, name) in first.state_names.iter().enumerate() {
            let d = state_difference(p, a, i);
            let line = Line {
                label: "physics − analytic".into(),
                color: plot::DIFF,
                width: 2,
                t_s: &p.t_s[..d.len()],
                values: &d,
            };
            diffs.push(plot::time_plot(
                &format!("Δ {name}"),
                &labelled(&format!("Δ {name}"), unit(name)),
                &[line],
                &[],
            )?);
        }
        page.plots(&diffs);
        count += diffs.len();
    }
    page.heading("Inputs (applied) and their limits");
    let mut inputs = Vec::new();
    for (i, name) in first.input_names.iter().enumerate() {
        let info = source.model.as_ref().and_then(|m| m.input(name));
        let lines = plant_lines(traces, |t| &t.inputs[i]);
        let levels: Vec<Level> = info
            .filter(|(_, l)| l.is_finite())
            .map(|(_, l)| {
                vec![
                    Level {
                        label: format!("limit ±{l}"),
                        value: l,
                    },
                    Level {
                        label: String::new(),
                        value: -l,
                    },
                ]
            })
            .unwrap_or_default();
        inputs.push(plot::time_plot(
            name,
            &labelled(name, info.map(|(u, _)| u)),
            &lines,
            &levels,
        )?);
    }
    page.plots(&inputs);
    Ok(count + inputs.len())
}
