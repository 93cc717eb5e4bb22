//! The TOML description file: what URDF cannot say.
//!
//! Every struct denies unknown keys; optional keys and their defaults are
//! documented on the field. Paths are relative to the description file.
//! Units are SI unless the key says otherwise (`_hz`, `_kmh`, `_deg`).
//!
//! A link named `"world"` in an element, sensor or loop means the fixed ground.

use indexmap::IndexMap;
use serde::Deserialize;

/// Top level of a description file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    pub model: ModelSection,
    /// Force elements by name (default: none).
    #[serde(default)]
    pub elements: IndexMap<String, ElementDesc>,
    /// Loop-closing joints by name (default: none).
    #[serde(default)]
    pub loops: IndexMap<String, LoopDesc>,
    /// Sensors by name (default: none).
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
    pub driver: Option<DriverDesc>,
    /// Drive shared by every `hub_motor` without a `drive` of its own
    /// ([`crate::machines::hub_pmsm::SharedDriveDesc`]; default: none).
    #[serde(default)]
    pub drive: Option<crate::machines::hub_pmsm::SharedDriveDesc>,
    /// Time–frequency maps of recorded channels written after a run
    /// ([`crate::record::spectrogram::SpectrogramDesc`]; default: none).
    #[serde(default)]
    pub spectrograms: Vec<crate::record::spectrogram::SpectrogramDesc>,
    /// Base description this file extends (resolved by
    /// [`crate::model::load`]: tables merge key by key, a table with a
    /// `type` and every other value replace; default: none).
    #[serde(default)]
    pub extends: Option<String>,
    pub scenario: ScenarioDesc,
}

/// `[driver]`: target speed profile + PI speed controller with feed-forward
/// ([`crate::operation::profile`]); see [`crate::road::driver`].
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverDesc {
    /// Link whose forward (world x) velocity is the measured vehicle speed.
    pub speed_link: String,
    /// Target speed profile (`launch`, `constant`, `sequence`).
    pub profile: crate::operation::profile::SpeedProfileSpec,
    /// PI gains and force limits.
    pub controller: crate::operation::profile::SpeedControllerSpec,
    /// Translational mass of the feed-forward `m a*` [kg] (vehicle mass plus
    /// the rotating inertia as Σ I/r²).
    pub mass_kg: f64,
    /// Name of an `air_resistance` element whose road load enters the
    /// feed-forward (default: none, the integrator takes it up).
    #[serde(default)]
    pub road_load_from: Option<String>,
    /// Radius converting the force demand into wheel torque, T = F r / n [m].
    pub wheel_radius_m: f64,
    /// `signal` inputs receiving the torque demand of each driven wheel [N m]
    /// (the force demand is split equally).
    pub torque_inputs: Vec<String>,
    /// `signal` input receiving the target speed [m/s] (default: none).
    #[serde(default)]
    pub target_speed_input: Option<String>,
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

/// A force element (`type = "…"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ElementDesc {
    /// Linear spring-damper along the line between two points.
    SpringDamper {
        link1: String,
        /// Point in `link1`'s frame [m].
        point1: [f64; 3],
        link2: String,
        point2: [f64; 3],
        /// [N/m]
        stiffness: f64,
        /// [N s/m]
        damping: f64,
        /// Unstretched length [m]; give this or `preload`.
        #[serde(default)]
        free_length: Option<f64>,
        /// Tension [N] at the URDF pose (negative = compression); give this or `free_length`.
        #[serde(default)]
        preload: Option<f64>,
        /// Group name for `[switches]` (default: none).
        #[serde(default)]
        group: Option<String>,
    },
    /// Spring-damper on a 1-DOF joint coordinate q:
    /// `Q = preload − stiffness·q − damping·q̇` (N or N m, +axis).
    JointSpring {
        joint: String,
        stiffness: f64,
        damping: f64,
        /// Generalized force at q = 0 (the URDF pose) [N or N m].
        preload: f64,
        #[serde(default)]
        group: Option<String>,
    },
    /// 6-DOF linear bushing between two link frames.
    Bushing {
        link1: String,
        link2: String,
        /// Bushing frame origin in `link1`'s frame [m]; at the URDF pose the
        /// frame is attached to `link2` where it coincides (no preload).
        origin: [f64; 3],
        /// Bushing frame orientation in `link1`'s frame, roll–pitch–yaw [rad]
        /// (default: `[0, 0, 0]`).
        #[serde(default)]
        rpy: Option<[f64; 3]>,
        /// Translational stiffness along the bushing axes [N/m].
        stiffness: [f64; 3],
        /// [N s/m]
        damping: [f64; 3],
        /// Rotational stiffness about the bushing axes [N m/rad].
        rot_stiffness: [f64; 3],
        /// [N m s/rad]
        rot_damping: [f64; 3],
        /// Force on `link2` at the URDF pose, in bushing axes [N], so that
        /// a loaded URDF pose is a static equilibrium (default: `[0, 0, 0]`).
        #[serde(default)]
        preload: Option<[f64; 3]>,
        #[serde(default)]
        group: Option<String>,
    },
    /// Vertical point-contact tyre: `F_z = max(0, k·δ + c·δ̇)` with
    /// `δ = road height + radius − wheel-centre height` (lift-off: no pull).
    PointTyre {
        wheel: String,
        /// Wheel centre in the wheel link frame [m].
        centre: [f64; 3],
        /// Unloaded radius [m].
        radius: f64,
        /// [N/m]
        stiffness: f64,
        /// [N s/m]
        damping: f64,
        #[serde(default)]
        group: Option<String>,
    },
    /// Three-direction linear tyre from the rim to the road: vertical at the
    /// lowest point of the wheel from the road height of its slot (lift-off
    /// optional), longitudinal and lateral from the rim's URDF-pose contact
    /// point to a ground anchor (see [`crate::road::three_axis_tyre`]).
    ThreeAxisTyre {
        rim: String,
        /// Wheel centre in the rim link frame [m].
        centre: [f64; 3],
        /// Spin axis in the rim link frame.
        axis: [f64; 3],
        /// Unloaded radius [m].
        radius: f64,
        /// Vertical (radial) stiffness [N/m].
        radial_stiffness: f64,
        /// Lateral (world y) stiffness [N/m].
        lateral_stiffness: f64,
        /// Longitudinal (circumferential, world x) stiffness [N/m].
        circumferential_stiffness: f64,
        /// [N s/m]
        radial_damping: f64,
        lateral_damping: f64,
        circumferential_damping: f64,
        /// `true`: no pull and no horizontal grip while the point is above the road.
        lift_off: bool,
        /// Friction coefficient μ limiting the horizontal force to μ F_z (the
        /// anchor slides beyond it); default: no limit.
        #[serde(default)]
        friction: Option<f64>,
        #[serde(default)]
        group: Option<String>,
    },
    /// Magic Formula 5.2 tyre (pure longitudinal slip, transient slip) with a
    /// vertical spring-damper and lift-off, on a wheel (rotor) body; see
    /// [`crate::road::magic_formula`].
    MagicFormula {
        wheel: String,
        /// Wheel centre in the wheel link frame [m].
        centre: [f64; 3],
        /// Spin axis in the wheel link frame (default `[0, 1, 0]`).
        #[serde(default)]
        axle: Option<[f64; 3]>,
        /// `.tir` property file, relative to this description.
        tir: String,
        /// Effective rolling radius r_e of the slip [m].
        rolling_radius: f64,
        /// Unloaded radius R₀ [m] (default: the file's UNLOADED_RADIUS).
        #[serde(default)]
        unloaded_radius: Option<f64>,
        /// Vertical stiffness [N/m] (default: the file's VERTICAL_STIFFNESS,
        /// required when the file has none).
        #[serde(default)]
        vertical_stiffness: Option<f64>,
        /// Vertical damping [N s/m] (default: the file's VERTICAL_DAMPING, else 0).
        #[serde(default)]
        vertical_damping: Option<f64>,
        /// Low-speed terms of the transient slip (`v_low`, `k_vlow0`, `v_rest`).
        low_speed: crate::road::tyre::LowSpeed,
        #[serde(default)]
        group: Option<String>,
    },
    /// Rotor bearing: radial, axial and tilt spring-dampers between a stator
    /// and a rotor, spin free; see [`crate::machines::bearing`].
    Bearing {
        stator: String,
        rotor: String,
        /// Bearing centre in the stator link frame [m] (concentric at the URDF pose).
        origin: [f64; 3],
        /// Spin axis in the stator link frame.
        axis: [f64; 3],
        /// [N/m], [N s/m]
        radial_stiffness: f64,
        radial_damping: f64,
        /// [N/m], [N s/m]
        axial_stiffness: f64,
        axial_damping: f64,
        /// [N m/rad], [N m s/rad]
        tilt_stiffness: f64,
        tilt_damping: f64,
        #[serde(default)]
        group: Option<String>,
    },
    /// Hub motor: drive torque on the rotor about the axis, reaction on the
    /// stator; see [`crate::machines::hub_motor`].
    HubMotor {
        stator: String,
        rotor: String,
        /// Spin axis in the stator link frame (positive torque drives forward).
        axis: [f64; 3],
        /// `signal` input carrying the torque demand [N m].
        demand: String,
        /// The drive (`type = "ideal_lag"`, `"pmsm"`); default: the shared
        /// `[drive]` table.
        #[serde(default)]
        drive: Option<crate::machines::hub::HubDriveSpec>,
        /// Unbalanced magnetic force of the air gap
        /// ([`crate::machines::hub_umf::UmfSpec`]; needs a PMSM `drive`);
        /// default: none (with the shared `[drive]`: its `umf`/`airgap`).
        #[serde(default)]
        umf: Option<crate::machines::hub_umf::UmfSpec>,
        #[serde(default)]
        group: Option<String>,
    },
    /// Air (and optional rolling) resistance on a link; see
    /// [`crate::road::air_resistance`].
    AirResistance {
        link: String,
        /// Point of action in the link frame [m].
        point: [f64; 3],
        drag_coefficient: f64,
        frontal_area_m2: f64,
        /// [kg/m³] (default 25.92/21.15 ≈ 1.2255, the EV paper's eq. 1).
        #[serde(default)]
        air_density_kg_per_m3: Option<f64>,
        /// Rolling resistance coefficient f_r (default 0: none).
        #[serde(default)]
        rolling_coefficient: Option<f64>,
        /// Mass of the rolling resistance f_r m g [kg] (default: the model's total mass).
        #[serde(default)]
        rolling_mass_kg: Option<f64>,
        #[serde(default)]
        group: Option<String>,
    },
    /// One wheel on its rail (see [`crate::rail::wheel_rail`]).
    WheelRail(crate::rail::vehicle::WheelRailDesc),
    /// Pinion–gear mesh (see [`crate::drivetrain::gear_mesh_element`]).
    GearMesh(crate::rail::vehicle::GearMeshDesc),
    /// Torsional coupling between two shafts (see [`crate::drivetrain::shaft_coupling`]).
    ShaftCoupling(crate::rail::vehicle::ShaftCouplingDesc),
    /// Inverter with DTC and its motors (see [`crate::machines::traction_drive`]).
    TractionDrive(crate::rail::vehicle::TractionDriveDesc),
    /// Running resistance on the car body (see [`crate::rail::running_resistance`]).
    RunningResistance(crate::rail::vehicle::RunningResistanceDesc),
}

impl ElementDesc {
    pub fn type_name(&self) -> &'static str {
        match self {
            ElementDesc::SpringDamper { .. } => "spring_damper",
            ElementDesc::JointSpring { .. } => "joint_spring",
            ElementDesc::Bushing { .. } => "bushing",
            ElementDesc::PointTyre { .. } => "point_tyre",
            ElementDesc::ThreeAxisTyre { .. } => "three_axis_tyre",
            ElementDesc::MagicFormula { .. } => "magic_formula",
            ElementDesc::Bearing { .. } => "bearing",
            ElementDesc::HubMotor { .. } => "hub_motor",
            ElementDesc::AirResistance { .. } => "air_resistance",
            ElementDesc::WheelRail(_) => "wheel_rail",
            ElementDesc::GearMesh(_) => "gear_mesh",
            ElementDesc::ShaftCoupling(_) => "shaft_coupling",
            ElementDesc::TractionDrive(_) => "traction_drive",
            ElementDesc::RunningResistance(_) => "running_resistance",
        }
    }
    pub fn group(&self) -> Option<&str> {
        match self {
            ElementDesc::SpringDamper { group, .. }
            | ElementDesc::JointSpring { group, .. }
            | ElementDesc::Bushing { group, .. }
            | ElementDesc::PointTyre { group, .. }
            | ElementDesc::ThreeAxisTyre { group, .. }
            | ElementDesc::MagicFormula { group, .. }
            | ElementDesc::Bearing { group, .. }
            | ElementDesc::HubMotor { group, .. }
            | ElementDesc::AirResistance { group, .. } => group.as_deref(),
            ElementDesc::WheelRail(e) => e.group.as_deref(),
            ElementDesc::GearMesh(e) => e.group.as_deref(),
            ElementDesc::ShaftCoupling(e) => e.group.as_deref(),
            ElementDesc::TractionDrive(e) => e.group.as_deref(),
            ElementDesc::RunningResistance(e) => e.group.as_deref(),
        }
    }
    /// Files the element reads (relative to the description).
    pub fn files(&self) -> Vec<&str> {
        match self {
            ElementDesc::MagicFormula { tir, .. } => vec![tir.as_str()],
            _ => Vec::new(),
        }
    }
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

/// Which components a vector sensor records.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Components {
    X,
    Y,
    Z,
    Xyz,
}

impl Components {
    pub fn indices(self) -> &'static [usize] {
        match self {
            Components::X => &[0],
            Components::Y => &[1],
            Components::Z => &[2],
            Components::Xyz => &[0, 1, 2],
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Axes {
    /// World axes.
    World,
    /// The link's own axes.
    Link,
}

/// A sensor (`type = "…"`). `rate_hz` defaults to `scenario.output_rate_hz`;
/// a rate below the step rate is anti-alias filtered before decimation.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SensorDesc {
    PointPosition {
        link: String,
        point: [f64; 3],
        axes: Axes,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    PointVelocity {
        link: String,
        point: [f64; 3],
        axes: Axes,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    PointAcceleration {
        link: String,
        point: [f64; 3],
        axes: Axes,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    AngularVelocity {
        link: String,
        axes: Axes,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    AngularAcceleration {
        link: String,
        axes: Axes,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    /// Orientation of a link as roll, pitch, yaw [rad] (x, y, z components).
    Orientation {
        link: String,
        components: Components,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    JointPosition {
        joint: String,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    JointVelocity {
        joint: String,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    /// Displacement of point 2 relative to point 1 in world axes, measured
    /// from the URDF pose (x, y, z), or the change of their distance.
    RelativeDisplacement {
        link1: String,
        point1: [f64; 3],
        link2: String,
        point2: [f64; 3],
        components: RelComponents,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    /// Output channels of a force element (default: all of its channels).
    Element {
        element: String,
        #[serde(default)]
        outputs: Option<Vec<String>>,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
    /// A named input's current value (e.g. the road height under a tyre).
    Input {
        input: String,
        #[serde(default)]
        rate_hz: Option<f64>,
    },
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RelComponents {
    X,
    Y,
    Z,
    Xyz,
    Distance,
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
