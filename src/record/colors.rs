//! The plant palette: one colour per plant, the same in the 3-D scene and in every plot, and the
//! style (colour and legend name) of each kind of series.

use crate::plant::PlantKind;

/// RGB of the physics plant (rapier3d): blue, drawn solid.
pub const PHYSICS_RGB: [u8; 3] = [40, 110, 230];
/// RGB of the analytic model: orange, drawn as a wireframe ghost.
pub const ANALYTIC_RGB: [u8; 3] = [245, 140, 20];
/// RGB of the physics plant's sensor estimate of a state (the tilt estimate of `[sensors]`):
/// green.
pub const ESTIMATE_RGB: [u8; 3] = [40, 180, 80];
/// RGB of the analytic plant's sensor estimate: teal.
pub const ESTIMATE_ANALYTIC_RGB: [u8; 3] = [20, 150, 160];
/// RGB of the physics − analytic differences: purple.
pub const DIFF_RGB: [u8; 3] = [170, 60, 200];
/// RGB of the markers drawn on rotating discs, so that their rotation shows: white.
pub const MARKER_RGB: [u8; 3] = [250, 250, 250];
/// RGB of a desired (reference) path: grey-green.
pub const DESIRED_RGB: [u8; 3] = [120, 160, 90];

/// A plant's colour as an opaque rerun colour.
pub fn plant(kind: PlantKind) -> rerun::Color {
    rgb(plant_rgb(kind))
}

/// A plant's RGB.
pub fn plant_rgb(kind: PlantKind) -> [u8; 3] {
    match kind {
        PlantKind::Physics => PHYSICS_RGB,
        PlantKind::Analytic => ANALYTIC_RGB,
    }
}

/// An opaque rerun colour.
pub fn rgb(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

/// A colour halfway to white: commands beside the applied inputs in the plant's colour.
fn lighter(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| v + (255 - v) / 2)
}

/// How a series is drawn in the plots: colour, legend name and line width (ui points).
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesStyle {
    pub rgb: [u8; 3],
    pub name: String,
    pub width: f32,
}

/// The style of the series at `path` (`series/{plant}/{group}/{name}` or `series/diff/…`):
/// the plant's colour named after the plant, commands lighter, estimates green, differences
/// purple. `None` for a path outside `series/`.
pub fn series_style(path: &str) -> Option<SeriesStyle> {
    let rest = path.trim_start_matches('/').strip_prefix("series/")?;
    let (owner, tail) = rest.split_once('/').unwrap_or((rest, ""));
    let style = |rgb, name: &str, width| SeriesStyle {
        rgb,
        name: name.to_string(),
        width,
    };
    if owner == "diff" {
        return Some(style(DIFF_RGB, "physics − analytic", 1.5));
    }
    let kind = [PlantKind::Physics, PlantKind::Analytic]
        .into_iter()
        .find(|k| k.name() == owner)?;
    let c = plant_rgb(kind);
    let plant = kind.name();
    Some(if tail.starts_with("command/") {
        style(lighter(c), &format!("{plant} command"), 1.0)
    } else if tail.starts_with("sensors/") && tail.ends_with("_estimate") {
        let rgb = match kind {
            PlantKind::Physics => ESTIMATE_RGB,
            PlantKind::Analytic => ESTIMATE_ANALYTIC_RGB,
        };
        style(rgb, &format!("estimate ({plant})"), 1.5)
    } else {
        style(c, plant, 1.5)
    })
}
