//! Railway vehicles on the multibody core: the `[railway]` description
//! section, the rail force elements' descriptions and their assembly, and the
//! rolling start.
//!
//! ## What lives where
//! - `[railway]` ([`RailwayDesc`]) holds the laws shared by all rail elements
//!   of a model: the wheel–rail contact law ([`crate::rail::ContactSpec`]),
//!   the linearised wheel/rail geometry ([`crate::rail::WheelRailProfileSpec`]),
//!   the track irregularity ([`crate::rail::TrackSpec`], seeded by
//!   `scenario.seed`), the traction gear mesh ([`crate::drivetrain::GearMeshSpec`]),
//!   the drive ([`crate::machines::dtc::DtcDriveConfig`]), named speed profiles
//!   ([`crate::operation::profile::SpeedProfileSpec`]) with the active one
//!   selected by `operation`, and the running resistance
//!   ([`crate::rail::ResistanceSpec`]).
//! - Elements (`[elements.NAME] type = …`): `wheel_rail`
//!   ([`crate::rail::wheel_rail`]), `gear_mesh` ([`crate::drivetrain::gear_mesh_element`]),
//!   `shaft_coupling` ([`crate::drivetrain::shaft_coupling`]), `traction_drive`
//!   ([`crate::machines::traction_drive`]) and `running_resistance`
//!   ([`crate::rail::running_resistance`]).
//! - Switches: `switches.track = false` runs on a perfect track (the
//!   irregularity is not sampled); element groups (`traction`, …) switch
//!   elements as everywhere else.
//! - Rolling start ([`rolling`]): after the static equilibrium every body gets
//!   the forward speed of `initial_speed_kmh` (or the active profile's
//!   initial speed) and every wheel, pinion and rotor the spin that rolls
//!   without slip.
//!
//! ## Track frame
//! The track is straight along world x (running direction +x), y to the left,
//! rail tops at z = 0 plus the irregularity; the distance along the track is
//! the world x coordinate of the wheel (plus `rig_speed · t` on a rolling rig,
//! where the rails move backwards under a vehicle that stays in place).

pub mod rolling;

use crate::drivetrain::GearMeshSpec;
use crate::error::{Error, Result};
use crate::machines::dtc::DtcDriveConfig;
use crate::math::*;
use crate::model::Model;
use crate::operation::profile::SpeedProfileSpec;
use crate::rail::{ContactSpec, ResistanceSpec, TrackSpec, WheelRailProfileSpec};
use indexmap::IndexMap;
use serde::Deserialize;

/// `[railway]`: laws shared by the rail elements of a model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailwayDesc {
    /// Wheel–rail contact law (Hertz normal force, Kalker creep, saturation;
    /// default: none, needed by `wheel_rail` elements).
    #[serde(default)]
    pub contact: Option<ContactSpec>,
    /// Linearised wheel/rail geometry (rolling radius, conicity, flange;
    /// default: none, needed by `wheel_rail` elements and speed-controlled
    /// drives).
    #[serde(default)]
    pub wheel_profile: Option<WheelRailProfileSpec>,
    /// Track irregularity ("orbit spectrum"), seeded by `scenario.seed`
    /// (default: none, a perfect track).
    #[serde(default)]
    pub track: Option<TrackSpec>,
    /// Length over which the irregularity fades in ahead of the foremost
    /// wheel's start position [m] (default 10; the track behind it is
    /// perfect, so the run starts from the static equilibrium).
    #[serde(default)]
    pub track_fade_in_m: Option<f64>,
    /// Node spacing of the tabulated irregularity [m] (default 0.05: 20 nodes
    /// per 1 m wavelength; cubic Hermite error below 1e-4 of the amplitude).
    #[serde(default)]
    pub track_table_step_m: Option<f64>,
    /// Rolling rig: the rails move backwards at this speed under a vehicle
    /// that stays in place [km/h] (default: none, the vehicle runs along the
    /// track).
    #[serde(default)]
    pub rig_speed_kmh: Option<f64>,
    /// Forward speed of the rolling start [km/h] (default: the initial speed
    /// of the active operation, else 0).
    #[serde(default)]
    pub initial_speed_kmh: Option<f64>,
    /// Gear mesh law of every `gear_mesh` element (default: none; needed by
    /// `gear_mesh` elements and speed-controlled drives).
    #[serde(default)]
    pub gear_mesh: Option<GearMeshSpec>,
    /// Inverter, DTC and motors of every `traction_drive` element (default:
    /// none; needed by `traction_drive` elements).
    #[serde(default)]
    pub drive: Option<DtcDriveConfig>,
    /// Name of the active entry of `operations` (default: none; needed by
    /// speed-controlled drives).
    #[serde(default)]
    pub operation: Option<String>,
    /// Named speed profiles (default: none).
    #[serde(default)]
    pub operations: IndexMap<String, SpeedProfileSpec>,
    /// Running resistance of the simulated car (default: none; needed by
    /// `running_resistance` elements).
    #[serde(default)]
    pub resistance: Option<ResistanceSpec>,
}

pub(crate) fn railway<'a>(model: &'a Model, what: &str) -> Result<&'a RailwayDesc> {
    model.desc.railway.as_ref().ok_or_else(|| {
        Error::input(
            &model.path,
            format!("{what}: rail elements need a [railway] section"),
        )
    })
}

pub(crate) fn rail_err(model: &Model, what: &str, e: impl std::fmt::Display) -> Error {
    Error::input(&model.path, format!("{what}: {e}"))
}

/// Rig speed [m/s] (0 when the vehicle runs along the track).
pub(crate) fn rig_speed(r: &RailwayDesc) -> f64 {
    r.rig_speed_kmh.unwrap_or(0.0) / 3.6
}

/// Largest speed any operation of the description reaches [m/s].
pub(crate) fn max_speed(r: &RailwayDesc) -> f64 {
    let mut v: f64 = r
        .initial_speed_kmh
        .unwrap_or(0.0)
        .max(r.rig_speed_kmh.unwrap_or(0.0));
    for p in r.operations.values() {
        use crate::operation::profile::{SegmentSpec, SpeedProfileSpec as S};
        match p {
            S::Launch { target_kmh, .. } => v = v.max(*target_kmh),
            S::Constant { speed_kmh } => v = v.max(*speed_kmh),
            S::Sequence {
                initial_kmh,
                segments,
            } => {
                v = v.max(*initial_kmh);
                for s in segments {
                    match s {
                        SegmentSpec::Accelerate { target_kmh, .. } => v = v.max(*target_kmh),
                        SegmentSpec::Cruise {
                            speed_kmh: Some(s), ..
                        } => v = v.max(*s),
                        _ => {}
                    }
                }
            }
        }
    }
    v / 3.6
}

/// The active speed profile, if any.
pub(crate) fn active_operation<'a>(
    model: &Model,
    r: &'a RailwayDesc,
    what: &str,
) -> Result<Option<&'a SpeedProfileSpec>> {
    match &r.operation {
        None => Ok(None),
        Some(name) => r.operations.get(name).map(Some).ok_or_else(|| {
            let keys: Vec<String> = r.operations.keys().cloned().collect();
            Error::input(
                &model.path,
                format!(
                    "{what}: railway.operation = '{name}' is not an entry of [railway.operations]{}",
                    crate::model::overrides::suggest(name, &keys, "railway.operations")
                ),
            )
        }),
    }
}

/// Initial forward speed of the rolling start [m/s].
pub(crate) fn initial_speed(model: &Model, r: &RailwayDesc) -> Result<f64> {
    if let Some(v) = r.initial_speed_kmh {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::input(
                &model.path,
                format!("railway.initial_speed_kmh = {v} must be finite and ≥ 0"),
            ));
        }
        return Ok(v / 3.6);
    }
    match active_operation(model, r, "railway.operation")? {
        Some(p) => {
            let prof = crate::operation::profile::SpeedProfile::new(p)
                .map_err(|e| rail_err(model, "railway.operations", e))?;
            Ok(prof.initial_speed_mps())
        }
        None => Ok(0.0),
    }
}

pub(crate) fn world_point(model: &Model, body: usize, p_b: DVec3) -> DVec3 {
    tp(&model.bodies[body].x_world_body0, p_b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// After the static equilibrium and the rolling start every wheel of the
    /// metro car rolls without lateral creep and with only the longitudinal
    /// creepage of its residual lateral offset, the drive line turns at the
    /// gear ratio and every body moves at the initial speed.
    #[test]
    fn rolling_start_rolls_without_slip() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/metro_car.toml");
        let m = Arc::new(crate::model::load(&path, &["switches.track=false".into()]).unwrap());
        let (w, eq, _) = crate::sim::prepare(m.clone(), true).unwrap();
        assert!(eq.unwrap().converged);
        let v = 59.6 / 3.6;
        let s = w.view();
        let mut out = Vec::new();
        for e in w.elements.iter().filter(|e| e.type_name() == "wheel_rail") {
            out.clear();
            e.eval_outputs(&s, &mut out);
            // Outputs: creep_x [4], creep_y [5], lateral_offset [9]. The only
            // longitudinal creepage left is the rolling-radius change λ Δy / r₀
            // of the (µm) offset at which the rest spring holds the wheel.
            let (cx, cy, dy) = (out[4], out[5], out[9]);
            assert!(dy.abs() < 1e-4, "{}: offset {dy}", e.name());
            // (creepages are divided by √(V² + v_ε²), v_ε = 0.5 m/s.)
            let vd = (v * v + 0.25f64).sqrt();
            let expect = 0.15 * dy.abs() / 0.423 * v / vd;
            assert!((cx.abs() - expect).abs() < 1e-9, "{}: {out:?}", e.name());
            assert!(cy.abs() < 1e-9, "{}: {out:?}", e.name());
        }
        for b in 1..m.bodies.len() {
            assert!((w.body_states()[b].linvel.x - v).abs() < 1e-9);
        }
        let rotor = m.resolve_joint("rotor_1_bearing", "test").unwrap();
        let ratio = 101.0 / 16.0;
        assert!((w.joint_states()[rotor].qd[0] - ratio * v / 0.423).abs() < 1e-6);
    }

    #[test]
    fn element_tables_parse_with_their_tag() {
        let t = r#"
[a]
type = "wheel_rail"
wheel = "w"
centre = [0.0, 0.7465, 0.0]
side = "left"
[b]
type = "traction_drive"
rotor_joints = ["r1", "r2"]
reference = { type = "torque", torque_nm = 600.0 }
"#;
        let m: IndexMap<String, crate::force::registry::ElementDesc> = toml::from_str(t).unwrap();
        assert_eq!(m["a"].type_name(), "wheel_rail");
        assert_eq!(m["b"].type_name(), "traction_drive");
        // Unknown keys are rejected inside the newtype variants.
        let bad = t.replace("side = \"left\"", "side = \"left\"\nsidee = 1");
        let e = toml::from_str::<IndexMap<String, crate::force::registry::ElementDesc>>(&bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sidee"), "{e}");
    }
}
