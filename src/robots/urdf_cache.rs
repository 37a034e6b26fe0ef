//! The URDFs this process has read, checked and resolved the meshes of, kept by content: the runs
//! of a sweep (or of a batch, a vector environment) that load the same unedited file share one
//! description instead of parsing it again each run (the parse was 42 % of a one-second analytic
//! cart-pendulum run: `bench/sweep`).
//!
//! The key is everything the description is a function of: the canonical path (messages and the
//! meshes' `package://` look-up are relative to it), the file's bytes (read every time, so a file
//! edited between runs is read anew), the scenario's package folders and the `ROS_PACKAGE_PATH`
//! and `AMENT_PREFIX_PATH` the look-up also reads. Only unedited loads are kept (a sweep over
//! `urdf.*` values would add one description per run), and never an error (each run reports its
//! own). A description is immutable once shared, and its warnings reach every run that uses it.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use crate::error::Result;
use crate::robot::mesh::PackagePaths;
use crate::robot::parse_counts::ParseCounts;
use crate::robot::RobotDescription;

#[derive(Clone, PartialEq, Eq, Hash)]
struct Key {
    path: PathBuf,
    bytes: Vec<u8>,
    packages: Vec<PathBuf>,
    env: [Option<OsString>; 2],
}

type Cache = Mutex<HashMap<Key, Arc<RobotDescription>>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// How many times each URDF was parsed by [`load`].
static PARSES: ParseCounts = ParseCounts::new();

/// How many times this process has parsed the unedited URDF at `path` through [`load`] (once per
/// distinct content, however many runs and threads load it).
pub fn times_parsed(path: &Path) -> usize {
    PARSES.of(path)
}

/// The unedited URDF at `path` with its meshes, from the cache when the same content was loaded
/// with the same package folders before; otherwise parsed by `parse` (which reports its own
/// errors) and kept.
pub fn load(
    path: &Path,
    packages: &PackagePaths,
    parse: impl FnOnce() -> Result<RobotDescription>,
) -> Result<Arc<RobotDescription>> {
    let Ok(bytes) = std::fs::read(path) else {
        return parse().map(Arc::new); // the parse says why the file cannot be read
    };
    let canonical = ParseCounts::key(path);
    let key = Key {
        path: canonical.clone(),
        bytes,
        packages: packages.scenario.clone(),
        env: ["ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"].map(std::env::var_os),
    };
    if let Some(hit) = cache().lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(hit);
    }
    let robot = Arc::new(parse()?);
    PARSES.bump(&canonical);
    if let Ok(mut c) = cache().lock() {
        c.insert(key, robot.clone());
    }
    Ok(robot)
}
