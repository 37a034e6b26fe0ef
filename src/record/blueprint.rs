//! The viewer layout (blueprint) every recording carries: the 3-D scene framed on the robot and a
//! legend text beside tabs of time-series panels — states, inputs, differences, controller,
//! sensors — each panel naming its entities explicitly (the stock viewer matches no `*` in the
//! middle of a path).
//!
//! Built from the series a run logged ([`Catalog`]), so that every series has its panel. The
//! layout is logged with rerun's low-level blueprint archetypes rather than
//! `rerun::blueprint::Blueprint`, whose views cannot carry the camera (`EyeControls3D`) or the
//! legend corner (`PlotLegend`) in rerun 0.36.

use std::collections::BTreeSet;

use rerun::external::re_log_types::{BlueprintActivationCommand, RecordingId};
use rerun::external::re_sdk_types::blueprint::{archetypes as bp, components as bpc};
use rerun::log::LogMsg;
use rerun::{AsComponents, RecordingStream};

use super::{Layout, LogResult};

/// The text panel's entity: which colour is which plant.
pub const LEGEND_ENTITY: &str = "meta/legend";

/// The tabs of time-series panels, in order (a tab without panels is left out).
pub const TABS: [&str; 5] = ["states", "inputs", "differences", "controller", "sensors"];

/// A container kind of the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Horizontal,
    Vertical,
    Tabs,
    Grid,
}

/// A view's class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    TimeSeries,
    Spatial3D,
    TextDocument,
}

/// A node of the layout: a container of nodes or a view.
pub enum Node {
    Container {
        kind: Kind,
        name: Option<String>,
        /// Column (horizontal) or row (vertical) shares, empty for equal ones.
        shares: Vec<f32>,
        children: Vec<Node>,
    },
    View(View),
}

/// A view: class, title, origin, entity queries and view properties (archetype name, data).
pub struct View {
    pub class: Class,
    pub name: String,
    pub origin: String,
    /// Explicit entity paths (`/series/physics/state/x`), or a whole subtree (`/world/**`).
    pub contents: Vec<String>,
    pub properties: Vec<(&'static str, Vec<rerun::SerializedComponentBatch>)>,
}

impl Node {
    fn container(kind: Kind, name: Option<&str>, shares: Vec<f32>, children: Vec<Node>) -> Self {
        Node::Container {
            kind,
            name: name.map(str::to_string),
            shares,
            children,
        }
    }
}

/// The camera of the 3-D view: where the eye is and what it looks at, m (world frame, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: [f64; 3],
    pub target: [f64; 3],
}

/// The vertical field of view the camera distance assumes, rad (the viewer's default is about
/// this; a wider view only adds margin).
const FOV_Y_RAD: f64 = 0.9;

impl Camera {
    /// A camera that sees the box `(min, max)` whole: from the side across the longer horizontal
    /// extent for an upright robot, from above for a flat one (a planar mechanism), looking at
    /// the box's centre from far enough for its bounding sphere to fit the view.
    pub fn framing(min: [f64; 3], max: [f64; 3]) -> Self {
        let c: [f64; 3] = std::array::from_fn(|i| 0.5 * (min[i] + max[i]));
        let e: [f64; 3] = std::array::from_fn(|i| (max[i] - min[i]).max(0.0));
        let radius = (0.5 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()).max(0.05);
        let dir: [f64; 3] = if e[2] < 0.4 * e[0].max(e[1]) {
            [0.0, -0.55, 1.0]
        } else if e[0] >= e[1] {
            [0.3, -1.0, 0.35]
        } else {
            [1.0, 0.3, 0.35]
        };
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let d = 1.15 * radius / (0.5 * FOV_Y_RAD).sin();
        Self {
            eye: std::array::from_fn(|i| c[i] + d * dir[i] / n),
            target: c,
        }
    }
}

/// What the layout is built from: the model's names and units, the series a run logged and the
/// camera.
pub struct Catalog<'a> {
    pub layout: &'a Layout,
    /// Entity paths of the logged scalar series (`series/physics/state/x`, no leading slash).
    pub series: &'a BTreeSet<String>,
    /// Whether the robot has shapes to draw (a model without a URDF has none: no 3-D view).
    pub scene: bool,
    pub camera: Option<Camera>,
    /// The physics' collision shapes, one subtree per link (`/world/physics/LINK/collision`):
    /// left out of the scene, shown in a view of their own.
    pub collisions: &'a [String],
}

impl Catalog<'_> {
    /// The logged series among `paths`, with a leading slash (entity-path queries).
    fn present(&self, paths: impl IntoIterator<Item = String>) -> Vec<String> {
        paths
            .into_iter()
            .filter(|p| self.series.contains(p))
            .map(|p| format!("/{p}"))
            .collect()
    }

    /// Both plants' series `series/{plant}/{rest}` that were logged.
    fn both(&self, rest: &str) -> Vec<String> {
        self.present(["physics", "analytic"].map(|p| format!("series/{p}/{rest}")))
    }

    /// The distinct names logged under `series/{plant}/{group}/` for either plant, sorted.
    fn names(&self, group: &str) -> Vec<String> {
        let mut out = BTreeSet::new();
        for plant in ["physics", "analytic"] {
            let prefix = format!("series/{plant}/{group}/");
            out.extend(
                self.series
                    .iter()
                    .filter_map(|p| p.strip_prefix(&prefix).map(str::to_string)),
            );
        }
        out.into_iter().collect()
    }
}

/// A panel title with its unit when the layout knows one (`theta (rad)`).
fn titled(name: &str, unit: Option<&str>) -> String {
    match unit.filter(|u| !u.is_empty()) {
        Some(u) => format!("{name} ({u})"),
        None => name.to_string(),
    }
}

/// A time-series panel, its legend in the top-right corner.
fn series_view(name: String, contents: Vec<String>) -> Node {
    let legend = bp::PlotLegend::new()
        .with_corner(bpc::Corner2D::RightTop)
        .with_visible(true);
    Node::View(View {
        class: Class::TimeSeries,
        name,
        origin: "/".into(),
        contents,
        properties: vec![("PlotLegend", legend.as_serialized_batches())],
    })
}

/// Whether a signal belongs in the disturbance panel: a controller's disturbance estimate
/// (`d_hat1`) or the plant's lumped disturbance (`d1`).
fn is_disturbance_signal(name: &str) -> bool {
    let lumped = name
        .strip_prefix('d')
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    name.starts_with("d_hat") || lumped
}

/// The panels of the inputs tab: one per input (applied and commanded, both plants), and the
/// disturbance with its estimates.
fn input_panels(c: &Catalog) -> Vec<Node> {
    let l = c.layout;
    let mut panels: Vec<Node> = l
        .inputs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let mut contents = c.both(&format!("input/{u}"));
            contents.extend(c.both(&format!("command/{u}")));
            let title = titled(u, l.input_units.get(i).map(String::as_str));
            series_view(format!("{title}: applied, command"), contents)
        })
        .collect();
    let mut disturbance = c.both("disturbance");
    for group in ["plant", "controller"] {
        for n in c.names(group) {
            if is_disturbance_signal(&n) {
                disturbance.extend(c.both(&format!("{group}/{n}")));
            }
        }
    }
    if !disturbance.is_empty() {
        panels.push(series_view("disturbance and estimate".into(), disturbance));
    }
    panels
}

/// The panels of the controller tab (one per signal; a reference `y_d` beside the plant's
/// output `y`) and of the sensors tab (sensor readings, the plant's other measurements).
fn signal_panels(c: &Catalog) -> (Vec<Node>, Vec<Node>) {
    let plant_names = c.names("plant");
    let mut beside_reference = BTreeSet::new();
    let mut controller = Vec::new();
    for n in c.names("controller") {
        if is_disturbance_signal(&n) {
            continue;
        }
        let mut contents = c.both(&format!("controller/{n}"));
        let mut title = n.clone();
        if let Some(output) = n
            .strip_suffix("_d")
            .filter(|o| plant_names.iter().any(|p| p == o))
        {
            contents.extend(c.both(&format!("plant/{output}")));
            beside_reference.insert(output.to_string());
            title = format!("{output} and its reference {n}");
        }
        controller.push(series_view(title, contents));
    }
    let mut sensors: Vec<Node> = c
        .names("sensors")
        .into_iter()
        .map(|n| series_view(n.clone(), c.both(&format!("sensors/{n}"))))
        .collect();
    for n in plant_names {
        if !is_disturbance_signal(&n) && !beside_reference.contains(&n) {
            sensors.push(series_view(n.clone(), c.both(&format!("plant/{n}"))));
        }
    }
    (controller, sensors)
}

/// The panels of each tab ([`TABS`] order): a state's panel overlays both plants and any sensor
/// estimate of it; a difference has a panel of its own, scaled to itself.
fn tab_panels(c: &Catalog) -> [Vec<Node>; 5] {
    let l = c.layout;
    let mut states = Vec::new();
    let mut diffs = Vec::new();
    for (i, s) in l.states.iter().enumerate() {
        let unit = l.state_units.get(i).map(String::as_str);
        let mut contents = c.both(&format!("state/{s}"));
        contents.extend(c.both(&format!("sensors/{s}_estimate")));
        states.push(series_view(titled(s, unit), contents));
        let diff = c.present([format!("series/diff/state/{s}")]);
        if !diff.is_empty() {
            diffs.push(series_view(titled(&format!("Δ {s}"), unit), diff));
        }
    }
    let (controller, sensors) = signal_panels(c);
    [states, input_panels(c), diffs, controller, sensors]
}

/// The whole layout: the scene and the legend text on the left, the tabs on the right.
pub fn layout(c: &Catalog) -> Node {
    let tabs: Vec<Node> = TABS
        .iter()
        .zip(tab_panels(c))
        .filter(|(_, panels)| !panels.is_empty())
        .map(|(name, panels)| Node::container(Kind::Grid, Some(name), Vec::new(), panels))
        .collect();
    let mut properties = Vec::new();
    if let Some(cam) = c.camera {
        let f = |v: [f64; 3]| v.map(|x| x as f32);
        let eye = bp::EyeControls3D::new()
            .with_kind(bpc::Eye3DKind::Orbital)
            .with_position(f(cam.eye))
            .with_look_target(f(cam.target))
            .with_eye_up([0.0, 0.0, 1.0]);
        properties.push(("EyeControls3D", eye.as_serialized_batches()));
    }
    let legend = Node::View(View {
        class: Class::TextDocument,
        name: "legend".into(),
        origin: "/".into(),
        contents: vec![format!("/{LEGEND_ENTITY}")],
        properties: Vec::new(),
    });
    let right = Node::container(Kind::Tabs, None, Vec::new(), tabs);
    if !c.scene {
        // No robot to draw: the legend above the tabs.
        return Node::container(Kind::Vertical, None, vec![1.0, 9.0], vec![legend, right]);
    }
    let mut contents = vec!["/world/**".to_string()];
    contents.extend(c.collisions.iter().map(|p| format!("- {p}/**")));
    let scene = Node::View(View {
        class: Class::Spatial3D,
        name: "scene: physics solid, analytic wireframe".into(),
        origin: "/world".into(),
        contents,
        properties: properties.clone(),
    });
    let scene = if c.collisions.is_empty() {
        scene
    } else {
        // The shapes the physics collides, in a tab beside the scene: the robot as rapier sees it.
        let mut shapes: Vec<String> = c.collisions.iter().map(|p| format!("{p}/**")).collect();
        shapes.push("/world/boxes/**".into());
        let collision = Node::View(View {
            class: Class::Spatial3D,
            name: "collision shapes (physics)".into(),
            origin: "/world".into(),
            contents: shapes,
            properties,
        });
        Node::container(Kind::Tabs, None, Vec::new(), vec![scene, collision])
    };
    let left = Node::container(Kind::Vertical, None, vec![5.0, 1.0], vec![scene, legend]);
    Node::container(Kind::Horizontal, None, vec![2.0, 3.0], vec![left, right])
}

/// The markdown of the legend panel.
pub fn legend_text() -> String {
    let hex = |c: [u8; 3]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    use super::colors::*;
    format!(
        "**physics** (rapier3d) — blue {}, solid bodies · **analytic** model — orange {}, wireframe \
         ghost · commands in the lighter shade of their plant · **estimate** (sensors) green {} · \
         **physics − analytic** purple {} · white radial lines mark rotating discs",
        hex(PHYSICS_RGB),
        hex(ANALYTIC_RGB),
        hex(ESTIMATE_RGB),
        hex(DIFF_RGB)
    )
}

/// Ids of the layout's containers and views: fixed ones, so that a layout sent again (at the
/// end of a run, with every series seen) replaces the first one panel for panel.
struct Ids(u64);

impl Ids {
    fn next(&mut self) -> ([u8; 16], String) {
        self.0 += 1;
        let mut b = [0u8; 16];
        b[..8].copy_from_slice(&0x1005_5100_0000_4000_u64.to_be_bytes());
        b[8..].copy_from_slice(&(0x8000_0000_0000_0000_u64 | self.0).to_be_bytes());
        let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
        let s = format!(
            "{}-{}-{}-{}-{}",
            &h[..8],
            &h[8..12],
            &h[12..16],
            &h[16..20],
            &h[20..]
        );
        (b, s)
    }
}

/// Logs `node` (children first) to the blueprint stream; returns its blueprint path and id.
fn log_node(bp_rec: &RecordingStream, node: &Node, ids: &mut Ids) -> LogResult<(String, [u8; 16])> {
    let (bytes, id) = ids.next();
    match node {
        Node::View(v) => {
            let path = format!("view/{id}");
            let class = match v.class {
                Class::TimeSeries => "TimeSeries",
                Class::Spatial3D => "3D",
                Class::TextDocument => "TextDocument",
            };
            let queries = v
                .contents
                .iter()
                .map(|q| bpc::QueryExpression(q.clone().into()));
            bp_rec.log(
                format!("{path}/ViewContents"),
                &bp::ViewContents::new(queries),
            )?;
            let arch = bp::ViewBlueprint::new(bpc::ViewClass(class.into()))
                .with_display_name(rerun::components::Name(v.name.clone().into()))
                .with_space_origin(v.origin.clone());
            bp_rec.log(path.as_str(), &arch)?;
            for (name, batches) in &v.properties {
                bp_rec.log_serialized_batches(
                    format!("{path}/{name}"),
                    false,
                    batches.iter().cloned(),
                )?;
            }
            Ok((path, bytes))
        }
        Node::Container {
            kind,
            name,
            shares,
            children,
        } => {
            let path = format!("container/{id}");
            let mut child_paths = Vec::new();
            for child in children {
                child_paths.push(log_node(bp_rec, child, ids)?.0);
            }
            let k = match kind {
                Kind::Horizontal => bpc::ContainerKind::Horizontal,
                Kind::Vertical => bpc::ContainerKind::Vertical,
                Kind::Tabs => bpc::ContainerKind::Tabs,
                Kind::Grid => bpc::ContainerKind::Grid,
            };
            let mut arch = bp::ContainerBlueprint::new(k).with_contents(
                child_paths
                    .iter()
                    .map(|p| bpc::IncludedContent(p.clone().into())),
            );
            if let Some(n) = name {
                arch = arch.with_display_name(rerun::components::Name(n.clone().into()));
            }
            if !shares.is_empty() {
                let share = |x: &f32| rerun::datatypes::Float32(*x);
                arch = match kind {
                    Kind::Vertical => {
                        arch.with_row_shares(shares.iter().map(|x| bpc::RowShare(share(x))))
                    }
                    _ => arch.with_col_shares(shares.iter().map(|x| bpc::ColumnShare(share(x)))),
                };
            }
            bp_rec.log(path.as_str(), &arch)?;
            Ok((path, bytes))
        }
    }
}

/// Sends the layout `root` to `rec` as its active and default blueprint (a later one replaces
/// it: the last blueprint activated is the one the viewer shows).
pub fn send(rec: &RecordingStream, root: &Node) -> LogResult {
    let app = rec
        .store_info()
        .map(|i| i.application_id().clone())
        .unwrap_or_else(|| rerun::ApplicationId::from("loopsim"));
    let (bp_rec, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(RecordingId::random())
        .blueprint()
        .memory()?;
    // The viewer reads blueprints on this timeline.
    bp_rec.set_time_sequence("blueprint", 0);
    let mut ids = Ids(0);
    let (_, root_bytes) = log_node(&bp_rec, root, &mut ids)?;
    let viewport = bp::ViewportBlueprint::new()
        .with_root_container(bpc::RootContainer(root_bytes.into()))
        .with_auto_layout(false)
        .with_auto_views(false);
    bp_rec.log("viewport", &viewport)?;
    // The side panels and the time panel start collapsed (a click opens them), leaving the
    // window to the layout; the time panel shows the simulation's timeline.
    let collapsed = bpc::PanelState::Collapsed;
    for panel in ["blueprint_panel", "selection_panel"] {
        bp_rec.log(panel, &bp::PanelBlueprint::new().with_state(collapsed))?;
    }
    bp_rec.log(
        "time_panel",
        &bp::TimePanelBlueprint::new()
            .with_state(collapsed)
            .with_timeline(super::TIMELINE),
    )?;
    let msgs = storage.take();
    let Some(blueprint_id) = msgs.iter().find_map(|m| match m {
        LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
        _ => None,
    }) else {
        return Err("the blueprint stream produced no store info".into());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// Where the camera puts `p` on its image: (x, y) in [−1, 1]² when inside a square view of
    /// vertical and horizontal field [`FOV_Y_RAD`] (the narrowest the viewer's panel gives), and
    /// its depth along the view direction (m); z is up.
    fn project(cam: &Camera, p: Vector3<f64>) -> (f64, f64, f64) {
        let (eye, target) = (Vector3::from(cam.eye), Vector3::from(cam.target));
        let f = (target - eye).normalize();
        let r = f.cross(&Vector3::z()).normalize();
        let u = r.cross(&f);
        let d = p - eye;
        let depth = d.dot(&f);
        let scale = depth * (0.5 * FOV_Y_RAD).tan();
        (d.dot(&r) / scale, d.dot(&u) / scale, depth)
    }

    /// Boxes of the shapes the bundled and published robots sweep (a flat planar mechanism, an
    /// upright arm, a long low cart track, a tall thin mast, a tiny gripper, a wide floor run): the
    /// camera sees every corner in front of it and inside the view, and the box is not lost in
    /// it (it spans at least 40 % of the view across its larger image extent; measured 64–82 %).
    #[test]
    fn the_camera_sees_the_whole_box_and_fills_the_view_with_it() {
        let boxes: [([f64; 3], [f64; 3]); 8] = [
            ([-0.3, -0.3, -0.01], [0.3, 0.3, 0.01]),  // the 3-RRR, flat
            ([-0.5, -0.5, 0.0], [0.5, 0.5, 1.2]),     // an arm
            ([-2.0, -0.1, 0.0], [2.0, 0.1, 0.6]),     // a cart on its track
            ([-0.05, -0.05, 0.0], [0.05, 0.05, 2.0]), // a mast
            ([0.0, 0.0, 0.0], [0.06, 0.08, 0.04]),    // a gripper
            ([0.0, 0.0, 0.0], [0.02, 0.03, 0.01]),    // a fingertip: framed as 5 cm of radius
            ([-3.0, -0.4, 0.0], [3.0, 0.4, 0.5]),     // a floating base's run
            ([-0.2, -1.5, 0.0], [0.2, 1.5, 0.8]),     // along y
        ];
        for (lo, hi) in boxes {
            let cam = Camera::framing(lo, hi);
            let (mut min, mut max) = ([f64::MAX; 2], [f64::MIN; 2]);
            for k in 0..8 {
                let p = Vector3::from_fn(|i, _| if k >> i & 1 == 0 { lo[i] } else { hi[i] });
                let (x, y, depth) = project(&cam, p);
                assert!(depth > 0.0, "{lo:?}–{hi:?}: corner {p} behind the eye");
                assert!(
                    x.abs() <= 1.0 && y.abs() <= 1.0,
                    "{lo:?}–{hi:?}: corner {p} outside the view at ({x:.2}, {y:.2})"
                );
                for (i, v) in [x, y].into_iter().enumerate() {
                    min[i] = min[i].min(v);
                    max[i] = max[i].max(v);
                }
            }
            let span = (max[0] - min[0]).max(max[1] - min[1]) / 2.0;
            eprintln!("{lo:?}–{hi:?}: spans {:.0} % of the view", 100.0 * span);
            // Below 5 cm of radius the framing keeps its distance (the eye 0.13 m away): the
            // fingertip fills less.
            let floor = if hi[0] - lo[0] < 0.05 { 0.2 } else { 0.4 };
            assert!(
                span >= floor,
                "{lo:?}–{hi:?}: the box spans only {span:.2} of the view"
            );
        }
    }
}
