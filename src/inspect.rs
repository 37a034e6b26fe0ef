//! `loopsim inspect` and `loopsim compare`: what a saved recording holds, its metrics recomputed
//! from the recorded series, CSV export, and a numeric comparison of two recordings.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::metrics::{max_state_differences, PlantSummary, SeriesDiff};
use crate::plant::PlantKind;
use crate::record::read::{read_recording, RecordingContents};
use crate::runner::diff_metrics;

/// What `inspect` shows of a recording: its header, entities and the metrics recomputed from its
/// series. [`InspectSummary::text`] prints it; its JSON form is `inspect --format json`'s.
#[derive(Clone, Debug, serde::Serialize)]
pub struct InspectSummary {
    pub recording: PathBuf,
    /// `meta/loopsim` (the loopsim version that wrote it), if any.
    pub written_by: Option<String>,
    /// The scenario stored in `meta/scenario`, if any.
    pub scenario: Option<StoredScenario>,
    /// The span of the recorded scalar samples, if any.
    pub timeline: Option<Timeline>,
    /// Chunks of the stored viewer layout (0: none).
    pub blueprint_chunks: usize,
    pub entities: Vec<Entity>,
    /// Per recorded plant, its metrics recomputed from the series.
    pub plants: Vec<RecordedPlant>,
    /// Physics − analytic per state, when both plants are recorded.
    pub physics_minus_analytic: Option<Vec<SeriesDiff>>,
    /// The `events` text, if any.
    pub events: Option<String>,
}

/// The scenario a recording stores.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StoredScenario {
    /// Its `name = …`, if it has one.
    pub name: Option<String>,
    pub lines: usize,
}

/// The first and last sample time on the recording's timeline.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Timeline {
    pub name: &'static str,
    pub start_s: f64,
    pub end_s: f64,
}

/// One entity path and how many rows it holds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Entity {
    pub path: String,
    pub rows: usize,
    /// `samples` for a scalar series, `rows` for anything else.
    pub kind: &'static str,
}

/// One plant's metrics recomputed from a recording.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RecordedPlant {
    /// The first sample's time, s (the summary has the last, `end_s`).
    pub start_s: f64,
    #[serde(flatten)]
    pub summary: PlantSummary,
}

/// The text `inspect` prints for a recording.
pub fn inspect(path: &Path) -> Result<(RecordingContents, String)> {
    let (rec, summary) = summarize(path)?;
    let text = summary.text();
    Ok((rec, text))
}

/// Reads a recording and recomputes what `inspect` shows of it.
pub fn summarize(path: &Path) -> Result<(RecordingContents, InspectSummary)> {
    let rec = read_recording(path)?;
    let scenario = rec.texts.get("meta/scenario").map(|text| StoredScenario {
        name: text
            .lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix("name")
                    .and_then(|r| r.trim_start().strip_prefix('='))
            })
            .map(|v| v.trim().trim_matches('"').to_string()),
        lines: text.lines().count(),
    });
    let times: Vec<i64> = rec
        .scalars
        .values()
        .flat_map(|v| [v.first().map(|x| x.0), v.last().map(|x| x.0)])
        .flatten()
        .collect();
    let timeline = match (times.iter().min(), times.iter().max()) {
        (Some(lo), Some(hi)) => Some(Timeline {
            name: crate::record::TIMELINE,
            start_s: *lo as f64 * 1e-9,
            end_s: *hi as f64 * 1e-9,
        }),
        _ => None,
    };
    let entities = rec
        .entity_rows
        .iter()
        .map(|(entity, rows)| Entity {
            path: entity.clone(),
            rows: *rows,
            kind: if rec.scalars.contains_key(entity) {
                "samples"
            } else {
                "rows"
            },
        })
        .collect();
    let traces = rec.traces();
    let plants = traces
        .iter()
        .map(|t| RecordedPlant {
            start_s: t.t_s.first().copied().unwrap_or(0.0),
            summary: PlantSummary::of(t),
        })
        .collect();
    let physics = traces.iter().find(|t| t.plant == PlantKind::Physics);
    let analytic = traces.iter().find(|t| t.plant == PlantKind::Analytic);
    let summary = InspectSummary {
        recording: path.to_path_buf(),
        written_by: rec.texts.get("meta/loopsim").cloned(),
        scenario,
        timeline,
        blueprint_chunks: rec.blueprint_chunks,
        entities,
        plants,
        physics_minus_analytic: physics
            .zip(analytic)
            .map(|(p, a)| max_state_differences(p, a)),
        events: rec.texts.get("events").cloned(),
    };
    Ok((rec, summary))
}

impl InspectSummary {
    /// The text `inspect` prints.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let version = self
            .written_by
            .clone()
            .unwrap_or_else(|| "not written by loopsim (no meta/loopsim)".into());
        let _ = writeln!(s, "recording  {} ({version})", self.recording.display());
        if let Some(scenario) = &self.scenario {
            let _ = writeln!(
                s,
                "scenario   {} ({} lines in meta/scenario; `inspect --scenario` prints it)",
                scenario.name.as_deref().unwrap_or("unnamed"),
                scenario.lines
            );
        }
        if let Some(t) = &self.timeline {
            let _ = writeln!(
                s,
                "timeline   {}: {:.3} … {:.3} s",
                t.name, t.start_s, t.end_s
            );
        }
        let layout = if self.blueprint_chunks > 0 {
            format!("blueprint ({} chunks)", self.blueprint_chunks)
        } else {
            "none (the viewer picks one)".into()
        };
        let _ = writeln!(s, "layout     {layout}");
        let _ = writeln!(s, "entities   {}", self.entities.len());
        for e in &self.entities {
            let _ = writeln!(s, "           {:<36} {} {}", e.path, e.rows, e.kind);
        }
        if self.plants.is_empty() {
            let _ = writeln!(
                s,
                "metrics    none (no meta/layout and loopsim series in this recording)"
            );
            return s;
        }
        let _ = writeln!(s, "metrics recomputed from the recorded series:");
        for p in &self.plants {
            let _ = writeln!(
                s,
                "{:<10} {} samples, t = {:.3} … {:.3} s",
                p.summary.plant.name(),
                p.summary.samples,
                p.start_s,
                p.summary.end_s
            );
            s += &p.summary.text();
        }
        if let Some(diffs) = &self.physics_minus_analytic {
            s += &diff_metrics(diffs);
        }
        if let Some(events) = &self.events {
            let _ = writeln!(s, "events     {events}");
        }
        s
    }
}

/// Writes the scalar series whose entity path contains any of `patterns` (all if empty) as CSV
/// (through the csv crate: a path with a comma or quote is quoted): a `time_s` column, then one
/// column per series, one row per recorded time, an empty cell where a series has no sample.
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
    let io = |e: std::io::Error| Error::io("cannot write CSV", out, e);
    let mut w = csv::Writer::from_path(out).map_err(|e| io(e.into()))?;
    w.write_record(std::iter::once("time_s").chain(chosen.iter().map(|k| k.as_str())))
        .map_err(|e| io(e.into()))?;
    let mut cursors = vec![0usize; chosen.len()];
    for t in &times {
        let mut row = vec![(*t as f64 * 1e-9).to_string()];
        for (c, k) in cursors.iter_mut().zip(&chosen) {
            let series = &rec.scalars[*k];
            if *c < series.len() && series[*c].0 == *t {
                row.push(series[*c].1.to_string());
                *c += 1;
            } else {
                row.push(String::new());
            }
        }
        w.write_record(&row).map_err(|e| io(e.into()))?;
    }
    w.flush().map_err(io)?;
    Ok(chosen.len())
}

/// One series compared between two recordings.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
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

/// The outcome of `compare`; its JSON form (`compare --format json`) adds the tolerances, the
/// verdict and the counts [`Comparison::text`] ends with.
#[derive(Clone, Debug, Default)]
pub struct Comparison {
    /// The tolerances compared with: |a − b| ≤ abs_tol + rel_tol·|b|.
    pub abs_tol: f64,
    pub rel_tol: f64,
    pub series: Vec<SeriesComparison>,
    pub only_in_a: Vec<String>,
    pub only_in_b: Vec<String>,
}

/// The JSON form of a [`Comparison`].
#[derive(serde::Serialize)]
struct ComparisonJson<'a> {
    abs_tol: f64,
    rel_tol: f64,
    passed: bool,
    compared: usize,
    failed: usize,
    series: &'a [SeriesComparison],
    only_in_a: &'a [String],
    only_in_b: &'a [String],
}

impl serde::Serialize for Comparison {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        ComparisonJson {
            abs_tol: self.abs_tol,
            rel_tol: self.rel_tol,
            passed: self.passed(),
            compared: self.series.len(),
            failed: self.failed(),
            series: &self.series,
            only_in_a: &self.only_in_a,
            only_in_b: &self.only_in_b,
        }
        .serialize(serializer)
    }
}

impl Comparison {
    pub fn passed(&self) -> bool {
        self.only_in_a.is_empty()
            && self.only_in_b.is_empty()
            && self.series.iter().all(|s| s.passed)
    }

    /// Series that failed, or are in one recording only.
    pub fn failed(&self) -> usize {
        self.series.iter().filter(|c| !c.passed).count()
            + self.only_in_a.len()
            + self.only_in_b.len()
    }

    /// The text `compare` prints.
    pub fn text(&self) -> String {
        let (abs_tol, rel_tol) = (self.abs_tol, self.rel_tol);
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
        let _ = writeln!(
            s,
            "{} series compared, {} failed",
            self.series.len(),
            self.failed()
        );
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
    let mut out = Comparison {
        abs_tol,
        rel_tol,
        ..Comparison::default()
    };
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
