//! rerun recordings (`.rrd`): the 3-D scene from the URDF geometry and every state, input and
//! physics-minus-model difference as time series on the `sim_time` timeline.
//!
//! Entity paths (one convention for every robot):
//! - `world/{plant}/{link}`: the link's pose; its shapes under `world/{plant}/{link}/visual_{i}`
//! - `series/{plant}/state/{name}`, `series/{plant}/input/{name}`, `series/{plant}/command/{name}`
//! - `series/{plant}/controller/{name}`: controller signals (PDC rule weights h1, h2, …)
//! - `series/{plant}/plant/{name}`: the plant's own measurements (contact slip)
//! - `series/{plant}/sensors/{name}`: sensor readings and the tilt estimate (`[sensors]`)
//! - `series/{plant}/disturbance`: the disturbance force or torque, when the scenario has one
//! - `series/diff/state/{name}`: physics − analytic
//! - `meta/scenario` (the scenario text), `meta/loopsim` (version), `meta/layout` (state and input
//!   names and units in model order, TOML), `meta/legend` (which colour is which plant),
//!   `events` (divergences)
//!
//! Every series carries its colour and legend name (`SeriesLines`, static): the plant's colour
//! ([`colors`]), the same as its bodies in the 3-D scene. The viewer layout ([`blueprint`]) is
//! sent when the run begins and again, complete, when it ends.

pub mod blueprint;
pub mod colors;
pub mod read;
pub mod scene;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder, TimeColumn};

use crate::error::{Error, Result};
use crate::metrics::state_difference;
use crate::plant::PlantKind;
use crate::robot::RobotDescription;
use crate::sim::Trace;

pub use scene::PathTracker;

/// The model's state and input names in order, with their SI units, stored in `meta/layout`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    /// The unit of each state (`rad`, `m/s`; empty when unknown; absent in older recordings).
    #[serde(default)]
    pub state_units: Vec<String>,
    /// The unit of each input (`N`, `N·m`, `V`).
    #[serde(default)]
    pub input_units: Vec<String>,
}

impl Layout {
    /// The names and units of a model's layout.
    pub fn of(model: &crate::models::Layout) -> Self {
        Self {
            states: model.state_names(),
            inputs: model.input_names(),
            state_units: model.states.iter().map(|s| s.unit.to_string()).collect(),
            input_units: model.inputs.iter().map(|u| u.unit.to_string()).collect(),
        }
    }
}

/// The timeline every series is logged on.
pub const TIMELINE: &str = "sim_time";

fn rec_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Recording {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Where a run's recording goes: a `.rrd` file, a live viewer, or both. Sinks are opened
/// before the run, so that a bad path or URL fails before any simulation.
#[derive(Default)]
pub struct Recorder {
    file: Option<(RecordingStream, PathBuf)>,
    viewer: Option<(RecordingStream, String)>,
    /// The first logging failure of each sink (reported when the run ends).
    file_failure: Option<String>,
    viewer_failure: Option<String>,
    /// Chunks logged so far.
    chunks: usize,
    /// The layout given to [`Self::begin`] (names and units for the blueprint).
    layout: Option<Layout>,
    /// Entity paths of every scalar series logged so far.
    series: BTreeSet<String>,
    /// The box the robot swept so far (for the camera).
    swept: Option<scene::SweptBox>,
    /// Whether the robot has shapes to draw.
    scene: bool,
    /// The world's fixed boxes, drawn with the shapes ([`Self::set_world_boxes`]).
    boxes: Vec<crate::plant::physics::WorldBox>,
    /// What the physics makes of collision meshes ([`Self::set_mesh_collision`]).
    mesh_collision: crate::plant::physics::MeshCollision,
    /// The logged collision shapes' subtrees, one per link.
    collisions: Vec<String>,
    /// Where the scenario was read from, absolute ([`Self::set_scenario_path`]).
    scenario_path: Option<PathBuf>,
    /// The plants whose contact forces have been drawn (a later chunk without any clears them).
    touched: BTreeSet<PlantKind>,
    /// The drawn length of a contact force, m per N ([`scene::arrow_m_per_n`]).
    arrow_m_per_n: f32,
}

/// Whether any URDF link has a visual (a model without a URDF has an empty robot).
fn has_shapes(robot: &RobotDescription) -> bool {
    robot.urdf.links.iter().any(|l| !l.visual.is_empty())
}

/// Chunks logged between two waits for the sinks (8 × 4096 samples: a few MB of recording).
const CHUNKS_PER_FLUSH: usize = 8;

/// How long to wait for a live viewer to take the data before warning that it may be missing.
const VIEWER_FLUSH: std::time::Duration = std::time::Duration::from_secs(3);

fn builder(app: &str) -> RecordingStreamBuilder {
    RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(format!(
        "loopsim/{app}"
    )))
}

impl Recorder {
    /// Creates (truncates) the recording file at `path`.
    pub fn create(path: &Path, app: &str) -> Result<Self> {
        let mut r = Self::default();
        r.add_file(path, app)?;
        Ok(r)
    }

    /// Also save to `path`.
    pub fn add_file(&mut self, path: &Path, app: &str) -> Result<()> {
        let rec = builder(app).save(path).map_err(|e| Error::Io {
            action: "cannot create recording",
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
            help: Some(
                "check that the directory exists and is writable, or pass --out elsewhere".into(),
            ),
        })?;
        self.file = Some((rec, path.to_path_buf()));
        Ok(())
    }

    /// Also stream to a running rerun viewer at `url` (its gRPC proxy address).
    pub fn add_viewer(&mut self, url: &str, app: &str) -> Result<()> {
        let rec = builder(app)
            .connect_grpc_opts(url)
            .map_err(|e| Error::Input {
                location: crate::error::Location::file(Path::new(url)),
                message: format!("cannot stream to `{url}`: {e}"),
                help: Some(format!(
                    "give the viewer's proxy URL, e.g. {DEFAULT_VIEWER_URL}"
                )),
            })?;
        if let Err(why) = probe_viewer(url) {
            self.viewer_failure = Some(why);
        }
        self.viewer = Some((rec, url.to_string()));
        Ok(())
    }

    /// Whether any sink is open (a run without one records nothing and computes no poses).
    pub fn is_active(&self) -> bool {
        self.file.is_some() || self.viewer.is_some()
    }

    /// The open sinks (a viewer that failed takes nothing more: rerun would buffer it all).
    fn streams(&self) -> impl Iterator<Item = &RecordingStream> {
        let viewer = self.viewer.iter().filter(|_| self.viewer_failure.is_none());
        self.file
            .iter()
            .map(|(r, _)| r)
            .chain(viewer.map(|(r, _)| r))
    }

    /// Runs one logging step on every sink, keeping its first failure for [`Self::finish`].
    fn each(&mut self, mut step: impl FnMut(&RecordingStream) -> LogResult) {
        let mut failures = Vec::new();
        for (i, rec) in self.streams().enumerate() {
            if let Err(e) = step(rec) {
                failures.push((i, e.to_string()));
            }
        }
        for (i, e) in failures {
            let slot = if i == 0 && self.file.is_some() {
                &mut self.file_failure
            } else {
                &mut self.viewer_failure
            };
            slot.get_or_insert(e);
        }
    }

    /// The world's fixed boxes (`[[world.boxes]]`), drawn by [`Self::begin`].
    pub fn set_world_boxes(&mut self, boxes: &[crate::plant::physics::WorldBox]) {
        self.boxes = boxes.to_vec();
    }

    /// The scenario's file, recorded (absolute) at `meta/scenario_path` so that `loopsim report`
    /// finds its robot from any folder.
    pub fn set_scenario_path(&mut self, path: &Path) {
        self.scenario_path = std::fs::canonicalize(path).ok();
    }

    /// What the physics makes of collision meshes (`[physics] mesh_collision`): the collision
    /// shapes [`Self::begin`] draws.
    pub fn set_mesh_collision(&mut self, how: crate::plant::physics::MeshCollision) {
        self.mesh_collision = how;
    }

    /// Logs what precedes the samples: the scenario text, the version, the layout, the legend, a
    /// first blueprint (states, inputs and differences), the view coordinates and each plant's
    /// shapes.
    pub fn begin(
        &mut self,
        scenario_text: &str,
        robot: &RobotDescription,
        layout: &Layout,
        plants: &[PlantKind],
    ) {
        let mut expected = BTreeSet::new();
        for plant in plants {
            let p = plant.name();
            for s in &layout.states {
                expected.insert(format!("series/{p}/state/{s}"));
                if plants.len() == 2 {
                    expected.insert(format!("series/diff/state/{s}"));
                }
            }
            for u in &layout.inputs {
                expected.insert(format!("series/{p}/input/{u}"));
                expected.insert(format!("series/{p}/command/{u}"));
            }
        }
        let boxes = std::mem::take(&mut self.boxes);
        let (how, physics) = (self.mesh_collision, plants.contains(&PlantKind::Physics));
        let mut collisions = Vec::new();
        let scenario_path = self.scenario_path.clone();
        self.each(|rec| {
            log_header(rec, scenario_text, layout, robot, plants)?;
            if let Some(p) = &scenario_path {
                rec.log_static(
                    "meta/scenario_path",
                    &rerun::TextDocument::new(p.display().to_string()),
                )?;
            }
            scene::log_world_boxes(rec, &boxes)?;
            if physics && has_shapes(robot) {
                collisions = scene::log_collision_shapes(rec, robot, how)?;
            }
            let first = blueprint::layout(&blueprint::Catalog {
                layout,
                series: &expected,
                scene: has_shapes(robot),
                camera: None,
                collisions: &collisions,
            });
            blueprint::send(rec, &first)
        });
        self.boxes = boxes;
        self.collisions = collisions;
        let fixed: Vec<&str> = robot
            .urdf
            .links
            .iter()
            .filter(|l| !robot.urdf.joints.iter().any(|j| j.child.link == l.name))
            .map(|l| l.name.as_str())
            .collect();
        self.swept = Some(scene::SweptBox::new(scene::link_boxes(robot), &fixed));
        self.layout = Some(layout.clone());
        self.scene = has_shapes(robot);
        self.arrow_m_per_n = scene::arrow_m_per_n(robot);
    }

    /// The paths of `paths` not logged before (now remembered as logged).
    fn new_series(&mut self, paths: Vec<String>) -> Vec<String> {
        paths
            .into_iter()
            .filter(|p| self.series.insert(p.clone()))
            .collect()
    }

    /// Logs one chunk of one plant's samples (poses and series; the colour and name of a series
    /// the first time it appears). Every [`CHUNKS_PER_FLUSH`] chunks it waits until the sinks
    /// have written what they were given, so that a run faster than rerun's encoder does not
    /// pile the recording up in memory.
    pub fn chunk(&mut self, chunk: &Trace) {
        let new = self.new_series(series_paths(chunk));
        if let Some(b) = &mut self.swept {
            b.feed(chunk);
        }
        let (clear, arrow) = (self.touched.contains(&chunk.plant), self.arrow_m_per_n);
        if chunk.contacts.iter().any(|c| !c.is_empty()) {
            self.touched.insert(chunk.plant);
        }
        self.each(|rec| {
            log_styles(rec, &new)?;
            scene::log_link_poses(rec, chunk)?;
            scene::log_contacts(rec, chunk, arrow, clear)?;
            log_series(rec, chunk)
        });
        self.chunks += 1;
        if self.chunks.is_multiple_of(CHUNKS_PER_FLUSH) {
            self.catch_up();
        }
    }

    /// Waits for the sinks to take what was logged: the file as long as it takes, a viewer
    /// at most [`VIEWER_FLUSH`] (one that cannot keep up is dropped, with a warning at the end).
    fn catch_up(&mut self) {
        if let Some((rec, _)) = &self.file {
            if let Err(e) = rec.flush_blocking() {
                self.file_failure.get_or_insert(e.to_string());
            }
        }
        if let (Some((rec, _)), None) = (&self.viewer, &self.viewer_failure) {
            if let Err(e) = flush_within(rec, VIEWER_FLUSH) {
                self.viewer_failure = Some(format!("it did not keep up with the run: {e}"));
            }
        }
    }

    /// Logs the physics − analytic differences of two chunks that share their samples.
    pub fn diff_chunk(&mut self, physics: &Trace, analytic: &Trace) {
        let paths = physics
            .state_names
            .iter()
            .map(|n| format!("series/diff/state/{n}"))
            .collect();
        let new = self.new_series(paths);
        self.each(|rec| {
            log_styles(rec, &new)?;
            log_diff(rec, physics, analytic)
        });
    }

    /// Logs what a run leaves at its end: the planar paths, the divergences, and the final
    /// blueprint (a panel for every series logged, the camera on the box the robot swept).
    pub fn end(&mut self, paths: &[PathTracker], summaries: &[crate::metrics::PlantSummary]) {
        let camera = self
            .swept
            .as_ref()
            .and_then(scene::SweptBox::bounds)
            .map(|(lo, hi)| blueprint::Camera::framing(lo, hi));
        let root = self.layout.as_ref().map(|layout| {
            blueprint::layout(&blueprint::Catalog {
                layout,
                series: &self.series,
                scene: self.scene,
                camera,
                collisions: &self.collisions,
            })
        });
        self.each(|rec| {
            for p in paths {
                p.log(rec)?;
            }
            for s in summaries {
                log_divergence(rec, s)?;
            }
            match &root {
                Some(r) => blueprint::send(rec, r),
                None => Ok(()),
            }
        });
    }

    /// The entity paths of the scalar series logged so far.
    pub fn series(&self) -> &BTreeSet<String> {
        &self.series
    }

    /// Flushes every sink. Returns warnings (a viewer that did not take the data in time) and
    /// whether a viewer took the stream; a failing file is an error.
    pub fn finish(self) -> Result<(Vec<String>, bool)> {
        let mut streamed = false;
        let mut warnings = Vec::new();
        if let Some((rec, path)) = &self.file {
            if let Some(e) = &self.file_failure {
                return Err(rec_err(path, e));
            }
            rec.flush_blocking().map_err(|e| rec_err(path, e))?;
        }
        if let Some((rec, url)) = self.viewer {
            let sent = match self.viewer_failure {
                Some(e) => Err(e),
                None => flush_within(&rec, VIEWER_FLUSH),
            };
            if let Err(e) = sent {
                warnings.push(format!(
                    "no rerun viewer took the stream at {url} ({e}); start one with `rerun` (pip install rerun-sdk==0.36.3) and run again"
                ));
                // Dropping the stream would wait for the viewer again: leave it to the exit.
                std::mem::forget(rec);
            } else {
                streamed = true;
            }
        }
        Ok((warnings, streamed))
    }
}

/// Whether something listens at the viewer URL's host and port (`rerun+http://HOST:PORT/…`),
/// so that a run does not buffer its whole recording for a viewer that is not there. A URL
/// whose address cannot be read is left to rerun.
fn probe_viewer(url: &str) -> std::result::Result<(), String> {
    use std::net::{TcpStream, ToSocketAddrs};
    let Some(authority) = url
        .split_once("://")
        .and_then(|(_, rest)| rest.split('/').next())
    else {
        return Ok(());
    };
    let Ok(mut addrs) = authority.to_socket_addrs() else {
        return Ok(());
    };
    let timeout = std::time::Duration::from_secs(1);
    if addrs.any(|a| TcpStream::connect_timeout(&a, timeout).is_ok()) {
        Ok(())
    } else {
        Err(format!("nothing listens at {authority}"))
    }
}

/// Flushes a viewer stream, giving up after `timeout` (rerun's own flush can block on a full
/// gRPC buffer when the viewer went away).
fn flush_within(
    rec: &RecordingStream,
    timeout: std::time::Duration,
) -> std::result::Result<(), String> {
    let (tx, rx) = std::sync::mpsc::channel();
    let stream = rec.clone();
    std::thread::spawn(move || {
        let _ = tx.send(
            stream
                .flush_with_timeout(timeout)
                .map_err(|e| e.to_string()),
        );
    });
    match rx.recv_timeout(timeout + std::time::Duration::from_secs(1)) {
        Ok(result) => result,
        Err(_) => Err(format!("it took nothing within {} s", timeout.as_secs())),
    }
}

/// The stock viewer's default gRPC proxy address.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// What the logging steps return.
type LogResult<T = ()> = std::result::Result<T, Box<dyn std::error::Error>>;

/// The entity paths of a trace's scalar series ([`log_series`] logs them).
fn series_paths(trace: &Trace) -> Vec<String> {
    let plant = trace.plant.name();
    let mut out: Vec<String> = trace
        .state_names
        .iter()
        .map(|n| format!("series/{plant}/state/{n}"))
        .collect();
    for n in &trace.input_names {
        out.push(format!("series/{plant}/input/{n}"));
        out.push(format!("series/{plant}/command/{n}"));
    }
    if !trace.disturbance.is_empty() {
        out.push(format!("series/{plant}/disturbance"));
    }
    for (group, columns) in [
        ("controller", &trace.signals),
        ("plant", &trace.plant_signals),
        ("sensors", &trace.sensor_signals),
    ] {
        out.extend(
            columns
                .iter()
                .map(|(n, _)| format!("series/{plant}/{group}/{n}")),
        );
    }
    out
}

/// The colour, legend name and width of each series at `paths`, static.
fn log_styles(rec: &RecordingStream, paths: &[String]) -> LogResult {
    for p in paths {
        if let Some(style) = colors::series_style(p) {
            rec.log_static(
                p.as_str(),
                &rerun::SeriesLines::new()
                    .with_colors([colors::rgb(style.rgb)])
                    .with_names([style.name])
                    .with_widths([style.width]),
            )?;
        }
    }
    Ok(())
}

/// A trace's time series: states, applied inputs and commands, the disturbance, and the
/// controller's, plant's and sensors' signals.
fn log_series(rec: &RecordingStream, trace: &Trace) -> LogResult {
    let plant = trace.plant.name();
    let times = || {
        [TimeColumn::new_duration_secs(
            TIMELINE,
            trace.t_s.iter().copied(),
        )]
    };
    for (name, values) in trace.state_names.iter().zip(&trace.states) {
        rec.send_columns(
            format!("series/{plant}/state/{name}"),
            times(),
            rerun::Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
        )?;
    }
    for ((name, applied), cmd) in trace
        .input_names
        .iter()
        .zip(&trace.inputs)
        .zip(&trace.commands)
    {
        rec.send_columns(
            format!("series/{plant}/input/{name}"),
            times(),
            rerun::Scalars::new(applied.iter().copied()).columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            format!("series/{plant}/command/{name}"),
            times(),
            rerun::Scalars::new(cmd.iter().copied()).columns_of_unit_batches()?,
        )?;
    }
    if !trace.disturbance.is_empty() {
        rec.send_columns(
            format!("series/{plant}/disturbance"),
            times(),
            rerun::Scalars::new(trace.disturbance.iter().copied()).columns_of_unit_batches()?,
        )?;
    }
    for (group, columns) in [
        ("controller", &trace.signals),
        ("plant", &trace.plant_signals),
        ("sensors", &trace.sensor_signals),
    ] {
        for (name, values) in columns {
            rec.send_columns(
                format!("series/{plant}/{group}/{name}"),
                times(),
                rerun::Scalars::new(values.iter().copied()).columns_of_unit_batches()?,
            )?;
        }
    }
    Ok(())
}

/// What precedes the samples: the scenario text, the version, the layout, the legend, the view
/// coordinates and the shapes of each plant.
fn log_header(
    rec: &RecordingStream,
    scenario_text: &str,
    layout: &Layout,
    robot: &RobotDescription,
    plants: &[PlantKind],
) -> LogResult {
    rec.log_static(
        "meta/scenario",
        &rerun::TextDocument::new(scenario_text).with_media_type(rerun::MediaType::plain_text()),
    )?;
    rec.log_static(
        "meta/loopsim",
        &rerun::TextDocument::new(format!("loopsim {}", env!("CARGO_PKG_VERSION"))),
    )?;
    rec.log_static(
        "meta/layout",
        &rerun::TextDocument::new(toml::to_string(layout)?),
    )?;
    rec.log_static(
        blueprint::LEGEND_ENTITY,
        &rerun::TextDocument::new(blueprint::legend_text())
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    for plant in plants {
        scene::log_shapes(rec, robot, *plant)?;
    }
    Ok(())
}

/// The physics − analytic difference per state over the samples two chunks share.
fn log_diff(rec: &RecordingStream, p: &Trace, a: &Trace) -> LogResult {
    let n = p.t_s.len().min(a.t_s.len());
    if n == 0 {
        return Ok(());
    }
    for (i, name) in p.state_names.iter().enumerate() {
        let diff = state_difference(p, a, i);
        rec.send_columns(
            format!("series/diff/state/{name}"),
            [TimeColumn::new_duration_secs(
                TIMELINE,
                p.t_s[..n].iter().copied(),
            )],
            rerun::Scalars::new(diff).columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// A plant's divergence as an error event at its time.
fn log_divergence(rec: &RecordingStream, s: &crate::metrics::PlantSummary) -> LogResult {
    if let Some(d) = &s.divergence {
        rec.set_duration_secs(TIMELINE, d.time_s);
        rec.log(
            "events",
            &rerun::TextLog::new(format!(
                "{} diverged at t = {:.6} s: {}",
                s.plant.name(),
                d.time_s,
                d.reason
            ))
            .with_level(rerun::TextLogLevel::ERROR),
        )?;
    }
    Ok(())
}
