//! Reading `.rrd` files back: entities, their row counts, and scalar series on `sim_time`.

use std::collections::BTreeMap;
use std::path::Path;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

use super::{Layout, TIMELINE};
use crate::error::{Error, Result};
use crate::plant::PlantKind;
use crate::sim::Trace;

/// What a recording holds, as loopsim reads it back.
#[derive(Clone, Debug, Default)]
pub struct RecordingContents {
    /// Rows per entity path (static rows included).
    pub entity_rows: BTreeMap<String, usize>,
    /// Scalar series by entity path: (time in ns on `sim_time`, value), in time order.
    pub scalars: BTreeMap<String, Vec<(i64, f64)>>,
    /// Text documents by entity path (for example `meta/scenario`).
    pub texts: BTreeMap<String, String>,
    /// Chunks of the viewer layout (blueprint) stored with the recording.
    pub blueprint_chunks: usize,
}

/// Decodes every chunk of the recording at `path`.
pub fn read_recording(path: &Path) -> Result<RecordingContents> {
    let err = |m: String| Error::Recording {
        path: path.to_path_buf(),
        message: m,
    };
    let file =
        std::fs::File::open(path).map_err(|e| Error::io("cannot open recording", path, e))?;
    let mut out = RecordingContents::default();
    let scalar_id = rerun::Scalars::descriptor_scalars().component;
    let text_ids = [
        rerun::TextDocument::descriptor_text().component,
        rerun::TextLog::descriptor_text().component,
    ];
    let mut messages = DecoderApp::decode_lazy(std::io::BufReader::new(file));
    for msg in &mut messages {
        let msg = msg.map_err(|e| err(format!("cannot decode: {e}")))?;
        let LogMsg::ArrowMsg(store, arrow) = msg else {
            continue;
        };
        if !store.is_recording() {
            // The viewer layout (blueprint) is a store of its own, holding no data of the run.
            out.blueprint_chunks += 1;
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| err(format!("bad chunk: {e}")))?;
        let entity = chunk
            .entity_path()
            .to_string()
            .trim_start_matches('/')
            .to_string();
        *out.entity_rows.entry(entity.clone()).or_default() += chunk.num_rows();
        for text_id in text_ids {
            if let Some(t) = chunk.iter_slices::<String>(text_id).flatten().last() {
                out.texts.insert(entity.clone(), t.to_string());
            }
        }
        let Some(times) = chunk.timelines().get(&TIMELINE.into()) else {
            continue;
        };
        let values: Vec<f64> = chunk
            .iter_slices::<f64>(scalar_id)
            .map(|s| s.first().copied().unwrap_or(f64::NAN))
            .collect();
        if values.is_empty() {
            continue;
        }
        let series = out.scalars.entry(entity).or_default();
        series.extend(times.times_raw().iter().copied().zip(values));
    }
    // A finished .rrd ends with a footer holding its manifest; a truncated one does not.
    let complete = messages
        .rrd_manifests()
        .map(|m| !m.is_empty())
        .unwrap_or(false);
    if !complete {
        return Err(err("the file ends without rerun's end-of-stream footer: it is truncated, or its writer did not finish".into()));
    }
    for series in out.scalars.values_mut() {
        series.sort_by_key(|(t, _)| *t);
    }
    Ok(out)
}

impl RecordingContents {
    /// The state and input names recorded in `meta/layout`.
    pub fn layout(&self) -> Option<Layout> {
        toml::from_str(self.texts.get("meta/layout")?).ok()
    }

    /// The scalar series under `series/{plant}/{group}/`, by name.
    fn group(&self, plant: &str, group: &str) -> Vec<(String, Vec<f64>)> {
        let prefix = format!("series/{plant}/{group}/");
        self.scalars
            .iter()
            .filter_map(|(k, v)| {
                Some((
                    k.strip_prefix(&prefix)?.to_string(),
                    v.iter().map(|(_, x)| *x).collect(),
                ))
            })
            .collect()
    }

    /// The plants' traces rebuilt from the recorded series (states, applied inputs, commands), so
    /// that metrics can be recomputed from the recording alone.
    pub fn traces(&self) -> Vec<Trace> {
        let Some(layout) = self.layout() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for plant in [PlantKind::Physics, PlantKind::Analytic] {
            let name = plant.name();
            let series =
                |kind: &str, n: &str| self.scalars.get(&format!("series/{name}/{kind}/{n}"));
            let Some(first) = layout.states.first().and_then(|s| series("state", s)) else {
                continue;
            };
            let values = |kind: &str, names: &[String]| -> Vec<Vec<f64>> {
                names
                    .iter()
                    .map(|n| {
                        series(kind, n)
                            .map(|v| v.iter().map(|(_, x)| *x).collect())
                            .unwrap_or_default()
                    })
                    .collect()
            };
            out.push(Trace {
                plant,
                state_names: layout.states.clone(),
                input_names: layout.inputs.clone(),
                t_s: first.iter().map(|(t, _)| *t as f64 * 1e-9).collect(),
                states: values("state", &layout.states),
                commands: values("command", &layout.inputs),
                inputs: values("input", &layout.inputs),
                poses: Vec::new(),
                divergence: None,
                disturbance: self
                    .scalars
                    .get(&format!("series/{name}/disturbance"))
                    .map(|v| v.iter().map(|(_, x)| *x).collect())
                    .unwrap_or_default(),
                signals: self.group(name, "controller"),
                plant_signals: self.group(name, "plant"),
                sensor_signals: self.group(name, "sensors"),
                steps: first.len().saturating_sub(1),
            });
        }
        out
    }
}
