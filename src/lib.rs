//! # emvib — electro-mechanical vehicle vibration
//!
//! A deterministic f64 simulator of how electric drives and road or track
//! roughness shake a vehicle: multibody vehicles on `rapier3d-f64`, described by
//! URDF (structure, inertia, joints) plus a TOML description (force elements,
//! drives, excitation, sensors, scenario).
//!
//! ## Conventions
//! - **Units**: SI everywhere inside (m, kg, s, N, rad, A, V, Wb). A file field in
//!   other units says so in its key (`speed_kmh`, `camber_deg`).
//! - **Axes** (ISO 8855): x forward, y left, z up; gravity along −z.
//! - **Names**: points `p_wa` (position of A in frame W), velocities `v_wb`,
//!   forces `f_b_w` (force on B in W axes).
//! - **Determinism**: every random input is drawn from a seeded ChaCha stream;
//!   the same seed gives the same bits.
//!
//! ## Pipeline
//! ```text
//! urdf/*.urdf + models/*.toml ──load/validate──> Model (constant)
//!     Model ──assemble──> World (rapier sets + element and drive states)
//!     World::step: drives advance → elements evaluate (pure) → wrenches applied
//!                  → rapier step → sensors sampled → recorder
//!     World ──linearize──> (M, C, K, B) / (A, B, C, D) ──> modal, FRF
//! ```
//!
//! Module map: [`model`] (URDF + description loading, overrides, validation),
//! [`world`] (assembly on rapier, stepping, equilibrium, state access),
//! [`force`] (force elements), [`drive`] (electric drives), [`excitation`]
//! (road, track, speed profiles), [`tyre`] (tyre laws), [`rail`] (wheel–rail
//! laws), [`linear`] (linearization, modal, FRF), [`signal`] (spectra, metrics),
//! [`record`] (rerun, CSV, plots).

// Numeric code: `!(x > 0.0)` is the deliberate NaN-rejecting form of a
// positivity check, matrix loops index several arrays at once, and physics
// kernels take their state explicitly.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::needless_range_loop,
    clippy::too_many_arguments
)]

pub mod analysis;
pub mod cli;
pub mod drivetrain;
pub mod error;
pub mod force;
pub mod linear;
pub mod machines;
pub mod math;
pub mod model;
pub mod operation;
pub mod rail;
pub mod record;
pub mod road;
pub mod sensor;
pub mod signal;
pub mod sim;
pub mod sweep;
pub mod world;
