//! Output writers: rerun recordings, CSV, plots.

pub mod csv;
pub mod modes;
pub mod output;
pub mod plot;
pub mod rerun_out;
pub mod spectrogram;
