//! Error type shared across layers.
//!
//! Two kinds matter to a user and map to exit codes: bad input or usage
//! (exit 2: a file, key or value to change, named in the message) and
//! simulation failure (exit 1: the run started but could not finish).

use std::path::Path;

/// emvib error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: names the file (or `--set`), the element and what to change.
    #[error("{origin}: {msg}")]
    Input { origin: String, msg: String },
    /// The simulation failed (non-finite state, rotor touching stator, …).
    #[error("simulation failed at t = {time:.6} s: {msg}")]
    Simulation { time: f64, msg: String },
    /// Writing an output failed.
    #[error("{path}: {msg}")]
    Output { path: String, msg: String },
}

impl Error {
    /// Bad-input error attributed to a file or other origin.
    pub fn input(origin: impl AsRef<Path>, msg: impl Into<String>) -> Self {
        Error::Input {
            origin: origin.as_ref().display().to_string(),
            msg: msg.into(),
        }
    }

    /// Simulation failure at time `time`.
    pub fn simulation(time: f64, msg: impl Into<String>) -> Self {
        Error::Simulation {
            time,
            msg: msg.into(),
        }
    }

    /// Output failure for `path`.
    pub fn output(path: impl AsRef<Path>, msg: impl ToString) -> Self {
        Error::Output {
            path: path.as_ref().display().to_string(),
            msg: msg.to_string(),
        }
    }

    /// Process exit code: 2 for bad input, 1 for simulation or output failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input { .. } => 2,
            Error::Simulation { .. } | Error::Output { .. } => 1,
        }
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

/// Asserts that `r` is an error whose message contains `needle` (for tests).
#[cfg(test)]
#[track_caller]
pub(crate) fn assert_err_contains<T: std::fmt::Debug, E: std::fmt::Display>(
    r: std::result::Result<T, E>,
    needle: &str,
) {
    assert!(r.unwrap_err().to_string().contains(needle));
}
