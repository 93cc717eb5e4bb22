//! Tyre laws: longitudinal force of a tyre on the road.
//!
//! - [`tir`]: MF-Tyre / ADAMS `.tir` property files — generic parser, typed
//!   view of what these laws use, writer.
//! - [`mf52`]: Magic Formula 5.2 pure longitudinal slip F_x0(κ, F_z)
//!   (Pacejka, *Tyre and Vehicle Dynamics*, eqs. 4.E9–4.E18), and how eq. (9)
//!   of the four-hub-motor EV paper departs from it.
//! - [`relaxation`]: transient slip with a relaxation length and low-speed
//!   terms, so slip and force behave at standstill and launch.
//! - [`rig`]: steady-state F_x(κ) sweeps at fixed loads (`emvib tyre`).
//!
//! Slip convention throughout: κ = −V_sx/|V_x|, V_sx = V_x − r_e Ω; driving
//! gives κ > 0 and F_x > 0. Property files shipped with the project live in
//! `models/tyres/`.

pub mod mf52;
pub mod relaxation;
pub mod rig;
pub mod tir;

pub use mf52::{Mf52Longitudinal, Mf52Parts};
pub use relaxation::{LowSpeed, RelaxationError, RelaxationLength, TransientSlip};
pub use rig::{RigCurve, RigError, RigSpec};
pub use tir::{Tir, TirDocument, TirError, write_tir};

#[cfg(test)]
mod shipped_file_tests {
    use super::*;
    use std::path::PathBuf;

    fn shipped() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/tyres/passenger_205_60R15.tir")
    }

    #[test]
    fn shipped_property_file_parses_and_is_complete() {
        let tir = Tir::read(&shipped()).unwrap();
        assert!(
            tir.defaulted.is_empty(),
            "every value is given: {:?}",
            tir.defaulted
        );
        assert_eq!(tir.vertical.vertical_stiffness, Some(210_000.0));
        // FNOMIN within the brief's static-load band of the 1343 kg car.
        let static_load = 1343.0 * 9.81 / 4.0;
        assert!(
            (3300.0..=4000.0).contains(&tir.vertical.fnomin),
            "{}",
            tir.vertical.fnomin
        );
        assert!(static_load > 3200.0 && static_load < 3400.0);

        let mf = Mf52Longitudinal::from_tir(&tir).unwrap();
        // Pacejka (2006) Table A3.1: mu_x = PDX1 at Fz0, K = PKX1 Fz0.
        assert!((mf.peak_friction(4000.0) - 1.210).abs() < 1e-12);
        assert!((mf.slip_stiffness(4000.0) - 21.51 * 4000.0).abs() < 1e-6);

        let length = RelaxationLength::from_tir(&tir).unwrap();
        let sigma = length.sigma(&mf, 4000.0);
        assert!(
            (sigma - 21.51 * 4000.0 / 358_066.0).abs() < 1e-12,
            "{sigma}"
        );
        // At 8 kN (df_z = 1) the carcass stiffness grows by PCFX1.
        let k8 = 8000.0 * (21.51 - 0.163) * 0.245f64.exp();
        let sigma8 = length.sigma(&mf, 8000.0);
        assert!(
            (sigma8 - k8 / (358_066.0 * 1.17504)).abs() < 1e-12,
            "{sigma8}"
        );

        // Round trip of the shipped file.
        let text = write_tir(&tir).unwrap();
        let back = Tir::parse(&text, "rt").unwrap();
        assert!(tir.same_parameters(&back));

        // The whole generic document parses too (all sections, comments).
        let raw = std::fs::read_to_string(shipped()).unwrap();
        let doc = TirDocument::parse(&raw, "shipped").unwrap();
        for s in [
            "MDI_HEADER",
            "UNITS",
            "MODEL",
            "DIMENSION",
            "VERTICAL",
            "STRUCTURAL",
            "SCALING_COEFFICIENTS",
            "LONGITUDINAL_COEFFICIENTS",
        ] {
            assert!(doc.sections.contains_key(s), "{s}");
        }
    }
}
