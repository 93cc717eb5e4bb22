//! The TOML description file: what URDF cannot say.
//!
//! Every struct denies unknown keys; optional keys and their defaults are
//! documented on the field. Paths are relative to the description file.
//! Units are SI unless the key says otherwise (`_hz`, `_kmh`, `_deg`).
//!
//! A link named `"world"` in an element, sensor or loop means the fixed ground.

use indexmap::IndexMap;
use serde::Deserialize;

pub use crate::sensor::{Axes, Components, RelComponents, SensorDesc};

/// Top level of a description file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    pub model: ModelSection,
    /// Force elements by name, each a table dispatched on its `type` to a
    /// registered kind ([`crate::force::registry::KINDS`]); every kind takes
    /// an optional `group = "…"` for `[switches]` (default: none).
    #[serde(default)]
    pub elements: IndexMap<String, crate::force::registry::ElementDesc>,
    /// Loop-closing joints by name (default: none).
    #[serde(default)]
    pub loops: IndexMap<String, LoopDesc>,
    /// Sensors by name ([`crate::sensor::SensorDesc`]; default: none).
    #[serde(default)]
    pub sensors: IndexMap<String, SensorDesc>,
    /// Named inputs for linearization, FRF and scenario excitation (default: none).
    #[serde(default)]
    pub inputs: IndexMap<String, InputDesc>,
    /// Road under the tyres (default: flat road at z = 0, standing vehicle).
    #[serde(default)]
    pub road: Option<RoadDesc>,
    /// Railway laws shared by rail elements (see [`crate::rail::vehicle`]; default: none).
    #[serde(default)]
    pub railway: Option<crate::rail::vehicle::RailwayDesc>,
    /// Spectra and spectrograms computed after a run (see [`crate::analysis`]; default: none).
    #[serde(default)]
    pub analysis: Option<crate::analysis::AnalysisDesc>,
    /// Ablation switches: `road`, `track` (rail irregularity), an element type (`point_tyre`, …) or an
    /// element `group`, each `true`/`false` (default: everything on).
    #[serde(default)]
    pub switches: IndexMap<String, bool>,
    /// Longitudinal driver: speed profile and controller writing wheel
    /// torque demands into `signal` inputs once per step (default: none).
    #[serde(default)]
    pub driver: Option<crate::road::driver::DriverDesc>,
    /// Drive shared by every `hub_motor` without a `drive` of its own
    /// ([`crate::machines::hub_pmsm::SharedDriveDesc`]; default: none).
    #[serde(default)]
    pub drive: Option<crate::machines::hub_pmsm::SharedDriveDesc>,
    /// The former `[[spectrograms]]` maps, now `[analysis.spectrograms.NAME]`:
    /// read only to refuse them with the migration (see [`crate::analysis`]).
    #[serde(default)]
    pub spectrograms: Option<toml::Value>,
    /// Base description this file extends (resolved by
    /// [`crate::model::load`]: tables merge key by key, a table with a
    /// `type` and every other value replace; default: none).
    #[serde(default)]
    pub extends: Option<String>,
    pub scenario: ScenarioDesc,
}

/// `[model]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    pub name: String,
    /// URDF file, relative to this description.
    pub urdf: String,
    /// `floating`: the URDF root link is a free body (6 DOF);
    /// `fixed`: it is welded to the world at its URDF pose.
    pub root: RootMode,
    /// Gravity vector [m/s²], e.g. `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// Free text shown by `emvib check` (default: none).
    #[serde(default)]
    pub notes: Option<String>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RootMode {
    Floating,
    Fixed,
}

/// A loop-closing joint, built as a rapier impulse joint between two links.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopDesc {
    pub link1: String,
    pub link2: String,
    /// Joint point in `link1`'s frame [m]; `link2`'s anchor is the same world
    /// point at the URDF pose.
    pub anchor: [f64; 3],
    /// `spherical`, `revolute`, `prismatic`, `fixed` or `universal`.
    pub kind: LoopKind,
    /// Joint axis in `link1`'s frame (revolute, prismatic; for universal the
    /// first of the two free rotation axes). Required for those kinds.
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// Second free rotation axis of a universal joint, in `link1`'s frame.
    #[serde(default)]
    pub axis2: Option<[f64; 3]>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LoopKind {
    Spherical,
    Revolute,
    Prismatic,
    Fixed,
    Universal,
}

/// A named input (`type = "…"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum InputDesc {
    /// Force [N] at a point of a link along a world direction.
    Force {
        link: String,
        point: [f64; 3],
        direction: [f64; 3],
    },
    /// Torque [N m] on a link about a world direction.
    Torque { link: String, direction: [f64; 3] },
    /// Motor torque [N m]: `+u·n` on `rotor`, `−u·n` on `stator`, with `n` a
    /// direction fixed in the stator link's frame (the axle).
    MotorTorque {
        rotor: String,
        stator: String,
        axis: [f64; 3],
    },
    /// Road height [m] added under a tyre element.
    Road { tyre: String },
    /// Prescribed motion of a free body's centre of mass along a world
    /// direction; an acceleration input [m/s²]. `others`: what the body's
    /// other five DOF do (`"held"`, the default: the body moves
    /// kinematically; `"free"`: they move under the forces on the body, as a
    /// motion on one DOF in ADAMS does). `fixed`: links held still meanwhile.
    PrescribedMotion {
        link: String,
        direction: [f64; 3],
        #[serde(default)]
        others: PrescribedOthers,
        /// Links of free bodies held at their current pose while this input
        /// drives the model (e.g. the excited wheel's rim and tyre "fixed to
        /// the ground", as in the six-by-six paper's transmissibility test);
        /// empty by default.
        #[serde(default)]
        fixed: Vec<String>,
    },
    /// A named value with no action of its own, read by elements (e.g. a
    /// hub motor's torque demand [N m]) and written by the `[driver]` or a
    /// scenario excitation.
    Signal {},
}

/// The other five DOF of a body with prescribed motion along one direction.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PrescribedOthers {
    /// Held: the body moves kinematically (rapier kinematic body).
    #[default]
    Held,
    /// Free: only the centre of mass along the direction is prescribed; the
    /// reaction is a force along it through the centre of mass.
    Free,
}

/// `[road]`: the profile under the tyres and how fast it passes.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadDesc {
    /// Road profile (see [`crate::road::profile::RoadSpec`]).
    pub profile: crate::road::profile::RoadSpec,
    /// Constant speed at which the road passes under a vehicle that does not
    /// travel (a rolling-road rig) [km/h]; give this or `vehicle_link`.
    #[serde(default)]
    pub speed_kmh: Option<f64>,
    /// Link whose forward (x) speed advances the road; give this or `speed_kmh`.
    #[serde(default)]
    pub vehicle_link: Option<String>,
}

/// `[scenario]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioDesc {
    /// Simulated time [s].
    pub duration: f64,
    /// Fixed step [s].
    pub dt: f64,
    /// Default sensor output rate [Hz].
    pub output_rate_hz: f64,
    /// Rate of 3D transforms in the recording [Hz].
    pub display_rate_hz: f64,
    /// Start from static equilibrium (`true`) or from the URDF pose.
    pub equilibrium: bool,
    /// Seed of every random input.
    pub seed: u64,
    /// rapier substeps per step (default 1).
    #[serde(default)]
    pub substeps: Option<usize>,
    /// Projected Gauss–Seidel iterations per substep of rapier's joint
    /// (loop-closure) solver (default 1, rapier's default); more iterations
    /// keep the loop gap smaller where loops are coupled.
    #[serde(default)]
    pub pgs_iterations: Option<usize>,
    /// Initial offsets from the start state (default: none).
    #[serde(default)]
    pub initial: Option<InitialDesc>,
    /// Signal driving a named input during the run (default: none).
    #[serde(default)]
    pub excitation: Option<ExcitationDesc>,
}

/// `[scenario.initial]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialDesc {
    /// Joint coordinate offsets [m or rad] by joint name (default: none).
    #[serde(default)]
    pub joint_positions: IndexMap<String, f64>,
    /// Joint velocities [m/s or rad/s] by joint name (default: none).
    #[serde(default)]
    pub joint_velocities: IndexMap<String, f64>,
    /// Linear velocity [m/s, world] of a free body's centre of mass, by link (default: none).
    #[serde(default)]
    pub linear_velocities: IndexMap<String, [f64; 3]>,
    /// Angular velocity [rad/s, world] of a free body, by link (default: none).
    #[serde(default)]
    pub angular_velocities: IndexMap<String, [f64; 3]>,
}

/// `[scenario.excitation]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationDesc {
    /// Name of an entry in `[inputs]`.
    pub input: String,
    pub signal: SignalDesc,
}

/// Excitation signal.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalDesc {
    Sine {
        amplitude: f64,
        frequency_hz: f64,
    },
    /// Band-limited Gaussian noise with flat spectrum between the two
    /// frequencies and the given RMS.
    Random {
        rms: f64,
        f_low_hz: f64,
        f_high_hz: f64,
    },
    /// Linear sweep of constant amplitude.
    Sweep {
        amplitude: f64,
        f_start_hz: f64,
        f_end_hz: f64,
    },
}
