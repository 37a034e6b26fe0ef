//! `loopsim inspect` and `loopsim compare`: what a saved recording holds, its metrics recomputed
//! from the recorded series, CSV export, and a numeric comparison of two recordings.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::metrics::max_state_differences;
use crate::plant::PlantKind;
use crate::record::read::{read_recording, RecordingContents};
use crate::runner::{diff_metrics, plant_metrics};

/// The text `inspect` prints for a recording.
pub fn inspect(path: &Path) -> Result<(RecordingContents, String)> {
    let rec = read_recording(path)?;
    let mut s = String::new();
    let version = rec
        .texts
        .get("meta/loopsim")
        .cloned()
        .unwrap_or_else(|| "not written by loopsim (no meta/loopsim)".into());
    let _ = writeln!(s, "recording  {} ({version})", path.display());
    if let Some(scenario) = rec.texts.get("meta/scenario") {
        let name = scenario
            .lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix("name")
                    .and_then(|r| r.trim_start().strip_prefix('='))
            })
            .map(|v| v.trim().trim_matches('"').to_string());
        let _ = writeln!(
            s,
            "scenario   {} ({} lines in meta/scenario; `inspect --scenario` prints it)",
            name.unwrap_or_else(|| "unnamed".into()),
            scenario.lines().count()
        );
    }
    let times: Vec<i64> = rec
        .scalars
        .values()
        .flat_map(|v| [v.first().map(|x| x.0), v.last().map(|x| x.0)])
        .flatten()
        .collect();
    if let (Some(lo), Some(hi)) = (times.iter().min(), times.iter().max()) {
        let _ = writeln!(
            s,
            "timeline   {}: {:.3} … {:.3} s",
            crate::record::TIMELINE,
            *lo as f64 * 1e-9,
            *hi as f64 * 1e-9
        );
    }
    let layout = if rec.blueprint_chunks > 0 {
        format!("blueprint ({} chunks)", rec.blueprint_chunks)
    } else {
        "none (the viewer picks one)".into()
    };
    let _ = writeln!(s, "layout     {layout}");
    let _ = writeln!(s, "entities   {}", rec.entity_rows.len());
    for (entity, rows) in &rec.entity_rows {
        let kind = if rec.scalars.contains_key(entity) {
            "samples"
        } else {
            "rows"
        };
        let _ = writeln!(s, "           {entity:<36} {rows} {kind}");
    }
    let traces = rec.traces();
    if traces.is_empty() {
        let _ = writeln!(
            s,
            "metrics    none (no meta/layout and loopsim series in this recording)"
        );
        return Ok((rec, s));
    }
    let _ = writeln!(s, "metrics recomputed from the recorded series:");
    for t in &traces {
        let (first, last) = (
            t.t_s.first().copied().unwrap_or(0.0),
            t.t_s.last().copied().unwrap_or(0.0),
        );
        let _ = writeln!(
            s,
            "{:<10} {} samples, t = {first:.3} … {last:.3} s",
            t.plant.name(),
            t.t_s.len()
        );
        s += &plant_metrics(t);
    }
    let physics = traces.iter().find(|t| t.plant == PlantKind::Physics);
    let analytic = traces.iter().find(|t| t.plant == PlantKind::Analytic);
    if let (Some(p), Some(a)) = (physics, analytic) {
        s += &diff_metrics(&max_state_differences(p, a));
    }
    if let Some(events) = rec.texts.get("events") {
        let _ = writeln!(s, "events     {events}");
    }
    Ok((rec, s))
}

/// Writes the scalar series whose entity path contains any of `patterns` (all if empty) as CSV:
/// a `time_s` column, then one column per series, one row per recorded time.
pub fn write_csv(rec: &RecordingContents, patterns: &[String], out: &Path) -> Result<usize> {
    let chosen: Vec<&String> = rec
        .scalars
        .keys()
        .filter(|k| patterns.is_empty() || patterns.iter().any(|p| k.contains(p.as_str())))
        .collect();
    if chosen.is_empty() {
        return Err(Error::input(
            crate::error::Location::file(out),
            format!("no recorded series matches {patterns:?}"),
            "`loopsim inspect FILE.rrd` lists the entity paths; --series takes a part of one",
        ));
    }
    let times: BTreeSet<i64> = chosen
        .iter()
        .flat_map(|k| rec.scalars[*k].iter().map(|(t, _)| *t))
        .collect();
    let mut text = String::from("time_s");
    for k in &chosen {
        text.push(',');
        text.push_str(k);
    }
    text.push('\n');
    let mut cursors = vec![0usize; chosen.len()];
    for t in &times {
        let _ = write!(text, "{}", *t as f64 * 1e-9);
        for (c, k) in cursors.iter_mut().zip(&chosen) {
            let series = &rec.scalars[*k];
            text.push(',');
            if *c < series.len() && series[*c].0 == *t {
                let _ = write!(text, "{}", series[*c].1);
                *c += 1;
            }
        }
        text.push('\n');
    }
    std::fs::write(out, text).map_err(|e| Error::io("cannot write CSV", out, e))?;
    Ok(chosen.len())
}

/// One series compared between two recordings.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesComparison {
    pub entity: String,
    pub max_abs: f64,
    /// Time of the largest difference, s.
    pub at_s: f64,
    /// Largest |a − b| / (abs_tol + rel_tol·|b|): ≤ 1 passes.
    pub worst_ratio: f64,
    pub common_samples: usize,
    pub passed: bool,
}

/// The outcome of `compare`.
#[derive(Clone, Debug, Default)]
pub struct Comparison {
    pub series: Vec<SeriesComparison>,
    pub only_in_a: Vec<String>,
    pub only_in_b: Vec<String>,
}

impl Comparison {
    pub fn passed(&self) -> bool {
        self.only_in_a.is_empty()
            && self.only_in_b.is_empty()
            && self.series.iter().all(|s| s.passed)
    }

    pub fn text(&self, abs_tol: f64, rel_tol: f64) -> String {
        let mut s = format!("tolerance |a − b| ≤ {abs_tol:e} + {rel_tol:e}·|b|\n");
        for c in &self.series {
            let _ = writeln!(
                s,
                "{} {:<36} max |Δ| {:.3e} at t = {:.3} s ({} samples)",
                if c.passed { "ok  " } else { "FAIL" },
                c.entity,
                c.max_abs,
                c.at_s,
                c.common_samples
            );
        }
        for e in &self.only_in_a {
            let _ = writeln!(s, "FAIL {e:<36} only in A");
        }
        for e in &self.only_in_b {
            let _ = writeln!(s, "FAIL {e:<36} only in B");
        }
        let failed = self.series.iter().filter(|c| !c.passed).count()
            + self.only_in_a.len()
            + self.only_in_b.len();
        let _ = writeln!(s, "{} series compared, {failed} failed", self.series.len());
        s
    }
}

/// |a − b| of two samples at the same time: 0 when both are NaN or both the same infinity (the
/// same value recorded twice), ∞ when only one is non-finite or the infinities differ.
pub fn sample_difference(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        0.0
    } else if a.is_finite() && b.is_finite() {
        (a - b).abs()
    } else {
        f64::INFINITY
    }
}

/// Compares the scalar series of two recordings sample by sample (matched by time).
pub fn compare(
    a: &RecordingContents,
    b: &RecordingContents,
    abs_tol: f64,
    rel_tol: f64,
) -> Comparison {
    let mut out = Comparison::default();
    for (entity, sa) in &a.scalars {
        let Some(sb) = b.scalars.get(entity) else {
            out.only_in_a.push(entity.clone());
            continue;
        };
        let (mut i, mut j) = (0, 0);
        let (mut max_abs, mut at_s, mut worst, mut common) = (0.0_f64, 0.0, 0.0_f64, 0);
        while i < sa.len() && j < sb.len() {
            match sa[i].0.cmp(&sb[j].0) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    let d = sample_difference(sa[i].1, sb[j].1);
                    let allowed = abs_tol + rel_tol * sb[j].1.abs();
                    let ratio = if d == 0.0 {
                        0.0
                    } else if d.is_finite() && allowed > 0.0 {
                        d / allowed
                    } else {
                        f64::INFINITY
                    };
                    if d > max_abs {
                        max_abs = d;
                        at_s = sa[i].0 as f64 * 1e-9;
                    }
                    worst = worst.max(ratio);
                    common += 1;
                    i += 1;
                    j += 1;
                }
            }
        }
        let passed = common > 0 && common == sa.len().max(sb.len()) && worst <= 1.0;
        out.series.push(SeriesComparison {
            entity: entity.clone(),
            max_abs,
            at_s,
            worst_ratio: worst,
            common_samples: common,
            passed,
        });
    }
    out.only_in_b = b
        .scalars
        .keys()
        .filter(|k| !a.scalars.contains_key(*k))
        .cloned()
        .collect();
    out
}
