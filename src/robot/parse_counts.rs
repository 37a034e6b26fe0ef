//! How many times a process parsed each file of a kind (meshes, URDFs), by canonical path: what
//! the caches' tests read to show that runs share one parse.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Parses per canonical path (a poisoned lock counts nothing and reads as 0).
#[derive(Default)]
pub struct ParseCounts(Mutex<BTreeMap<PathBuf, usize>>);

impl ParseCounts {
    pub const fn new() -> Self {
        Self(Mutex::new(BTreeMap::new()))
    }

    /// The key of `path`: its canonical form where it has one.
    pub fn key(path: &Path) -> PathBuf {
        path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
    }

    /// Counts one parse of the file at canonical path `key`.
    pub fn bump(&self, key: &Path) {
        if let Ok(mut c) = self.0.lock() {
            *c.entry(key.to_path_buf()).or_insert(0) += 1;
        }
    }

    /// How many times the file at `path` was parsed.
    pub fn of(&self, path: &Path) -> usize {
        let key = Self::key(path);
        self.0
            .lock()
            .map_or(0, |c| c.get(&key).copied().unwrap_or(0))
    }

    /// How many distinct files were parsed.
    pub fn files(&self) -> usize {
        self.0.lock().map_or(0, |c| c.len())
    }
}
