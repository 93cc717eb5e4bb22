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

/// Forward FFT of `buf`, each bin with its signed index (`k − n` above
/// `n/2`); for the spectra of the tests.
#[cfg(test)]
pub(crate) fn signed_fft(
    mut buf: Vec<num_complex::Complex64>,
) -> Vec<(i64, num_complex::Complex64)> {
    let n = buf.len();
    rustfft::FftPlanner::new()
        .plan_fft_forward(n)
        .process(&mut buf);
    buf.into_iter()
        .enumerate()
        .map(|(k, c)| {
            let kk = if k <= n / 2 {
                k as i64
            } else {
                k as i64 - n as i64
            };
            (kk, c)
        })
        .collect()
}
