//! Electric drives: PMSM with field-oriented control, SVPWM with variable
//! switching frequency and dead time; induction motor with direct torque
//! control; air-gap field and unbalanced magnetic forces.

pub mod controllers;
pub mod em_orders;
pub mod hub;
pub mod hub_pmsm;
pub mod transforms;

// PMSM drive electrics.
pub mod foc;
pub mod inverter;
pub mod pmsm;
pub mod svpwm;
pub mod switching;

// Air-gap field, Maxwell stress, unbalanced magnetic force.
pub mod airgap;

// Induction motor and direct torque control.
pub mod dtc;
pub mod induction;
