//! Reading `.rrd` files back: entities, their row counts, and scalar series on `sim_time`.

use std::collections::BTreeMap;
use std::path::Path;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

use super::TIMELINE;
use crate::error::{Error, Result};

/// What a recording holds, as loopsim reads it back.
#[derive(Clone, Debug, Default)]
pub struct RecordingContents {
    /// Rows per entity path (static rows included).
    pub entity_rows: BTreeMap<String, usize>,
    /// Scalar series by entity path: (time in ns on `sim_time`, value), in time order.
    pub scalars: BTreeMap<String, Vec<(i64, f64)>>,
    /// Text documents by entity path (for example `meta/scenario`).
    pub texts: BTreeMap<String, String>,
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
    let text_id = rerun::TextDocument::descriptor_text().component;
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let msg = msg.map_err(|e| err(format!("cannot decode: {e}")))?;
        let LogMsg::ArrowMsg(_, arrow) = msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| err(format!("bad chunk: {e}")))?;
        let entity = chunk
            .entity_path()
            .to_string()
            .trim_start_matches('/')
            .to_string();
        *out.entity_rows.entry(entity.clone()).or_default() += chunk.num_rows();
        if let Some(texts) = chunk.iter_slices::<String>(text_id).next() {
            if let Some(t) = texts.first() {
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
    for series in out.scalars.values_mut() {
        series.sort_by_key(|(t, _)| *t);
    }
    Ok(out)
}
