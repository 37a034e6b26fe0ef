//! The build context: what a robot or controller spec sees while it turns its scenario section
//! into a model or a controller — the scenario file (to locate its keys and resolve the files it
//! names), the robot, the analytic model and the typed parts robots publish. Specs know nothing
//! of each other or of the scenario's other sections; the scenario hands them this context.

use std::any::Any;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Location, Result};
use crate::models::Model;
use crate::plant::PlantKind;
use crate::robot::RobotDescription;

/// The scenario file a spec reads: its path (named in messages; relative paths start from its
/// directory) and its text (for the line and column of every key).
#[derive(Clone, Copy, Debug)]
pub struct FileContext<'a> {
    pub path: &'a Path,
    pub source: &'a str,
}

impl FileContext<'_> {
    /// The location of the value at a dotted key path, e.g. `["physics", "dt_s"]` (the nearest
    /// written parent when the key itself is not written).
    pub fn locate(&self, keys: &[&str]) -> Location {
        crate::tomlfile::locate(self.path, self.source, keys)
    }

    /// The location of the value at exactly `keys`, if the file writes that key.
    pub fn find(&self, keys: &[&str]) -> Option<Location> {
        crate::tomlfile::find(self.path, self.source, keys)
    }

    /// A bad-input error at `keys`: what is wrong and what to do.
    pub fn error(
        &self,
        keys: &[&str],
        message: impl Into<String>,
        help: impl Into<String>,
    ) -> Error {
        Error::input(self.locate(keys), message, help)
    }

    /// A path the scenario names, resolved relative to the scenario file.
    pub fn resolve(&self, relative: &Path) -> PathBuf {
        normalize(&self.path.parent().unwrap_or(Path::new(".")).join(relative))
    }

    /// The gain matrices of the gains file `file` (named at `keys`, relative to the scenario):
    /// read as UTF-8 text, every number finite and of sane magnitude (located in the gains
    /// file), then parsed.
    pub fn gains(&self, keys: &[&str], file: &Path) -> Result<(PathBuf, Vec<DMatrix<f64>>)> {
        let path = self.resolve(file);
        let source = crate::tomlfile::read_source(&path, "gains file")
            .map_err(|e| named_at(e, self.locate(keys)))?;
        crate::tomlfile::numbers::check(&path, &source, crate::gains::gains_bound)?;
        let (_, mats) = crate::gains::read_gains(&path)?;
        Ok((path, mats))
    }
}

/// What a robot spec needs besides its own section.
#[derive(Clone, Copy, Debug)]
pub struct RobotContext<'a> {
    pub file: FileContext<'a>,
    /// Gravitational acceleration along −z, m/s².
    pub gravity_m_s2: f64,
    /// The plants the run steps (a model with no physical counterpart refuses `physics`).
    pub plants: &'a [PlantKind],
    /// Changes to the robot's URDF numbers (a sweep's), made before either plant reads it.
    pub urdf_edits: &'a crate::robot::edit::UrdfEdits,
    /// `[world]`'s floor as a floating base's twin touches it (`None`: no floor).
    pub floor: Option<crate::models::rigid::contact::ContactLaw>,
}

/// What a controller spec needs besides its own section: the robot and model it controls.
pub struct ControllerContext<'a> {
    pub file: FileContext<'a>,
    pub robot: &'a RobotDescription,
    pub model: &'a Arc<dyn Model>,
    /// Typed parts of the model (e.g. the 3-RRR's kinematics, an actuator) for controllers that
    /// plan with them.
    pub parts: &'a Parts,
    /// `[run] state_bound`: operating points beyond it are bad input.
    pub state_bound: f64,
}

impl ControllerContext<'_> {
    /// The location of `[controller] key` (of the section itself for `""`).
    pub fn at(&self, key: &str) -> Location {
        if key.is_empty() {
            self.file.locate(&["controller"])
        } else {
            self.file.locate(&["controller", key])
        }
    }

    /// A bad-input error at `[controller] key`.
    pub fn error(&self, key: &str, message: impl Into<String>, help: impl Into<String>) -> Error {
        Error::input(self.at(key), message, help)
    }

    /// The index of the model's state `name`, or an error at `keys` listing the model's states.
    pub fn state_index(&self, name: &str, keys: &[&str]) -> Result<usize> {
        state_index(&self.file, self.model.as_ref(), name, keys)
    }

    /// A state vector from values by state name (others 0), each finite and within the bound.
    pub fn state_from_names(
        &self,
        values: &BTreeMap<String, f64>,
        keys: &[&str],
    ) -> Result<DVector<f64>> {
        let model = self.model.as_ref();
        let mut x = state_from_names(&self.file, model, values, keys, self.state_bound)?;
        // A floating base's orientation: upright unless given, and a unit quaternion if given.
        if let Some(chart) = model.layout().base_chart() {
            let names = model.layout().state_names();
            let given = names[chart.qw..chart.qw + 4]
                .iter()
                .any(|n| values.contains_key(n));
            chart.complete_orientation(&mut x, given).map_err(|norm| {
                self.file.error(
                    keys,
                    format!("the base's quaternion (base_qw, base_qx, base_qy, base_qz) has norm {norm}, not 1"),
                    "give a unit quaternion, or leave the four out for the upright base",
                )
            })?;
        }
        Ok(x)
    }
}

/// The index of the state `name` of `model`, or an error at `keys` listing the model's states.
pub fn state_index(
    file: &FileContext,
    model: &dyn Model,
    name: &str,
    keys: &[&str],
) -> Result<usize> {
    let names = model.layout().state_names();
    names.iter().position(|n| n == name).ok_or_else(|| {
        file.error(
            keys,
            format!("unknown state `{name}`"),
            format!("the model's states are: {}", names.join(", ")),
        )
    })
}

/// A state vector of `model` from values by state name (unnamed states 0): every name a state,
/// every value finite and within `bound` (or the run would stop as diverged at its first step).
pub fn state_from_names(
    file: &FileContext,
    model: &dyn Model,
    values: &BTreeMap<String, f64>,
    keys: &[&str],
    bound: f64,
) -> Result<DVector<f64>> {
    let names = model.layout().state_names();
    let mut x = DVector::zeros(names.len());
    for (name, value) in values {
        let mut at = keys.to_vec();
        at.push(name);
        let Some(i) = names.iter().position(|n| n == name) else {
            return Err(file.error(
                &at,
                format!("unknown state `{name}`"),
                format!("the model's states are: {}", names.join(", ")),
            ));
        };
        if !value.is_finite() {
            return Err(file.error(
                &at,
                format!("{name} = {value} is not finite"),
                "give a finite number in the state's SI unit",
            ));
        }
        if value.abs() > bound {
            return Err(file.error(
                &at,
                format!("{name} = {value:e} is beyond [run] state_bound = {bound:e}: the run would stop as diverged at its first step"),
                "give a state inside the bound (SI units), or raise [run] state_bound",
            ));
        }
        x[i] = *value;
    }
    Ok(x)
}

/// Typed parts a robot publishes beside its analytic model (the 3-RRR's kinematics, the T-S
/// matrices of a `ts_plant`, an actuator), looked up by type by the controllers, the physics
/// side and the reproductions that need them.
#[derive(Clone, Default)]
pub struct Parts(Vec<Arc<dyn Any + Send + Sync>>);

impl Parts {
    /// Adds (or replaces) the part of type `T`.
    pub fn insert<T: Any + Send + Sync>(&mut self, part: Arc<T>) {
        self.0.retain(|p| !p.is::<T>());
        self.0.push(part);
    }

    /// The part of type `T`, if the robot has one.
    pub fn get<T: Any + Send + Sync>(&self) -> Option<Arc<T>> {
        self.0.iter().find_map(|p| p.clone().downcast::<T>().ok())
    }
}

impl std::fmt::Debug for Parts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Parts({} part(s))", self.0.len())
    }
}

/// Removes `.` and `dir/..` pairs without touching the file system (for readable messages).
pub fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

/// A file the scenario names could not be read: the help says where the scenario names it.
pub fn named_at(e: Error, at: Location) -> Error {
    match e {
        Error::Io {
            action,
            path,
            source,
            ..
        } => Error::Io {
            action,
            path,
            help: Some(format!(
                "the scenario names it at {at}; paths are relative to the scenario file"
            )),
            source,
        },
        other => other,
    }
}

/// Model-only terms (a T-S matrix plant, state jumps, perturbations of A, a delayed state) have
/// no physical counterpart: they need a run of the analytic plant alone (an error at `keys`).
pub fn analytic_only(
    file: &FileContext,
    plants: &[PlantKind],
    keys: &[&str],
    what: &str,
) -> Result<()> {
    if plants.contains(&PlantKind::Physics) {
        return Err(file.error(
            keys,
            format!("{what} acts on the analytic model only, and this run includes the physics plant"),
            "set [run] plants = [\"analytic\"], or give the physics plant a force: [disturbance] joint = \"...\"",
        ));
    }
    Ok(())
}
