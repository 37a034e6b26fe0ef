//! Errors in the style of cargo and ripgrep: what failed, where (file and line), why, what to try.

use std::fmt;
use std::path::{Path, PathBuf};

/// A place in an input file, 1-based line and column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
}

impl Location {
    pub fn file(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            line: None,
            column: None,
        }
    }

    pub fn at(path: &Path, line: usize, column: usize) -> Self {
        Self {
            path: path.to_path_buf(),
            line: Some(line),
            column: Some(column),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        Ok(())
    }
}

/// Everything that can go wrong in loopsim, each with enough context to fix it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input file (scenario, URDF) is malformed or holds an impossible value.
    #[error("{location}: {message}{}", help_suffix(.help))]
    Input {
        location: Location,
        message: String,
        help: Option<String>,
    },

    /// A file could not be read or written.
    #[error("{action} {}: {source}{}", .path.display(), help_suffix(.help))]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
        help: Option<String>,
    },

    /// A controller could not be designed (for example a Riccati equation without a stabilising solution).
    #[error("controller design failed: {message}{}", help_suffix(.help))]
    Design {
        message: String,
        help: Option<String>,
    },

    /// The simulation left the region where its results mean anything.
    #[error("{plant} plant diverged at t = {time_s:.6} s (step {step}): {reason}")]
    Diverged {
        plant: String,
        time_s: f64,
        step: usize,
        reason: String,
    },

    /// Writing or reading a rerun recording failed.
    #[error("recording {}: {message}", .path.display())]
    Recording { path: PathBuf, message: String },
}

fn help_suffix(help: &Option<String>) -> String {
    match help {
        Some(h) => format!("\n  help: {h}"),
        None => String::new(),
    }
}

impl Error {
    /// An input error at `location` with a hint on what to try.
    pub fn input(location: Location, message: impl Into<String>, help: impl Into<String>) -> Self {
        Error::Input {
            location,
            message: message.into(),
            help: Some(help.into()),
        }
    }

    pub fn io(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        let help = match source.kind() {
            std::io::ErrorKind::NotFound => Some(
                "check the path; relative paths in a scenario are relative to the scenario file"
                    .to_string(),
            ),
            std::io::ErrorKind::PermissionDenied => {
                Some("check the file's permissions".to_string())
            }
            _ => None,
        };
        Error::Io {
            action,
            path: path.to_path_buf(),
            source,
            help,
        }
    }

    pub fn design(message: impl Into<String>, help: impl Into<String>) -> Self {
        Error::Design {
            message: message.into(),
            help: Some(help.into()),
        }
    }

    /// The process exit code the CLI uses for this error: 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } | Error::Io { .. } | Error::Design { .. } => 2,
            Error::Diverged { .. } | Error::Recording { .. } => 1,
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// 1-based (line, column) of byte offset `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |nl| offset - nl - 1) + 1;
    (line, col)
}

impl From<crate::synth::riccati::RiccatiError> for Error {
    fn from(e: crate::synth::riccati::RiccatiError) -> Self {
        Error::Design {
            message: e.message,
            help: Some(e.help),
        }
    }
}
