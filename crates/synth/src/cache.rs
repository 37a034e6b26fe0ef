//! A content-addressed cache of solved LMI problems, so that a design is solved once per machine.
//!
//! The key is the SHA-256 of everything the solver sees (the compiled A, b, q, P, cones and
//! settings, bit for bit), so any change of a model, a weight or a tolerance is a miss. A hit
//! returns the solver's status and point only: every LMI is re-checked at that point as after a
//! fresh solve, so a stale or damaged entry can never pass as a certificate. Off unless a
//! directory is set ([`set_dir`]); the CLI sets one (see `LOOPSIM_CACHE_DIR` in docs/synthesis.md).

use std::path::{Path, PathBuf};
use std::sync::RwLock;

use sha2::{Digest, Sha256};

static DIR: RwLock<Option<PathBuf>> = RwLock::new(None);

/// Caches solutions under `dir` from now on (`None`: no cache).
pub fn set_dir(dir: Option<PathBuf>) {
    *DIR.write().unwrap_or_else(|e| e.into_inner()) = dir;
}

fn dir() -> Option<PathBuf> {
    DIR.read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// A key under construction: feed it every number and word the solver sees.
#[derive(Clone, Default)]
pub struct Key(Sha256);

impl Key {
    pub fn floats(&mut self, v: &[f64]) {
        self.0.update((v.len() as u64).to_le_bytes());
        for x in v {
            self.0.update(x.to_bits().to_le_bytes());
        }
    }

    pub fn ints(&mut self, v: &[usize]) {
        self.0.update((v.len() as u64).to_le_bytes());
        for x in v {
            self.0.update((*x as u64).to_le_bytes());
        }
    }

    pub fn text(&mut self, s: &str) {
        self.ints(&[s.len()]);
        self.0.update(s.as_bytes());
    }

    /// The SHA-256 of everything fed.
    pub fn digest(self) -> [u8; 32] {
        self.0.finalize().into()
    }

    fn file(self, dir: &Path) -> PathBuf {
        let hex: String = self.digest().iter().map(|b| format!("{b:02x}")).collect();
        dir.join(format!("{hex}.lmi"))
    }
}

/// A cached outcome: the solver's status name and its point.
pub struct Entry {
    pub status: String,
    pub x: Vec<f64>,
}

/// The entry for `key`, if the cache is on and holds one whose checksum matches (an entry cut
/// short, changed or written by an older loopsim is not one).
pub fn get(key: Key) -> Option<Entry> {
    let bytes = std::fs::read(key.file(&dir()?)).ok()?;
    let (body, sum) = bytes.split_at_checked(bytes.len().checked_sub(32)?)?;
    if checksum(body) != sum {
        return None;
    }
    let (head, rest) = body.split_at_checked(16)?;
    let status_len = u64::from_le_bytes(head[..8].try_into().ok()?) as usize;
    let n = u64::from_le_bytes(head[8..].try_into().ok()?) as usize;
    if rest.len() != status_len.checked_add(n.checked_mul(8)?)? {
        return None;
    }
    let status = String::from_utf8(rest[..status_len].to_vec()).ok()?;
    let x = rest[status_len..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    Some(Entry { status, x })
}

/// The SHA-256 that closes an entry.
fn checksum(body: &[u8]) -> [u8; 32] {
    Sha256::digest(body).into()
}

/// What makes one machine's solver answers its own: the CPU model and the BLAS kernel forced
/// (`OPENBLAS_CORETYPE`). Part of every key, so that a cache folder shared by machines of
/// different kinds (a cluster's volume) never hands one machine another's point.
pub fn machine() -> &'static str {
    static MACHINE: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    MACHINE.get_or_init(|| {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .map(str::to_string)
            })
            .unwrap_or_default();
        let kernel = std::env::var("OPENBLAS_CORETYPE").unwrap_or_default();
        format!("{cpu} | {kernel}")
    })
}

/// Stores an outcome; a cache that cannot be written is skipped silently (it only saves time).
pub fn put(key: Key, entry: &Entry) {
    let Some(dir) = dir() else { return };
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let mut bytes = Vec::with_capacity(48 + entry.status.len() + 8 * entry.x.len());
    bytes.extend((entry.status.len() as u64).to_le_bytes());
    bytes.extend((entry.x.len() as u64).to_le_bytes());
    bytes.extend(entry.status.as_bytes());
    for v in &entry.x {
        bytes.extend(v.to_le_bytes());
    }
    let sum = checksum(&bytes);
    bytes.extend(sum);
    // Write then rename, so that a concurrent reader never sees half an entry.
    let file = key.file(&dir);
    // The temporary name is unique per process and per call, so that two threads (a sweep's
    // runs) writing the same entry never write into one temporary file.
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = file.with_extension(format!("tmp{}-{call}", std::process::id()));
    if std::fs::write(&tmp, bytes).is_ok() {
        let _ = std::fs::rename(&tmp, &file);
    }
}
