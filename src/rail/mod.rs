//! Wheel–rail laws for railway vehicles: linearised wheel/rail geometry,
//! Hertzian normal contact, Kalker linear creep with Shen–Hedrick–Elkins
//! saturation, track irregularity synthesis from the German high-speed track
//! spectra, the traction gear mesh with time-varying stiffness, running
//! resistance, and the Klingel kinematic check.
//!
//! Everything here is a pure force law or a deterministic generator on plain
//! `f64`; the multibody vehicle (car body, bogie frames, wheelsets, axle
//! boxes, drive sets) calls these laws with its relative kinematics and applies
//! the returned forces.
//!
//! ## Frames and signs (shared by all files)
//! - Track frame: x along the track in the running direction, y lateral to the
//!   left, z up (ISO 8855, as in the crate root).
//! - Left quantities carry the suffix `_left` and sit at y = +b, right ones at
//!   y = −b, with b the half distance between the nominal contact points.
//! - Wheelset lateral displacement y > 0 is to the left, yaw ψ > 0 turns the
//!   leading end to the left (rotation about +z), forward rolling is a positive
//!   axle angular velocity about +y.
//! - Contact frame: `t_x` rolling direction, `t_y` lateral in the tangent
//!   plane, `n` the contact normal pointing from the rail into the wheel;
//!   forces are those acting on the wheel.
//!
//! Files: [`profile`] (geometry, Klingel), [`hertz`] (normal contact),
//! [`kalker`] (creep coefficients), [`contact`] (creep force law),
//! [`track`] (irregularity), [`resistance`] (running resistance); the rail
//! force elements [`wheel_rail`] and [`running_resistance`]; the railway
//! vehicle's description section, assembly and rolling start ([`vehicle`]).
//! The traction gear mesh is a drivetrain law ([`crate::drivetrain`]).

pub mod contact;
pub mod hertz;
pub mod kalker;
pub mod profile;
pub mod resistance;
pub mod running_resistance;
pub mod track;
pub mod vehicle;
pub mod wheel_rail;

pub use contact::{
    ContactForces, ContactFrame, ContactKinematics, ContactSpec, Creepages, Saturation,
    WheelRailContact,
};
pub use hertz::{HertzContact, HertzSpec};
pub use kalker::KalkerCoefficients;
pub use profile::{WheelRailProfile, WheelRailProfileSpec, klingel_wavelength};
pub use resistance::{ResistanceSpec, TrainFormation};
pub use track::{RailIrregularity, TrackIrregularity, TrackSpec, TrackSpectrum};

/// Errors of the wheel–rail laws: always a parameter that is out of range,
/// named, with what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RailError {
    /// A parameter is missing a physical precondition (sign, range, finiteness).
    #[error("rail: parameter `{name}` = {value}: {requirement}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        requirement: &'static str,
    },
    /// A combination of parameters is inconsistent.
    #[error("rail: {0}")]
    Inconsistent(String),
}

/// Checks `x` is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, x: f64) -> Result<f64, RailError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(RailError::InvalidParameter {
            name,
            value: x,
            requirement: "must be finite and > 0",
        })
    }
}

/// Checks `x` is finite and not negative.
pub(crate) fn require_non_negative(name: &'static str, x: f64) -> Result<f64, RailError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(RailError::InvalidParameter {
            name,
            value: x,
            requirement: "must be finite and >= 0",
        })
    }
}

/// Checks `x` is finite.
pub(crate) fn require_finite(name: &'static str, x: f64) -> Result<f64, RailError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(RailError::InvalidParameter {
            name,
            value: x,
            requirement: "must be finite",
        })
    }
}

/// Checks `lo <= x <= hi` (finite).
pub(crate) fn require_range(
    name: &'static str,
    x: f64,
    lo: f64,
    hi: f64,
    requirement: &'static str,
) -> Result<f64, RailError> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(x)
    } else {
        Err(RailError::InvalidParameter {
            name,
            value: x,
            requirement,
        })
    }
}

/// Standard gravity [m/s²] (used by the running-resistance formula, which
/// states 9.80665 explicitly).
pub const STANDARD_GRAVITY: f64 = 9.80665;
