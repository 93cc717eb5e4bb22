//! Sensors: named scalar channels sampled from the world after every step,
//! anti-alias filtered and decimated to each sensor's rate, each with its
//! unit (SI; `1` for dimensionless).
//!
//! **Time axis.** Every channel's outputs lie on the grid `t_k = k M dt`
//! (`M` the channel's decimation factor) from `t = 0` to the last simulated
//! instant, with the filter delay compensated: the decimator
//! ([`crate::signal::decimate::Decimator`], linear-phase FIR of group delay
//! `D` steps) is primed with the start state as its past, its output phase is
//! aligned so that outputs fall on the grid, and at the end of a run (also a
//! failed or interrupted one) [`SensorSet::flush`] feeds the last state `D`
//! more times, as if the signal held its last value, so the final outputs up
//! to the last instant are written. A one-sided signal (a contact force
//! `≥ 0`) keeps its sign within the filter's documented ripple
//! ([`crate::signal::decimate::Decimator::sign_ripple`]).
//!
//! Point and angular accelerations are the velocity change over the step
//! divided by dt: exactly the acceleration the integrator applied over
//! [t − dt, t] (forces evaluated at t − dt). Relative displacements are
//! measured from the URDF pose.

use crate::error::{Error, Result};
use crate::force::{BodyState, StateView};
use crate::math::*;
use crate::signal::decimate::Decimator;
use crate::world::World;
use serde::Deserialize;

/// Where a vector sensor reads: the body, the link's rotation in it, the
/// axes and the components recorded.
#[derive(Clone, Copy, Debug)]
struct Frame {
    body: usize,
    rot_bl: DQuat,
    axes: Axes,
    comps: Components,
}

impl Frame {
    /// Writes the recorded components of `v` (world axes), in the frame's
    /// axes at body state `b`.
    fn pick(&self, b: &BodyState, v: DVec3, out: &mut [f64]) {
        pick(
            to_axes(v, b.pose.rotation, self.rot_bl, self.axes),
            self.comps,
            out,
        );
    }
}

#[derive(Clone, Debug)]
enum Kind {
    Pos {
        at: Frame,
        p_b: DVec3,
    },
    Vel {
        at: Frame,
        p_b: DVec3,
    },
    Acc {
        at: Frame,
        p_b: DVec3,
        prev: Option<DVec3>,
    },
    AngVel {
        at: Frame,
    },
    AngAcc {
        at: Frame,
        prev: Option<DVec3>,
    },
    Orient {
        body: usize,
        rot_bl: DQuat,
        comps: Components,
    },
    JointPos {
        joint: usize,
    },
    JointVel {
        joint: usize,
    },
    Rel {
        a: (usize, DVec3),
        b: (usize, DVec3),
        d0: DVec3,
        comps: RelComponents,
    },
    Element {
        element: usize,
        idx: Vec<usize>,
    },
    Input {
        input: usize,
    },
}

struct Sensor {
    kind: Kind,
    n_channels: usize,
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

/// A sensor at a point of a link (`point_position`, `point_velocity`,
/// `point_acceleration`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSensor {
    pub link: String,
    /// Point in the link frame [m].
    pub point: [f64; 3],
    pub axes: Axes,
    pub components: Components,
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// A sensor of a link's rotation (`angular_velocity`, `angular_acceleration`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSensor {
    pub link: String,
    pub axes: Axes,
    pub components: Components,
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// A sensor (`type = "…"`). `rate_hz` defaults to `scenario.output_rate_hz`;
/// a rate below the step rate is anti-alias filtered before decimation.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SensorDesc {
    PointPosition(PointSensor),
    PointVelocity(PointSensor),
    PointAcceleration(PointSensor),
    AngularVelocity(LinkSensor),
    AngularAcceleration(LinkSensor),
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

/// One output channel.
#[derive(Clone, Debug)]
pub struct Channel {
    pub name: String,
    /// Sensor name.
    pub sensor: String,
    /// Unit (SI; `1` for dimensionless).
    pub unit: &'static str,
    pub rate_hz: f64,
    pub decimation: usize,
    /// The sensor measures body or joint motion (not an element output or an
    /// input); used to lay out recordings ([`crate::record::layout`]).
    pub motion: bool,
}

/// Unit of an element output from its name (trailing `_<index>` ignored),
/// for elements that do not declare theirs
/// ([`crate::force::ForceElement::output_units`]): forces `N`, moments
/// `N·m`, displacements and eccentricities `m`, angles `rad`, currents `A`,
/// frequencies `Hz`, slips and ratios `1`. `""` when the name is not known.
pub fn unit_by_name(name: &str) -> &'static str {
    let base = match name.rsplit_once('_') {
        Some((b, i)) if !i.is_empty() && i.chars().all(|c| c.is_ascii_digit()) => b,
        _ => name,
    };
    match base {
        "fx" | "fy" | "fz" | "force" | "tension" | "normal" | "longitudinal" | "lateral"
        | "flange" | "umf_stator_x" | "umf_stator_z" | "umf_rotor_x" | "umf_rotor_z" => "N",
        "torque" | "torque_end" | "demand" | "tx" | "ty" | "tz" | "spin_moment"
        | "torque_maxwell" | "pinion_torque" | "gear_torque" => "N·m",
        "length" | "deflection" | "dx" | "dy" | "dz" | "ex" | "ey" | "ez" | "e_radial"
        | "ez_dyn" | "road_z" | "rail_z" | "penetration" | "lateral_offset" | "rolling_radius"
        | "carcass_u" | "ecc" | "transmission_error" => "m",
        "tilt" | "twist" | "theta_m" | "mesh_phase" => "rad",
        "omega" | "omega_m" | "twist_rate" => "rad/s",
        "vx" | "wheel_speed" | "speed" => "m/s",
        "i_a" | "i_b" | "i_c" | "i_d" | "i_q" | "i_q_ref" => "A",
        "f_s" | "f_c" | "mesh_frequency" => "Hz",
        "speed_rpm" => "rpm",
        "speed_kmh" => "km/h",
        "flux_s" | "flux_r" => "Wb",
        "power" => "W",
        "stiffness" => "N/m",
        "kappa" | "slip" | "creep_x" | "creep_y" | "saturation" | "eps" | "efficiency" => "1",
        "creep_spin" => "1/m",
        _ => "",
    }
}

fn joint_units(kind: crate::model::urdf::JointKind) -> (&'static str, &'static str) {
    use crate::model::urdf::JointKind as J;
    match kind {
        J::Prismatic | J::Planar => ("m", "m/s"),
        _ => ("rad", "rad/s"),
    }
}

/// All sensors of a model.
pub struct SensorSet {
    sensors: Vec<Sensor>,
    pub channels: Vec<Channel>,
    decimators: Vec<Decimator>,
    raw: Vec<f64>,
    scratch: Vec<f64>,
    dt: f64,
    /// Decimators hold the first sample as their past (set on the first `sample`).
    primed: bool,
    /// Raw samples pushed through the decimators (index of the next one).
    pushed: u64,
    /// Group delay of each channel's decimator [steps].
    delay_steps: Vec<u64>,
    flushed: bool,
    /// Outputs on the grid k·M·dt from t = 0 ([`Self::align_output_grid`]).
    aligned: bool,
}

fn comp_names(c: Components) -> Vec<&'static str> {
    c.indices().iter().map(|&i| ["x", "y", "z"][i]).collect()
}

fn to_axes(v: DVec3, pose_rot: DQuat, rot_bl: DQuat, axes: Axes) -> DVec3 {
    match axes {
        Axes::World => v,
        Axes::Link => (pose_rot * rot_bl).inverse() * v,
    }
}

impl SensorSet {
    /// Builds the sensors of a world's model; `dt` is the step.
    pub fn new(w: &World) -> Result<SensorSet> {
        let m = &w.model;
        let d = &m.desc;
        let step_rate = 1.0 / w.dt;
        let mut sensors = Vec::new();
        let mut channels = Vec::new();
        for (name, s) in &d.sensors {
            let what = format!("sensors.{name}");
            let rate = match s {
                SensorDesc::PointPosition(PointSensor { rate_hz, .. })
                | SensorDesc::PointVelocity(PointSensor { rate_hz, .. })
                | SensorDesc::PointAcceleration(PointSensor { rate_hz, .. })
                | SensorDesc::AngularVelocity(LinkSensor { rate_hz, .. })
                | SensorDesc::AngularAcceleration(LinkSensor { rate_hz, .. })
                | SensorDesc::Orientation { rate_hz, .. }
                | SensorDesc::JointPosition { rate_hz, .. }
                | SensorDesc::JointVelocity { rate_hz, .. }
                | SensorDesc::RelativeDisplacement { rate_hz, .. }
                | SensorDesc::Element { rate_hz, .. }
                | SensorDesc::Input { rate_hz, .. } => rate_hz.unwrap_or(d.scenario.output_rate_hz),
            };
            let ratio = step_rate / rate;
            let factor = ratio.round() as usize;
            if !(rate > 0.0) || factor < 1 || (ratio - factor as f64).abs() > 1e-6 * ratio {
                return Err(Error::input(
                    &m.path,
                    format!(
                        "{what}: rate_hz = {rate} must divide the step rate 1/dt = {step_rate} Hz by a whole number"
                    ),
                ));
            }
            let (kind, names, unit) = resolve_sensor(w, s, &what)?;
            let nc = names.len();
            let motion = !matches!(kind, Kind::Element { .. } | Kind::Input { .. });
            for (i, n) in names.into_iter().enumerate() {
                let full = if n.is_empty() {
                    name.clone()
                } else {
                    format!("{name}.{n}")
                };
                channels.push(Channel {
                    name: full,
                    sensor: name.clone(),
                    unit: unit.get(i).or(unit.first()).copied().unwrap_or(""),
                    rate_hz: rate,
                    decimation: factor,
                    motion,
                });
            }
            sensors.push(Sensor {
                kind,
                n_channels: nc,
            });
        }
        // One filter design per decimation factor, cloned for every channel
        // with that factor (a design checks its response by FFT, and a
        // vehicle has many channels at one rate).
        let mut designs: Vec<(usize, Decimator)> = Vec::new();
        let decimators = channels
            .iter()
            .map(|c| {
                if let Some((_, d)) = designs.iter().find(|(f, _)| *f == c.decimation) {
                    return Ok(d.clone());
                }
                let d = Decimator::new(c.decimation)
                    .map_err(|e| Error::input(&m.path, format!("sensor {}: {e}", c.name)))?;
                designs.push((c.decimation, d.clone()));
                Ok(d)
            })
            .collect::<Result<Vec<_>>>()?;
        let n = channels.len();
        let delay_steps = decimators
            .iter()
            .map(|d| d.group_delay_samples() as u64)
            .collect();
        Ok(SensorSet {
            sensors,
            channels,
            decimators,
            raw: vec![0.0; n],
            scratch: Vec::new(),
            dt: w.dt,
            primed: false,
            pushed: 0,
            delay_steps,
            flushed: false,
            aligned: false,
        })
    }

    /// Samples all channels at the world's current state (call once per step).
    /// Returns the raw (undecimated) values.
    pub fn sample(&mut self, w: &World) -> &[f64] {
        let s = w.view();
        let dt = self.dt;
        let mut k = 0;
        for sensor in &mut self.sensors {
            let out = &mut self.raw[k..k + sensor.n_channels];
            k += sensor.n_channels;
            sample_one(&mut sensor.kind, &s, w, dt, out, &mut self.scratch);
        }
        if !self.primed {
            // The record starts from this state: the anti-alias filters take it
            // as their past instead of zeros, so no start-up transient, and
            // their output phase puts the outputs on the grid k·M·dt.
            for (d, &x) in self.decimators.iter_mut().zip(&self.raw) {
                if self.aligned {
                    d.prime_aligned(x);
                } else {
                    d.prime(x);
                }
            }
            self.primed = true;
        }
        &self.raw
    }

    /// Puts the outputs on the recording time axis (see the module doc):
    /// call before the first [`Self::sample`], then push every sample,
    /// the start state included, with [`Self::decimate_at`] and end with
    /// [`Self::flush`].
    pub fn align_output_grid(&mut self) {
        self.aligned = true;
    }

    /// Pushes the last raw sample through the decimators; calls `emit(channel, value)`
    /// for every channel that produced an output this step (the output of
    /// the push at time `t` estimates the input at `t − delay(c)`).
    pub fn decimate(&mut self, mut emit: impl FnMut(usize, f64)) {
        self.pushed += 1;
        for (c, d) in self.decimators.iter_mut().enumerate() {
            if let Some(v) = d.push(self.raw[c]) {
                emit(c, v);
            }
        }
    }

    /// Pushes the last raw sample (the first call: the start state at
    /// t = 0, then one per step) through the decimators; calls
    /// `emit(channel, t, value)` for every channel with an output at `t`
    /// (delay compensated, on the channel's grid from t = 0 on, with
    /// [`Self::align_output_grid`]).
    pub fn decimate_at(&mut self, mut emit: impl FnMut(usize, f64, f64)) {
        let j = self.pushed;
        self.pushed += 1;
        for (c, d) in self.decimators.iter_mut().enumerate() {
            if let Some(v) = d.push(self.raw[c]) {
                let del = self.delay_steps[c];
                if j >= del {
                    emit(c, (j - del) as f64 * self.dt, v);
                }
            }
        }
    }

    /// End of the record: feeds every decimator its last input `D` more
    /// times (the signal held at its last value), so each channel's outputs
    /// reach the last simulated instant. Call once, after the last
    /// [`Self::decimate`]; later calls do nothing.
    pub fn flush(&mut self, mut emit: impl FnMut(usize, f64, f64)) {
        if self.flushed || self.pushed == 0 {
            return;
        }
        self.flushed = true;
        let last = self.pushed - 1;
        let longest = self.delay_steps.iter().copied().max().unwrap_or(0);
        // Instant by instant, channels in index order (as `decimate` emits).
        for j in self.pushed..self.pushed + longest {
            for (c, d) in self.decimators.iter_mut().enumerate() {
                let del = self.delay_steps[c];
                if j >= self.pushed + del {
                    continue;
                }
                if let Some(v) = d.push(self.raw[c]) {
                    if j >= del && j - del <= last {
                        emit(c, (j - del) as f64 * self.dt, v);
                    }
                }
            }
        }
    }

    /// Group delay of a channel's decimator [s] (compensated in the output times).
    pub fn delay(&self, c: usize) -> f64 {
        self.decimators[c].group_delay_s(self.dt)
    }

    /// Worst sign ripple of a channel's filter (see
    /// [`crate::signal::decimate::Decimator::sign_ripple`]).
    pub fn sign_ripple(&self, c: usize) -> f64 {
        self.decimators[c].sign_ripple()
    }
    /// Pure evaluation of all channels at the world's current state with
    /// generalized accelerations `qdd` (for linearization): acceleration
    /// channels use `a = J q̈ + ω×(ω×r)` (the `J̇ q̇` term is dropped, exact at rest).
    pub fn probe(&self, w: &World, qdd: &[f64]) -> Vec<f64> {
        let s = w.view();
        let mut out = vec![0.0; self.channels.len()];
        let mut scratch = Vec::new();
        let mut k = 0;
        for sensor in &self.sensors {
            let o = &mut out[k..k + sensor.n_channels];
            k += sensor.n_channels;
            let body_acc = |body: usize| -> (DVec3, DVec3) {
                match w.body_jacobian(body) {
                    None => (DVec3::ZERO, DVec3::ZERO),
                    Some((off, j)) => {
                        let n = j.ncols();
                        let mut a = [0.0; 6];
                        for (r, ar) in a.iter_mut().enumerate() {
                            for c in 0..n {
                                *ar += j[(r, c)] * qdd[off + c];
                            }
                        }
                        (DVec3::new(a[0], a[1], a[2]), DVec3::new(a[3], a[4], a[5]))
                    }
                }
            };
            match &sensor.kind {
                Kind::Acc { at, p_b, .. } => {
                    let b = &s.bodies[at.body];
                    let (ac, al) = body_acc(at.body);
                    let r = b.pose.rotation * *p_b;
                    let a = ac + al.cross(r) + b.angvel.cross(b.angvel.cross(r));
                    at.pick(b, a, o);
                }
                Kind::AngAcc { at, .. } => {
                    let b = &s.bodies[at.body];
                    let (_, al) = body_acc(at.body);
                    at.pick(b, al, o);
                }
                other => {
                    let mut kind = other.clone();
                    sample_one(&mut kind, &s, w, self.dt, o, &mut scratch);
                }
            }
        }
        out
    }
}

fn pick(v: DVec3, comps: Components, out: &mut [f64]) {
    for (o, &i) in out.iter_mut().zip(comps.indices()) {
        *o = v[i];
    }
}

fn sample_one(
    kind: &mut Kind,
    s: &StateView,
    w: &World,
    dt: f64,
    out: &mut [f64],
    scratch: &mut Vec<f64>,
) {
    match kind {
        Kind::Pos { at, p_b } => {
            let b = &s.bodies[at.body];
            let p = b.point(*p_b);
            at.pick(b, p, out);
        }
        Kind::Vel { at, p_b } => {
            let b = &s.bodies[at.body];
            at.pick(b, b.point_velocity(*p_b), out);
        }
        Kind::Acc { at, p_b, prev } => {
            let b = &s.bodies[at.body];
            let v = b.point_velocity(*p_b);
            let a = prev.map(|pv| (v - pv) / dt).unwrap_or(DVec3::ZERO);
            *prev = Some(v);
            at.pick(b, a, out);
        }
        Kind::AngVel { at } => {
            let b = &s.bodies[at.body];
            at.pick(b, b.angvel, out);
        }
        Kind::AngAcc { at, prev } => {
            let b = &s.bodies[at.body];
            let a = prev.map(|pv| (b.angvel - pv) / dt).unwrap_or(DVec3::ZERO);
            *prev = Some(b.angvel);
            at.pick(b, a, out);
        }
        Kind::Orient {
            body,
            rot_bl,
            comps,
        } => {
            let r = s.bodies[*body].pose.rotation * *rot_bl;
            let (yaw, pitch, roll) = r.to_euler(rapier3d_f64::glamx::EulerRot::ZYX);
            pick(DVec3::new(roll, pitch, yaw), *comps, out);
        }
        Kind::JointPos { joint } => out[0] = s.joints[*joint].q[0],
        Kind::JointVel { joint } => out[0] = s.joints[*joint].qd[0],
        Kind::Rel { a, b, d0, comps } => {
            let pa = s.bodies[a.0].point(a.1);
            let pb = s.bodies[b.0].point(b.1);
            let d = pb - pa;
            match comps {
                RelComponents::X => out[0] = d.x - d0.x,
                RelComponents::Y => out[0] = d.y - d0.y,
                RelComponents::Z => out[0] = d.z - d0.z,
                RelComponents::Xyz => {
                    let e = d - *d0;
                    out.copy_from_slice(&[e.x, e.y, e.z]);
                }
                RelComponents::Distance => out[0] = d.length() - d0.length(),
            }
        }
        Kind::Element { element, idx } => {
            scratch.clear();
            w.elements[*element].eval_outputs(s, scratch);
            for (o, &i) in out.iter_mut().zip(idx.iter()) {
                *o = scratch.get(i).copied().unwrap_or(f64::NAN);
            }
        }
        Kind::Input { input } => out[0] = s.inputs[*input],
    }
}

/// What a sensor measures, its channel names (suffixes) and their unit.
fn resolve_sensor(
    w: &World,
    s: &SensorDesc,
    what: &str,
) -> Result<(Kind, Vec<String>, Vec<&'static str>)> {
    let m = &w.model;
    let link = |l: &str| m.resolve_link(l, what);
    let frame = |l: &str, axes: Axes, comps: Components| {
        let lf = link(l)?;
        let at = Frame {
            body: lf.body,
            rot_bl: lf.x_body_link.rotation,
            axes,
            comps,
        };
        Ok::<_, Error>((lf, at))
    };
    let r: (Kind, Vec<String>, Vec<&'static str>) = match s {
        SensorDesc::PointPosition(p)
        | SensorDesc::PointVelocity(p)
        | SensorDesc::PointAcceleration(p) => {
            let (lf, at) = frame(&p.link, p.axes, p.components)?;
            let p_b = m.point_in_body(lf, p.point);
            // Position, velocity or acceleration of the point, with its unit.
            let (k, unit) = match s {
                SensorDesc::PointPosition(_) => (Kind::Pos { at, p_b }, "m"),
                SensorDesc::PointVelocity(_) => (Kind::Vel { at, p_b }, "m/s"),
                _ => (
                    Kind::Acc {
                        at,
                        p_b,
                        prev: None,
                    },
                    "m/s²",
                ),
            };
            (k, comp_strings(p.components), vec![unit])
        }
        SensorDesc::AngularVelocity(a) | SensorDesc::AngularAcceleration(a) => {
            let (_, at) = frame(&a.link, a.axes, a.components)?;
            let (k, unit) = match s {
                SensorDesc::AngularVelocity(_) => (Kind::AngVel { at }, "rad/s"),
                _ => (Kind::AngAcc { at, prev: None }, "rad/s²"),
            };
            (k, comp_strings(a.components), vec![unit])
        }
        SensorDesc::Orientation {
            link: l,
            components,
            ..
        } => {
            let lf = link(l)?;
            let k = Kind::Orient {
                body: lf.body,
                rot_bl: lf.x_body_link.rotation,
                comps: *components,
            };
            let n: Vec<String> = components
                .indices()
                .iter()
                .map(|&i| ["roll", "pitch", "yaw"][i].to_string())
                .collect();
            (k, n, vec!["rad"])
        }
        SensorDesc::JointPosition { joint, .. } => {
            let j = m.resolve_joint(joint, what)?;
            let u = joint_units(m.joints[j].kind).0;
            (Kind::JointPos { joint: j }, vec![String::new()], vec![u])
        }
        SensorDesc::JointVelocity { joint, .. } => {
            let j = m.resolve_joint(joint, what)?;
            let u = joint_units(m.joints[j].kind).1;
            (Kind::JointVel { joint: j }, vec![String::new()], vec![u])
        }
        SensorDesc::RelativeDisplacement {
            link1,
            point1,
            link2,
            point2,
            components,
            ..
        } => relative_sensor(w, what, (link1, *point1), (link2, *point2), *components)?,
        SensorDesc::Element {
            element, outputs, ..
        } => element_sensor(w, what, element, outputs.as_deref())?,
        SensorDesc::Input { input, .. } => {
            let k = w
                .inputs
                .iter()
                .position(|i| &i.name == input)
                .ok_or_else(|| {
                    Error::input(&m.path, format!("{what}: no input '{input}' in [inputs]"))
                })?;
            let u = match w.inputs[k].kind {
                crate::world::InputKind::Force { .. } => "N",
                crate::world::InputKind::Road { .. }
                | crate::world::InputKind::Prescribed { .. } => "m",
                crate::world::InputKind::Signal => unit_by_name(input),
            };
            (Kind::Input { input: k }, vec![String::new()], vec![u])
        }
    };
    Ok(r)
}

/// A `relative_displacement` sensor between two link points.
fn relative_sensor(
    w: &World,
    what: &str,
    (link1, point1): (&str, [f64; 3]),
    (link2, point2): (&str, [f64; 3]),
    components: RelComponents,
) -> Result<(Kind, Vec<String>, Vec<&'static str>)> {
    let m = &w.model;
    let l1 = m.resolve_link(link1, what)?;
    let l2 = m.resolve_link(link2, what)?;
    let a = (l1.body, m.point_in_body(l1, point1));
    let b = (l2.body, m.point_in_body(l2, point2));
    let d0 = tp(&m.bodies[b.0].x_world_body0, b.1) - tp(&m.bodies[a.0].x_world_body0, a.1);
    let n: Vec<String> = match components {
        RelComponents::X => vec!["x".into()],
        RelComponents::Y => vec!["y".into()],
        RelComponents::Z => vec!["z".into()],
        RelComponents::Xyz => vec!["x".into(), "y".into(), "z".into()],
        RelComponents::Distance => vec!["distance".into()],
    };
    Ok((
        Kind::Rel {
            a,
            b,
            d0,
            comps: components,
        },
        n,
        vec!["m"],
    ))
}

/// An `element` sensor: the chosen outputs of a force element.
fn element_sensor(
    w: &World,
    what: &str,
    element: &str,
    outputs: Option<&[String]>,
) -> Result<(Kind, Vec<String>, Vec<&'static str>)> {
    let m = &w.model;
    let e = w
        .elements
        .iter()
        .position(|e| e.name() == element)
        .ok_or_else(|| {
            let names: Vec<String> = w.elements.iter().map(|e| e.name().to_string()).collect();
            Error::input(
                &m.path,
                format!(
                    "{what}: no element '{element}'{}",
                    crate::model::overrides::suggest(element, &names, "elements")
                ),
            )
        })?;
    let avail = w.elements[e].outputs();
    let chosen: Vec<String> = match outputs {
        None => avail.clone(),
        Some(list) => list.to_vec(),
    };
    let declared = w.elements[e].output_units();
    let mut idx = Vec::new();
    let mut units = Vec::new();
    for c in &chosen {
        let k = avail.iter().position(|a| a == c).ok_or_else(|| {
            Error::input(
                &m.path,
                format!(
                    "{what}: element '{element}' has no output '{c}' (outputs: {})",
                    avail.join(", ")
                ),
            )
        })?;
        idx.push(k);
        units.push(declared.get(k).copied().unwrap_or_else(|| unit_by_name(c)));
    }
    Ok((Kind::Element { element: e, idx }, chosen, units))
}

/// Channel suffixes of vector components (`x`, `y`, `z`).
fn comp_strings(c: Components) -> Vec<String> {
    comp_names(c).iter().map(|c| c.to_string()).collect()
}
