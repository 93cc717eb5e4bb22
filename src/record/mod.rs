//! Output writers: the sinks of a run (rerun recordings, CSV), their
//! layout and blueprint, plots, MAT-files.

pub mod blueprint;
pub mod csv;
pub mod layout;
pub mod mat;
pub mod modes;
pub mod output;
pub mod plot;
pub mod rerun_out;
pub mod sink;

use crate::model::Model;
use sha2::{Digest, Sha256};
use std::path::PathBuf;

/// Name of a run's outputs: the model name, and with overrides (`--set`,
/// `--duration`, `--dt`, `--rate`) a `-` and the first 8 hex digits of the
/// SHA-256 of the overrides (one per line, in order), so variants never
/// share a name and the same overrides always give the same one.
pub fn variant_name(model: &Model) -> String {
    let o = &model.provenance.overrides;
    if o.is_empty() {
        return model.name.clone();
    }
    let h = Sha256::digest(o.join("\n").as_bytes());
    let hex: String = h.iter().take(4).map(|b| format!("{b:02x}")).collect();
    format!("{}-{hex}", model.name)
}

/// Default output path `recordings/<variant>.<ext>` ([`variant_name`]).
pub fn default_output(model: &Model, ext: &str) -> PathBuf {
    PathBuf::from(format!("recordings/{}.{ext}", variant_name(model)))
}
