//! Road vehicles: road roughness profiles ([`profile`]: ISO 8608, the EV
//! paper's four-wheel model, CSV, test roads), tyre laws ([`tyre`]: `.tir`,
//! MF 5.2, relaxation, rig), the tyre force elements ([`magic_formula`],
//! [`point_tyre`], [`three_axis_tyre`]), air resistance
//! ([`air_resistance`]) and the longitudinal driver ([`driver`]).
pub mod air_resistance;
pub mod driver;
pub mod magic_formula;
pub mod point_tyre;
pub mod profile;
pub mod three_axis_tyre;
pub mod tyre;
