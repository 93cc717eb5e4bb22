//! Electric machines and drives: PMSM with field-oriented control, SVPWM with
//! variable switching frequency and dead time; induction motor with direct
//! torque control; air-gap field and unbalanced magnetic forces; and the
//! force elements that put them into a vehicle (hub motor with its air-gap
//! UMF, rotor bearing, traction drive).

pub mod controllers;
pub mod em_orders;
pub mod hub;
pub mod hub_drive;
pub mod hub_pmsm;
pub mod transforms;

// PMSM drive electrics.
pub mod foc;
pub mod inverter;
pub mod pmsm;
pub mod pmsm_machine;
pub mod svpwm;
pub mod switching;

// Air-gap field, Maxwell stress, unbalanced magnetic force.
pub mod airgap;

// Induction motor and direct torque control.
pub mod dtc;
pub mod induction;

// Force elements of the machines.
pub mod bearing;
pub mod hub_motor;
pub mod hub_umf;
pub mod traction_drive;
