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
//!   names in model order, TOML), `events` (divergences)

pub mod read;

use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder, TimeColumn};

use crate::error::{Error, Result};
use crate::metrics::state_difference;
use crate::plant::PlantKind;
use crate::robot::{pose_of, RobotDescription};
use crate::sim::Trace;

/// The model's state and input names in order, stored in `meta/layout`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
}

/// The timeline every series is logged on.
pub const TIMELINE: &str = "sim_time";

fn rec_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Recording {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn color(plant: PlantKind) -> rerun::Color {
    match plant {
        PlantKind::Physics => rerun::Color::from_unmultiplied_rgba(70, 130, 220, 255),
        PlantKind::Analytic => rerun::Color::from_unmultiplied_rgba(240, 150, 40, 140),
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

    /// Logs what precedes the samples: the scenario text, the version, the layout and blueprint,
    /// the view coordinates and each plant's shapes.
    pub fn begin(
        &mut self,
        scenario_text: &str,
        robot: &RobotDescription,
        layout: &Layout,
        plants: &[PlantKind],
    ) {
        self.each(|rec| log_header(rec, scenario_text, layout, robot, plants));
    }

    /// Logs one chunk of one plant's samples (poses and series). Every
    /// [`CHUNKS_PER_FLUSH`] chunks it waits until the sinks have written what they were given,
    /// so that a run faster than rerun's encoder does not pile the recording up in memory.
    pub fn chunk(&mut self, chunk: &Trace) {
        self.each(|rec| {
            log_link_poses(rec, chunk)?;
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
        self.each(|rec| log_diff(rec, physics, analytic));
    }

    /// Logs what a run leaves at its end: the planar paths and the divergences.
    pub fn end(&mut self, paths: &[PathTracker], summaries: &[crate::metrics::PlantSummary]) {
        self.each(|rec| {
            for p in paths {
                p.log(rec)?;
            }
            for s in summaries {
                log_divergence(rec, s)?;
            }
            Ok(())
        });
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
type LogResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// A trace's link poses, one transform column per link.
fn log_link_poses(rec: &RecordingStream, trace: &Trace) -> LogResult {
    if trace.poses.is_empty() {
        return Ok(());
    }
    let plant = trace.plant.name();
    for (li, link) in trace.link_names.iter().enumerate() {
        let translations: Vec<[f32; 3]> = trace
            .poses
            .iter()
            .map(|p| {
                let t = p[li].translation.vector;
                [t.x as f32, t.y as f32, t.z as f32]
            })
            .collect();
        let rotations: Vec<rerun::Quaternion> = trace
            .poses
            .iter()
            .map(|p| {
                let q = p[li].rotation.into_inner();
                rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
            })
            .collect();
        rec.send_columns(
            format!("world/{plant}/{link}"),
            [TimeColumn::new_duration_secs(
                TIMELINE,
                trace.t_s.iter().copied(),
            )],
            rerun::Transform3D::update_fields()
                .with_many_translation(translations)
                .with_many_quaternion(rotations)
                .columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// A planar robot's platform path (states x_p, y_p) and the desired one (x_d, y_d), collected
/// while the run goes and drawn whole above the plane at its end. Memory stays bounded: past
/// [`PathTracker::MAX_POINTS`] points every other one is dropped and the stride doubles.
#[derive(Clone, Debug)]
pub struct PathTracker {
    plant: PlantKind,
    actual: Vec<[f32; 3]>,
    desired: Vec<[f32; 3]>,
    stride: usize,
    seen: usize,
}

impl PathTracker {
    pub const MAX_POINTS: usize = 20_000;

    pub fn new(plant: PlantKind) -> Self {
        Self {
            plant,
            actual: Vec::new(),
            desired: Vec::new(),
            stride: 1,
            seen: 0,
        }
    }

    /// Adds a chunk's samples of x_p, y_p (states or signals) and x_d, y_d.
    pub fn feed(&mut self, t: &Trace) {
        let column = |name: &str| {
            t.state_names
                .iter()
                .position(|n| n == name)
                .map(|i| &t.states[i])
                .or_else(|| t.signals.iter().find(|(n, _)| n == name).map(|(_, v)| v))
        };
        let (actual, desired) = (
            column("x_p").zip(column("y_p")),
            column("x_d").zip(column("y_d")),
        );
        if actual.is_none() && desired.is_none() {
            return;
        }
        for k in 0..t.t_s.len() {
            if self.seen.is_multiple_of(self.stride) {
                if let Some((xs, ys)) = actual {
                    self.actual.push([xs[k] as f32, ys[k] as f32, 0.07]);
                }
                if let Some((xs, ys)) = desired {
                    self.desired.push([xs[k] as f32, ys[k] as f32, 0.07]);
                }
            }
            self.seen += 1;
            if self.actual.len().max(self.desired.len()) > Self::MAX_POINTS {
                self.stride *= 2;
                for v in [&mut self.actual, &mut self.desired] {
                    *v = v.iter().step_by(2).copied().collect();
                }
            }
        }
    }

    fn log(&self, rec: &RecordingStream) -> LogResult {
        let plant = self.plant.name();
        for (strip, path, rgb) in [
            (
                &self.actual,
                format!("world/{plant}/platform_path"),
                color(self.plant),
            ),
            (
                &self.desired,
                "world/desired_path".to_string(),
                rerun::Color::from_rgb(230, 160, 30),
            ),
        ] {
            if !strip.is_empty() {
                rec.log_static(
                    path,
                    &rerun::LineStrips3D::new([strip.clone()]).with_colors([rgb]),
                )?;
            }
        }
        Ok(())
    }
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

/// What precedes the samples: the scenario text, the version, the layout and blueprint, the
/// view coordinates and the shapes of each plant.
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
    let activation = rerun::blueprint::BlueprintActivation {
        make_active: true,
        make_default: true,
    };
    blueprint(layout).send(rec, activation)?;
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    for plant in plants {
        log_shapes(rec, robot, *plant)?;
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

/// The viewer layout every loopsim recording carries: the 3-D scene beside one time-series panel
/// per state overlaying physics, analytic model and any sensor estimate of it, the inputs
/// (commanded and applied), the physics − analytic differences, controller signals, and sensor
/// readings with contact slip.
pub fn blueprint(layout: &Layout) -> rerun::blueprint::Blueprint {
    use rerun::blueprint::{
        Blueprint, ContainerLike, Grid, Horizontal, Spatial3DView, TimeSeriesView, Vertical,
    };
    let mut panels: Vec<ContainerLike> = layout
        .states
        .iter()
        .map(|s| {
            TimeSeriesView::new(s.as_str())
                .with_contents([
                    format!("/series/physics/state/{s}"),
                    format!("/series/analytic/state/{s}"),
                    // A sensor estimate of this state (`[sensors]`), overlaid on the truth.
                    format!("/series/*/sensors/{s}_estimate"),
                ])
                .into()
        })
        .collect();
    panels.push(
        TimeSeriesView::new("physics − analytic")
            .with_contents(["/series/diff/**"])
            .into(),
    );
    panels.push(
        TimeSeriesView::new("controller signals")
            .with_contents(["/series/*/controller/**"])
            .into(),
    );
    panels.push(
        TimeSeriesView::new("disturbance and its estimate, output and reference")
            .with_contents([
                "/series/*/disturbance",
                "/series/*/plant/d1",
                "/series/*/controller/d_hat1",
                "/series/*/plant/y",
                "/series/*/controller/y_d",
            ])
            .into(),
    );
    panels.push(
        TimeSeriesView::new("sensors and contacts")
            .with_contents(["/series/*/sensors/**", "/series/*/plant/**"])
            .into(),
    );
    let inputs = TimeSeriesView::new("inputs (command, applied)")
        .with_contents(["/series/*/input/**", "/series/*/command/**"]);
    Blueprint::new(Horizontal::new([
        Vertical::new([
            Spatial3DView::new("scene").with_origin("/world").into(),
            inputs.into(),
        ])
        .into(),
        Grid::new(panels).into(),
    ]))
}

/// The URDF's visual shapes, static, under each link of one plant.
fn log_shapes(
    rec: &RecordingStream,
    robot: &RobotDescription,
    plant: PlantKind,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let name = plant.name();
    for link in &robot.urdf.links {
        for (i, visual) in link.visual.iter().enumerate() {
            let path = format!("world/{name}/{}/visual_{i}", link.name);
            let o = pose_of(&visual.origin);
            let t = o.translation.vector;
            let q = o.rotation.into_inner();
            rec.log_static(
                path.as_str(),
                &rerun::Transform3D::from_translation_rotation(
                    [t.x as f32, t.y as f32, t.z as f32],
                    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
                ),
            )?;
            let c = color(plant);
            match &visual.geometry {
                urdf_rs::Geometry::Box { size } => {
                    let s = size.0;
                    rec.log_static(
                        path.as_str(),
                        &rerun::Boxes3D::from_sizes([[s[0] as f32, s[1] as f32, s[2] as f32]])
                            .with_colors([c])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?;
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    rec.log_static(
                        path.as_str(),
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [*length as f32],
                            [*radius as f32],
                        )
                        .with_colors([c])
                        .with_fill_mode(rerun::FillMode::Solid),
                    )?;
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    rec.log_static(
                        path.as_str(),
                        &rerun::Ellipsoids3D::from_radii([*radius as f32])
                            .with_colors([c])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?;
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    rec.log_static(
                        path.as_str(),
                        &rerun::Capsules3D::from_lengths_and_radii(
                            [*length as f32],
                            [*radius as f32],
                        )
                        .with_colors([c]),
                    )?;
                }
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    rec.log_static(
                        path.as_str(),
                        &rerun::TextDocument::new(format!(
                            "mesh {filename} (meshes are not drawn yet)"
                        )),
                    )?;
                }
            }
        }
    }
    Ok(())
}
