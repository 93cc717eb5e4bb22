//! Writes the metro motor car models from one parameter set:
//!
//! - `urdf/metro_car.urdf`, `models/metro_car.toml`: the full motor car
//!   (car body, two bogie frames, four wheelsets of two halves, eight axle
//!   boxes, four drive sets: frame-hung motor with rotor, coupling, gearbox
//!   housing on the axle with pinion, two inverters with two motors each);
//! - `urdf/metro_car_no_transmission.urdf`, `models/metro_car_no_transmission.toml`:
//!   the same car without transmission dynamics (motors welded to the frames,
//!   gearbox housings and pinions welded to the axles: same masses, no
//!   coupling, mesh, drive);
//! - `urdf/metro_bogie_rig.urdf`, `models/metro_bogie_rig.toml`: one motor
//!   bogie under a fixed car body on a rolling rig (the rails run backwards
//!   under it), for short checks.
//!
//! Run from the repository root: `cargo run --example metro_model`.
//! Every value is documented in the TOML it writes.

use emvib::rail::hertz::{HertzContact, HertzSpec};
use std::f64::consts::PI;
use std::fmt::Write;

const G: f64 = 9.81;

/// Height of the axle-box top (accelerometer position) over the axle centre [m]
/// (the 0.3 m tall box of the URDF).
const AXLE_BOX_TOP_M: f64 = 0.15;

/// Masses [kg] and inertias [kg m²] (about the centre of mass, x, y, z).
struct Part {
    m: f64,
    i: [f64; 3],
}

/// Geometry and mass parameters (see the TOML comments for the reasoning).
struct P {
    r0: f64,
    b: f64,
    bogie_x: f64,
    half_wheelbase: f64,
    box_y: f64,
    frame_z: f64,
    car_z: f64,
    spring_y: f64,
    spring_z: f64,
    gear_y: f64,
    gear_centre_distance: f64,
    housing_com_from_axle: f64,
    link_above_pinion: f64,
    link_length: f64,
    car_body: Part,
    frame: Part,
    wheel: Part,
    half_axle: Part,
    gear: Part,
    axle_box: Part,
    housing: Part,
    pinion: Part,
    stator: Part,
    rotor: Part,
    motor_y: f64,
    contact_angle: f64,
    /// Rated motor torque [N m] and pinion base radius [m] (set in main).
    rated_torque: f64,
    pinion_base_radius: f64,
    /// Rated tooth force T_rated / r_bp [N].
    rated_tooth_force: f64,
}

fn params() -> P {
    let car_total = 35_000.0;
    let frame = Part {
        m: 2300.0,
        i: [1100.0, 1300.0, 2200.0],
    };
    let wheel = Part {
        m: 400.0,
        i: [23.0, 45.0, 23.0],
    };
    let half_axle = Part {
        m: 230.0,
        i: [23.7, 0.93, 23.7],
    };
    let gear = Part {
        m: 150.0,
        i: [2.6, 5.0, 2.6],
    };
    let axle_box = Part {
        m: 70.0,
        i: [1.2, 0.9, 1.2],
    };
    let housing = Part {
        m: 220.0,
        i: [9.7, 23.8, 15.6],
    };
    let pinion = Part {
        m: 22.0,
        i: [0.3, 0.052, 0.3],
    };
    let stator = Part {
        m: 560.0,
        i: [42.0, 25.0, 42.0],
    };
    let rotor = Part {
        m: 200.0,
        i: [8.0, 6.04, 8.0],
    };
    let wheelset = 2.0 * wheel.m + 2.0 * half_axle.m + gear.m;
    let bogie = frame.m
        + 2.0 * wheelset
        + 4.0 * axle_box.m
        + 2.0 * (housing.m + pinion.m + stator.m + rotor.m);
    let body_m = car_total - 2.0 * bogie;
    let (l, w, h) = (19.0, 2.8, 2.6);
    let car_body = Part {
        m: body_m,
        i: [
            body_m * (w * w + h * h) / 12.0,
            body_m * (l * l + h * h) / 12.0,
            body_m * (l * l + w * w) / 12.0,
        ],
    };
    P {
        r0: 0.423,
        b: 0.7465,
        bogie_x: 6.3,
        half_wheelbase: 1.1,
        box_y: 1.0,
        frame_z: 0.65,
        car_z: 1.5,
        spring_y: 0.95,
        spring_z: 0.90,
        gear_y: 0.50,
        gear_centre_distance: 0.0,
        housing_com_from_axle: 0.15,
        link_above_pinion: 0.20,
        link_length: 0.25,
        car_body,
        frame,
        wheel,
        half_axle,
        gear,
        axle_box,
        housing,
        pinion,
        stator,
        rotor,
        motor_y: -0.05,
        contact_angle: 0.15f64.atan(),
        rated_torque: 0.0,
        pinion_base_radius: 0.0,
        rated_tooth_force: 0.0,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Variant {
    Car,
    NoTransmission,
    BogieRig,
}

struct Urdf {
    s: String,
}

fn f(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { "0".into() } else { format!("{r}") }
}

fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", f(v[0]), f(v[1]), f(v[2]))
}

impl Urdf {
    fn link(&mut self, name: &str, part: Option<(&Part, [f64; 3])>, visual: &str) {
        let _ = writeln!(self.s, "  <link name=\"{name}\">");
        if let Some((p, com)) = part {
            let _ = writeln!(
                self.s,
                "    <inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
                v3(com),
                f(p.m),
                f(p.i[0]),
                f(p.i[1]),
                f(p.i[2])
            );
        }
        self.s.push_str(visual);
        self.s.push_str("  </link>\n");
    }
    fn joint(
        &mut self,
        name: &str,
        kind: &str,
        parent: &str,
        child: &str,
        xyz: [f64; 3],
        axis: [f64; 3],
    ) {
        let _ = write!(
            self.s,
            "  <joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"{}\" rpy=\"0 0 0\"/>",
            v3(xyz)
        );
        if kind == "continuous" || kind == "revolute" {
            let _ = write!(self.s, "<axis xyz=\"{}\"/>", v3(axis));
        }
        self.s.push_str("</joint>\n");
    }
}

fn cyl_y(r: f64, len: f64, at: [f64; 3], rgba: &str) -> String {
    format!(
        "    <visual><origin xyz=\"{}\" rpy=\"{} 0 0\"/><geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry><material name=\"m\"><color rgba=\"{rgba}\"/></material></visual>\n",
        v3(at),
        f(PI / 2.0),
        f(r),
        f(len)
    )
}

fn boxv(size: [f64; 3], at: [f64; 3], rgba: &str) -> String {
    format!(
        "    <visual><origin xyz=\"{}\" rpy=\"0 0 0\"/><geometry><box size=\"{}\"/></geometry><material name=\"m\"><color rgba=\"{rgba}\"/></material></visual>\n",
        v3(at),
        v3(size)
    )
}

/// One wheelset's layout.
struct Axle {
    i: usize,
    x: f64,
    /// +1 or −1: from the axle towards its bogie centre.
    sigma: f64,
    bogie: usize,
}

struct Layout {
    bogies: Vec<(usize, f64)>,
    axles: Vec<Axle>,
}

fn layout(p: &P, v: Variant) -> Layout {
    let bogies: Vec<(usize, f64)> = if v == Variant::BogieRig {
        vec![(1, 0.0)]
    } else {
        vec![(1, p.bogie_x), (2, -p.bogie_x)]
    };
    let mut axles = Vec::new();
    let mut i = 1;
    for &(k, xb) in &bogies {
        for s in [1.0, -1.0] {
            axles.push(Axle {
                i,
                x: xb + s * p.half_wheelbase,
                sigma: -s,
                bogie: k,
            });
            i += 1;
        }
    }
    Layout { bogies, axles }
}

/// Static loads [N] of the design (symmetric car).
struct Loads {
    spring: f64,
    link: f64,
    hanger: f64,
    /// Primary load per axle box (left, right).
    primary: [f64; 2],
    /// Vertical wheel load (left, right).
    wheel: [f64; 2],
    /// Vertical offset of the whole vehicle for the Hertz approach [m].
    dz: f64,
}

fn loads(p: &P, v: Variant, hertz: &HertzContact) -> Loads {
    let a = p.gear_centre_distance;
    let spring = p.car_body.m * G / 4.0;
    let transmission = v != Variant::NoTransmission;
    // Gearbox link (moments about the axle): housing COM at c, pinion at a.
    let link = (p.housing.m * p.housing_com_from_axle + p.pinion.m * a) * G / a;
    let motor = (p.stator.m + p.rotor.m) * G;
    // Frame: body share, own weight, motors, link forces, per axle box by
    // the lateral moment about the track centre line.
    let _ = transmission;
    let (frame_load, frame_moment) = (
        2.0 * spring + p.frame.m * G + 2.0 * motor + 2.0 * link,
        2.0 * motor * p.motor_y + 2.0 * link * p.gear_y,
    );
    let per_axle = frame_load / 2.0;
    let m_axle = frame_moment / 2.0;
    let prim_l = per_axle / 2.0 + m_axle / (2.0 * p.box_y);
    let prim_r = per_axle / 2.0 - m_axle / (2.0 * p.box_y);
    // Wheelset: primary loads at ±box_y, own weight, gearbox on the axle.
    let ws = 2.0 * p.wheel.m + 2.0 * p.half_axle.m + p.gear.m;
    let axle_boxes = 2.0 * p.axle_box.m * G;
    let gearbox_on_axle = (p.housing.m + p.pinion.m) * G - link;
    let total = prim_l + prim_r + axle_boxes + ws * G + gearbox_on_axle;
    let moment = (prim_l - prim_r) * p.box_y
        + (p.gear.m * G + gearbox_on_axle) * p.gear_y
        + p.half_axle.m * G * 0.55
        - p.half_axle.m * G * 0.55;
    let wl = total / 2.0 + moment / (2.0 * p.b);
    let wr = total / 2.0 - moment / (2.0 * p.b);
    let cd = p.contact_angle.cos();
    let dz = 0.5 * (hertz.penetration(wl / cd) + hertz.penetration(wr / cd)) / cd;
    Loads {
        spring,
        link,
        hanger: motor,
        primary: [prim_l, prim_r],
        wheel: [wl, wr],
        dz,
    }
}

fn urdf(p: &P, v: Variant, l: &Layout, ld: &Loads) -> String {
    let mut u = Urdf { s: String::new() };
    let name = match v {
        Variant::Car => "metro_car",
        Variant::NoTransmission => "metro_car_no_transmission",
        Variant::BogieRig => "metro_bogie_rig",
    };
    let _ = write!(
        u.s,
        "<?xml version=\"1.0\"?>\n<!-- Generated by examples/metro_model.rs (cargo run, example metro_model); edit the generator, not this file. -->\n<robot name=\"{name}\">\n"
    );
    let dz = -ld.dz;
    // The root link's frame is the world origin (rail level, track centre);
    // the car body's centre of mass sits at car_z above it.
    let car = [0.0, 0.0, 0.0];
    u.link(
        "car_body",
        Some((&p.car_body, [0.0, 0.0, p.car_z + dz])),
        &boxv(
            [19.0, 2.8, 2.6],
            [0.0, 0.0, p.car_z + dz + 0.3],
            "0.75 0.78 0.82 0.5",
        ),
    );
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let transmission = v != Variant::NoTransmission;
    for &(k, xb) in &l.bogies {
        let fr = [xb, 0.0, p.frame_z + dz];
        let fname = format!("frame_{k}");
        u.link(
            &fname,
            Some((&p.frame, [0.0; 3])),
            &boxv([2.9, 2.2, 0.3], [0.0; 3], "0.3 0.3 0.35 1"),
        );
        u.joint(
            &format!("{fname}_free"),
            "floating",
            "car_body",
            &fname,
            sub(fr, car),
            [0.0; 3],
        );
    }
    for ax in &l.axles {
        let i = ax.i;
        let ws_l = [ax.x, p.b, p.r0 + dz];
        let ws_r = [ax.x, -p.b, p.r0 + dz];
        let wl = format!("ws{i}_l");
        let wr = format!("ws{i}_r");
        u.link(
            &wl,
            Some((&p.wheel, [0.0; 3])),
            &cyl_y(p.r0, 0.135, [0.0; 3], "0.2 0.2 0.2 1"),
        );
        u.joint(
            &format!("{wl}_free"),
            "floating",
            "car_body",
            &wl,
            sub(ws_l, car),
            [0.0; 3],
        );
        // Half axles (COM at ±0.55 m), gear on the left half.
        let la = format!("{wl}_axle");
        u.link(
            &la,
            Some((&p.half_axle, [0.0; 3])),
            &cyl_y(0.09, 1.1, [0.0; 3], "0.5 0.5 0.5 1"),
        );
        u.joint(
            &format!("{la}_fix"),
            "fixed",
            &wl,
            &la,
            [0.0, 0.55 - p.b, 0.0],
            [0.0; 3],
        );
        let gname = format!("ws{i}_gear");
        u.link(
            &gname,
            Some((&p.gear, [0.0; 3])),
            &cyl_y(0.314, 0.07, [0.0; 3], "0.7 0.6 0.2 1"),
        );
        u.joint(
            &format!("{gname}_fix"),
            "fixed",
            &wl,
            &gname,
            [0.0, p.gear_y - p.b, 0.0],
            [0.0; 3],
        );
        u.link(
            &wr,
            Some((&p.wheel, [0.0; 3])),
            &cyl_y(p.r0, 0.135, [0.0; 3], "0.2 0.2 0.2 1"),
        );
        u.joint(
            &format!("ws{i}_torsion"),
            "continuous",
            &wl,
            &wr,
            sub(ws_r, ws_l),
            [0.0, 1.0, 0.0],
        );
        let ra = format!("{wr}_axle");
        u.link(
            &ra,
            Some((&p.half_axle, [0.0; 3])),
            &cyl_y(0.09, 1.1, [0.0; 3], "0.5 0.5 0.5 1"),
        );
        u.joint(
            &format!("{ra}_fix"),
            "fixed",
            &wr,
            &ra,
            [0.0, -0.55 + p.b, 0.0],
            [0.0; 3],
        );
        for (side, parent, y) in [("l", &wl, p.box_y), ("r", &wr, -p.box_y)] {
            let bname = format!("ab{i}_{side}");
            let pos = [ax.x, y, p.r0 + dz];
            let ppos = if side == "l" { ws_l } else { ws_r };
            u.link(
                &bname,
                Some((&p.axle_box, [0.0; 3])),
                &boxv([0.35, 0.25, 0.3], [0.0; 3], "0.4 0.2 0.2 1"),
            );
            u.joint(
                &format!("{bname}_bearing"),
                "continuous",
                parent,
                &bname,
                sub(pos, ppos),
                [0.0, 1.0, 0.0],
            );
        }
        // Gearbox housing on the axle, pinion in the housing.
        let a = p.gear_centre_distance;
        let gc = [ax.x, p.gear_y, p.r0 + dz];
        let hname = format!("gb{i}");
        let hcom = [ax.sigma * p.housing_com_from_axle, 0.0, 0.0];
        let hvis = boxv(
            [a + 0.45, 0.2, 0.7],
            [ax.sigma * 0.5 * a, 0.0, 0.0],
            "0.35 0.45 0.35 0.9",
        );
        u.link(&hname, Some((&p.housing, hcom)), &hvis);
        let pname = format!("pn{i}");
        u.link(
            &pname,
            Some((&p.pinion, [0.0; 3])),
            &cyl_y(0.05, 0.12, [0.0; 3], "0.8 0.7 0.3 1"),
        );
        let mname = format!("motor_{i}");
        let rname = format!("rotor_{i}");
        let mpos = [ax.x + ax.sigma * a, p.motor_y, p.r0 + dz];
        u.link(
            &mname,
            Some((&p.stator, [0.0; 3])),
            &cyl_y(0.3, 0.8, [0.0; 3], "0.2 0.3 0.6 0.8"),
        );
        u.link(
            &rname,
            Some((&p.rotor, [0.0; 3])),
            &cyl_y(0.16, 0.6, [0.0; 3], "0.8 0.4 0.1 1"),
        );
        if transmission {
            u.joint(
                &format!("{hname}_bearing"),
                "continuous",
                &wl,
                &hname,
                sub(gc, ws_l),
                [0.0, 1.0, 0.0],
            );
            u.joint(
                &format!("{pname}_bearing"),
                "continuous",
                &hname,
                &pname,
                [ax.sigma * a, 0.0, 0.0],
                [0.0, -1.0, 0.0],
            );
            u.joint(
                &format!("{mname}_free"),
                "floating",
                "car_body",
                &mname,
                sub(mpos, car),
                [0.0; 3],
            );
            u.joint(
                &format!("{rname}_bearing"),
                "continuous",
                &mname,
                &rname,
                [0.0; 3],
                [0.0, -1.0, 0.0],
            );
        } else {
            // The housing still sits on the axle in its bearing (it does not
            // turn with the wheelset) and hangs from its link; the pinion is
            // welded into it and the rotor into the motor.
            u.joint(
                &format!("{hname}_bearing"),
                "continuous",
                &wl,
                &hname,
                sub(gc, ws_l),
                [0.0, 1.0, 0.0],
            );
            u.joint(
                &format!("{pname}_fix"),
                "fixed",
                &hname,
                &pname,
                [ax.sigma * a, 0.0, 0.0],
                [0.0; 3],
            );
            let fr = [
                l.bogies.iter().find(|b| b.0 == ax.bogie).unwrap().1,
                0.0,
                p.frame_z + dz,
            ];
            u.joint(
                &format!("{mname}_fix"),
                "fixed",
                &format!("frame_{}", ax.bogie),
                &mname,
                sub(mpos, fr),
                [0.0; 3],
            );
            u.joint(
                &format!("{rname}_fix"),
                "fixed",
                &mname,
                &rname,
                [0.0; 3],
                [0.0; 3],
            );
        }
    }
    u.s.push_str("</robot>\n");
    u.s
}

fn arr(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", fe(v[0]), fe(v[1]), fe(v[2]))
}

fn fe(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let s = format!("{r}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// One command per figure family of the reference paper.
const COMMANDS: &str = r#"#
# One command per figure family (PNG spectra and the pinion map in DIR):
#   Figs. 5, 7, 9, 11 (orbit-free vs orbital spectrum):
#     emvib run models/metro_car.toml --set switches.track=false --plots plots/track_off
#     emvib run models/metro_car.toml --plots plots/track_on
#   Figs. 6, 8, 10, 12 (uniform speed vs coasting, power off):
#     emvib run models/metro_car.toml --plots plots/uniform
#     emvib run models/metro_car.toml --set railway.operation=coasting --plots plots/coasting
#   Figs. 13-18 (no transmission / transmission without / with driving force):
#     emvib run models/metro_car_no_transmission.toml --plots plots/no_transmission
#     emvib run models/metro_car.toml --set switches.traction=false --plots plots/no_traction
#     emvib run models/metro_car.toml --plots plots/traction
#   Fig. 19 (accelerate, cruise, brake; stft_pinion_vertical.png):
#     emvib run models/metro_car.toml --set railway.operation=run --duration 38 --plots plots/run
#   Traction from standstill, braking:
#     emvib run models/metro_car.toml --set railway.operation=traction --duration 20 --plots plots/start
#     emvib run models/metro_car.toml --set railway.operation=braking --duration 15 --plots plots/brake
#   Supply ablations (no supply harmonics / no electrics):
#     --set railway.drive.supply=ideal_sinusoidal    --set railway.drive.supply=ideal_torque
"#;

fn toml(p: &P, v: Variant, l: &Layout, ld: &Loads) -> String {
    let mut t = String::new();
    let name = match v {
        Variant::Car => "metro_car",
        Variant::NoTransmission => "metro_car_no_transmission",
        Variant::BogieRig => "metro_bogie_rig",
    };
    let transmission = v != Variant::NoTransmission;
    let rig = v == Variant::BogieRig;
    let dz = -ld.dz;
    let wheelset = 2.0 * p.wheel.m + 2.0 * p.half_axle.m + p.gear.m;
    let bogie = p.frame.m
        + 2.0 * wheelset
        + 4.0 * p.axle_box.m
        + 2.0 * (p.housing.m + p.pinion.m + p.stator.m + p.rotor.m);
    let _ = write!(
        t,
        r#"# {title}
#
# Generated by `cargo run --example metro_model` from one parameter set;
# edit the generator (examples/metro_model.rs), not this file, for structural
# changes; use --set for parameter studies.
#
# Reference: Wang et al., "Influence of electrical part of traction
# transmission on dynamic characteristics of railway vehicles based on
# electromechanical coupling model" (the metro paper): Appendix I (gear ratio
# 6.31, efficiency 0.98, 4M2T, wheel 846 mm, motor car 35 t, trailer 34 t,
# 1500 V, step 1e-4 s, W_v, 49 N/t) and Appendix II (motor, DTC). Every other
# value is a documented choice for a B-type metro motor car (standard gauge,
# 19 m car body, 12.6 m bogie centres, 2.2 m wheelbase, frame-hung motors,
# axle-hung single-stage gearboxes).
#
# Masses [kg] (the paper gives only the 35 t total):
#   car body {cb:.0} (35 t minus two bogies), bogie {bogie:.0} each:
#   frame {fr:.0} (incl. brake units and brackets), wheelset {ws:.0} (two wheels
#   of {wm:.0}, axle {ax:.0}, gear {gm:.0}), axle box {abm:.0} x4, traction motor
#   {mot:.0} (stator/housing {st:.0} + rotor {ro:.0}) x2, gearbox housing {gh:.0} x2,
#   pinion with shaft and coupling half {pm:.0} x2.
# Inertias: car body as a uniform 19 x 2.8 x 2.6 m box; wheel polar inertia
#   45 kg m2 (wheelset about 100 kg m2 with the gear, as published B-type
#   motor wheelsets); rotor 6 kg m2 (Appendix II, J) + 0.04 kg m2 coupling
#   half; pinion 0.012 kg m2 (pinion and shaft, the gear-mesh law's value)
#   + 0.04 kg m2 coupling half.
# Static loads at the design pose (the URDF carries them as preloads, so the
# URDF pose is the static equilibrium up to the Hertz approach of
# {dzmm:.3} mm by which the whole vehicle is lowered): air spring {spring:.0} N,
# primary {pl:.0} / {pr:.0} N (left/right), wheel {wl:.0} / {wr:.0} N, gearbox
# link {link:.0} N, motor hanger {hanger:.0} N.
{commands}
[model]
name = "{name}"
urdf = "../urdf/{name}.urdf"
root = "{root}"
gravity = [0.0, 0.0, -9.81]
notes = "{notes}"

"#,
        title = match v {
            Variant::Car => "Metro motor car (B type) with four electromechanical drive sets.",
            Variant::NoTransmission =>
                "Metro motor car without transmission dynamics: motors welded to the frames, gearboxes and pinions to the axles (same masses).",
            Variant::BogieRig =>
                "One metro motor bogie on a rolling rig: car body fixed, the rails run backwards under the wheels at rig_speed_kmh.",
        },
        cb = p.car_body.m,
        fr = p.frame.m,
        ws = wheelset,
        wm = p.wheel.m,
        ax = 2.0 * p.half_axle.m,
        gm = p.gear.m,
        abm = p.axle_box.m,
        mot = p.stator.m + p.rotor.m,
        st = p.stator.m,
        ro = p.rotor.m,
        gh = p.housing.m,
        pm = p.pinion.m,
        dzmm = 1e3 * ld.dz,
        spring = ld.spring,
        pl = ld.primary[0],
        pr = ld.primary[1],
        wl = ld.wheel[0],
        wr = ld.wheel[1],
        link = ld.link,
        hanger = ld.hanger,
        root = if rig { "fixed" } else { "floating" },
        commands = if v == Variant::Car { COMMANDS } else { "" },
        notes = match v {
            Variant::Car => "Metro motor car, four DTC-driven drive sets, German track spectrum",
            Variant::NoTransmission => "Metro motor car without transmission",
            Variant::BogieRig => "Metro motor bogie on a rolling rig",
        },
    );
    // Railway laws.
    let kmesh = format!(
        "{:.6e}",
        emvib::drivetrain::GearMeshSpec::metro_default().mean_mesh_stiffness_n_per_m
    );
    let _ = write!(
        t,
        r#"# ---------------------------------------------------------------------------
# Railway laws shared by the rail elements.
[railway]
{rig}# Active speed profile (one of [railway.operations]); e.g.
#   --set railway.operation=coasting.
operation = "uniform"
track_table_step_m = 0.05

# Wheel-rail contact: Hertz normal force, Kalker linear creep, Shen-Hedrick-
# Elkins saturation (crate::rail::contact). mu = 0.35 (dry rail, mid of
# 0.3-0.4); creep regularisation 0.5 m/s (0.05 % creepage error at 60 km/h).
# Hunt-Crossley damping 1.5 s/m: the rails are rigid here, and this contact
# damping (restitution about 0.9 at 0.1 m/s closing speed, c = chi N =
# 64 kN s/m per wheel) stands in for the damping of the left-out track.
[railway.contact]
friction_coefficient = 0.35
saturation = "shen_hedrick_elkins"
creep_regularisation_speed_m_s = 0.5
hunt_crossley_damping_s_per_m = 1.5

# Hertz: 846 mm wheel (Appendix I) on the 300 mm crown of 60 kg/m rail,
# steel E = 210 GPa, nu = 0.3; contact angle = the equivalent cone's
# atan(0.15) (the wheel's longitudinal curvature is cos(delta)/r).
[railway.contact.hertz]
wheel_rolling_radius_m = 0.423
contact_angle_rad = {ca}
wheel_transverse_curvature_per_m = 0.0
rail_crown_radius_m = 0.3
youngs_modulus_pa = 210e9
poisson_ratio = 0.3

# Equivalent-cone geometry (crate::rail::profile): conicity 0.15 (worn
# LM/S1002-type metro wheel on 1:40 rail, EN 15302 at 3 mm; Klingel
# wavelength 9.1 m), b = 0.7465 m (1493 mm between rolling circles), nominal
# contact angle atan(0.15), flangeway clearance 9 mm, flange stiffness 3e7 N/m.
[railway.wheel_profile]
wheel_diameter_mm = 846.0
contact_half_distance_m = 0.7465
equivalent_conicity = 0.15
nominal_contact_angle_rad = {ca}
contact_angle_parameter = 0.0
flangeway_clearance_m = 0.009
flange_stiffness_n_per_m = 3.0e7

# Track irregularity ("orbit spectrum"): German high-speed spectrum, low
# interference (vertical, alignment, cross-level, gauge; coefficients in
# crate::rail::track), wavelengths 1-120 m, 1000 cosines per component,
# seeded by scenario.seed. Perfect track: --set switches.track=false.
[railway.track]
enabled = true
spectrum = "german_low_interference"
wavelength_min_m = 1.0
wavelength_max_m = 120.0
components = 1000

# Traction gear: 16/101 teeth (ratio 6.3125 ~ 6.31 of Appendix I), module
# 6 mm, 20 deg, helix 15 deg, face 70 mm (crate::drivetrain::gear_mesh: mean mesh
# stiffness by ISO 6336-1, double/single pair ratio 1.75, 3 um transmission
# error, efficiency 0.98 of Appendix I). Inertias for the mesh damping: the
# bodies carrying the mesh, i.e. the pinion body (pinion + shaft + coupling
# half, 0.052 kg m2) and the left wheelset half with the gear (51 kg m2).
# The 3 um is the loaded static transmission error at the rated tooth force
# F_ref = T_rated / r_bp = {tr:.1} N m / {rbp:.3} mm = {fref:.0} N and scales
# with the transmitted load (a mesh that transmits no torque excites
# nothing); the stiffness wave is averaged over the face width along the
# helical contact lines (overlap ratio 0.961). Load-independent error
# (ablation): --set railway.gear_mesh.transmission_error_reference_force_n=0;
# spur-type stiffness wave: --set railway.gear_mesh.helical_face_averaging=false.
# See models/metro_car.md, "Mesh excitation and load".
[railway.gear_mesh]
pinion_teeth = 16
gear_teeth = 101
normal_module_mm = 6.0
normal_pressure_angle_deg = 20.0
helix_angle_deg = 15.0
face_width_mm = 70.0
mean_mesh_stiffness_n_per_m = {kmesh}
double_to_single_stiffness_ratio = 1.75
stiffness_harmonics = 0
helical_face_averaging = true
mesh_damping_ratio = 0.05
pinion_inertia_kg_m2 = 0.052
gear_inertia_kg_m2 = 51.0
transmission_error_um = [3.0]
transmission_error_phase_deg = [0.0]
transmission_error_reference_force_n = {fref:.1}
backlash_um = 0.0
efficiency = 0.98
efficiency_power_scale_w = 100.0

# One inverter per bogie feeding two motors (Fig. 1), DTC of Appendix II:
# 1500 V link, flux reference 2.75 Wb, bands +-0.01 Wb and +-10 N m; sampling
# period 25 us (chosen); field weakening at the V_dc/sqrt(2) voltage limit;
# 90 % of pull-out torque. Supply ablations: --set railway.drive.supply=
# ideal_sinusoidal (no supply harmonics) or ideal_torque (no electrics).
# Flux path: circular at every speed (the paper's Takahashi DTC of Fig. 3). The
# hexagonal field-weakening path (--set railway.drive.flux_path=
# hexagonal_in_field_weakening, direct self control) tracks the torque; with
# the voltage reserve left at 59.6 km/h its torque control keeps the 6 f1
# ripple near 6 N m (pure six-step: about 160 N m).
# Coasting (a `coast` segment): zero torque with the flux held (the inverter
# keeps switching; restart needs no re-magnetization, rotor time constant
# L_r/R_r = 0.47 s); pulse blocking: --set railway.drive.coasting=pulse_blocking.
# Speed loop (expected vs actual rotor speed): PI critically damped at
# 1 rad/s on the inertia one motor drives, J_eff = M_eq (r0/N)^2 / 4 = 47.8
# kg m2 (M_eq = 35 t + rotating parts 7.6 t), k_p = 2*1*J_eff, k_i = J_eff:
# a decade below the car-body modes (about 1.3 Hz), so the loop follows the
# vehicle's speed and does not act on its vibration.
[railway.drive]
motors_per_inverter = 2
dc_link_voltage = 1500.0
sampling_period = 25e-6
flux_reference = 2.75
flux_band = 0.01
torque_band = 10.0
voltage_limit_fraction = 1.0
breakdown_torque_fraction = 0.9
speed_kp = 95.6
speed_ki = 47.8
rotor_inertia = 6.0
supply = "inverter"
flux_path = "circular"
coasting = "zero_torque_flux_held"

[railway.drive.motor]
pole_pairs = 2
r_s = 0.111
r_r = 0.099
l_sigma_s = 1.511e-3
l_sigma_r = 1.511e-3
l_m = 45.03e-3

[railway.drive.rating]
line_voltage_rms = 1050.0
frequency_hz = 60.0
power = 190e3
max_speed_rpm = 4160.0

# Operations (speed profiles of the drives' speed loop). 59.6 km/h puts the
# rotor at 2360 rpm (39.3 Hz): 12 x rotor = 472 Hz and the mesh 16 x rotor =
# 629 Hz, the paper's 473 Hz and 628 Hz. Starting/braking rate 1.0 m/s2
# (typical metro service values; the paper gives none).
[railway.operations.uniform]
type = "constant"
speed_kmh = 59.6

[railway.operations.coasting]
type = "sequence"
initial_kmh = 59.6
segments = [{{ type = "coast", duration_s = 1.0e6 }}]

[railway.operations.traction]
type = "launch"
target_kmh = 59.6
accel_mps2 = 1.0

[railway.operations.braking]
type = "sequence"
initial_kmh = 59.6
segments = [{{ type = "brake", decel_mps2 = 1.0, target_kmh = 5.0 }}]

[railway.operations.run]
type = "sequence"
initial_kmh = 0.0
segments = [
  {{ type = "accelerate", target_kmh = 59.6, accel_mps2 = 1.0 }},
  {{ type = "cruise", duration_s = 6.0 }},
  {{ type = "brake", decel_mps2 = 1.0, target_kmh = 5.0 }},
]

# Running resistance (Appendix I): W_v of the 4M2T train split per car (mass
# terms with the car's own 35 t and motor-car coefficients, aerodynamic term
# over the 6 cars), 49 N/t starting resistance fading by 5 km/h; a force on
# the car body. The neighbouring cars are not simulated.
[railway.resistance]
simulated_car_is_motor = true
starting_resistance_n_per_t = 49.0
starting_fade_speed_kmh = 5.0
sign_regularisation_speed_m_s = 0.05

[railway.resistance.formation]
motor_cars = 4
trailer_cars = 2
motor_car_mass_t = 35.0
trailer_car_mass_t = 34.0

"#,
        rig = if rig {
            "# Rolling rig: the rails run backwards at this speed under the fixed car body.\nrig_speed_kmh = 59.6\n"
        } else {
            ""
        },
        ca = fe(p.contact_angle),
        fref = p.rated_tooth_force,
        tr = p.rated_torque,
        rbp = 1e3 * p.pinion_base_radius,
    );
    // Suspension.
    let _ = write!(
        t,
        r#"# ---------------------------------------------------------------------------
# Suspension (values per element, typical of B-type metro motor bogies):
# primary (axle box - frame, rubber-metal springs with vertical dampers):
#   k = 10.6 / 7.8 / 1.7 MN/m long./lat./vert., c = 10 / 10 / 15 kN s/m,
#   axle-box pitch stiffness 6.8e4 N m/rad (the spring pair at +-0.2 m);
# secondary (frame - car body, air springs at y = +-{sy} m):
#   k = 0.21 / 0.21 / 0.35 MN/m, c = 5 / 5 / 20 kN s/m (orifice damping);
# anti-roll bar 1.5 MN m/rad per bogie; lateral damper 30 kN s/m per bogie;
# traction rod 10 MN/m (c = 5 kN s/m) from frame to car body at the bogie
# centre; no anti-yaw dampers (uncommon on metros at 80 km/h).
# Motor hanger: 5e7 N/m and 5e6 N m/rad each way (bolted bracket with its
# rubber mounts), c = 2e4 N s/m and 1.2e3 N m s/rad (about 5 % damping).
# Gearbox suspension link: 1e7 N/m, 5 kN s/m, vertical, above the pinion.
# Coupling (gear type): 1.0e6 N m/rad torsional, 100 N m s/rad.
# Axle torsion: G I_p / L = 80.8 GPa x pi 0.18^4/32 m4 / 1.46 m = 5.7e6 N m/rad,
#   230 N m s/rad (1 % on the wheel-against-wheel mode).

"#,
        sy = p.spring_y
    );
    for &(k, xb) in &l.bogies {
        let fz = p.frame_z;
        for (side, y, load) in [("l", p.box_y, 0usize), ("r", -p.box_y, 1usize)] {
            for ax in l.axles.iter().filter(|a| a.bogie == k) {
                let i = ax.i;
                let _ = write!(
                    t,
                    r#"[elements.primary_{i}{side}]
type = "bushing"
link1 = "frame_{k}"
link2 = "ab{i}_{side}"
origin = {o}
stiffness = [10.6e6, 7.8e6, 1.7e6]
damping = [1.0e4, 1.0e4, 1.5e4]
rot_stiffness = [0.0, 6.8e4, 0.0]
rot_damping = [0.0, 50.0, 0.0]
preload = [0.0, 0.0, {pre}]
group = "primary"

"#,
                    o = arr([ax.x - xb, y, p.r0 - fz]),
                    pre = fe(-ld.primary[load]),
                );
            }
        }
        for (side, y) in [("l", p.spring_y), ("r", -p.spring_y)] {
            let _ = write!(
                t,
                r#"[elements.air_spring_{k}{side}]
type = "bushing"
link1 = "frame_{k}"
link2 = "car_body"
origin = {o}
stiffness = [0.21e6, 0.21e6, 0.35e6]
damping = [5.0e3, 5.0e3, 2.0e4]
rot_stiffness = [0.0, 0.0, 0.0]
rot_damping = [0.0, 0.0, 0.0]
preload = [0.0, 0.0, {pre}]
group = "secondary"

"#,
                o = arr([0.0, y, p.spring_z - fz]),
                pre = fe(ld.spring),
            );
        }
        let _ = write!(
            t,
            r#"[elements.anti_roll_{k}]
type = "bushing"
link1 = "frame_{k}"
link2 = "car_body"
origin = {o}
stiffness = [0.0, 0.0, 0.0]
damping = [0.0, 0.0, 0.0]
rot_stiffness = [1.5e6, 0.0, 0.0]
rot_damping = [0.0, 0.0, 0.0]
group = "secondary"

[elements.lateral_damper_{k}]
type = "spring_damper"
link1 = "frame_{k}"
point1 = [0.0, 0.35, 0.1]
link2 = "car_body"
point2 = {p2}
stiffness = 0.0
damping = 3.0e4
preload = 0.0
group = "secondary"

[elements.traction_rod_{k}]
type = "spring_damper"
link1 = "frame_{k}"
point1 = [0.3, 0.0, -0.05]
link2 = "car_body"
point2 = {p3}
stiffness = 1.0e7
damping = 5.0e3
preload = 0.0
group = "secondary"

"#,
            o = arr([0.0, 0.0, p.spring_z - fz]),
            p2 = arr([xb, -0.35, fz + 0.1 + dz]),
            p3 = arr([xb - 0.3, 0.0, fz - 0.05 + dz]),
        );
    }
    // Wheelsets.
    let _ = write!(
        t,
        "# ---------------------------------------------------------------------------\n# Wheelsets: two wheel halves joined by the axle torsion spring; each wheel on its rail.\n\n"
    );
    for ax in &l.axles {
        let i = ax.i;
        let _ = write!(
            t,
            r#"[elements.axle_torsion_{i}]
type = "joint_spring"
joint = "ws{i}_torsion"
stiffness = 5.7e6
damping = 230.0
preload = 0.0
group = "wheelset"

[elements.wheel_{i}l]
type = "wheel_rail"
wheel = "ws{i}_l"
centre = [0.0, 0.0, 0.0]
side = "left"
group = "wheel_rail"

[elements.wheel_{i}r]
type = "wheel_rail"
wheel = "ws{i}_r"
centre = [0.0, 0.0, 0.0]
side = "right"
group = "wheel_rail"

"#
        );
    }
    for ax in &l.axles {
        let i = ax.i;
        let k = ax.bogie;
        let xb = l.bogies.iter().find(|b| b.0 == k).unwrap().1;
        let a = p.gear_centre_distance;
        let _ = write!(
            t,
            r#"[elements.gearbox_link_{i}]
type = "spring_damper"
link1 = "gb{i}"
point1 = {lp1}
link2 = "frame_{k}"
point2 = {lp2}
stiffness = 1.0e7
damping = 5.0e3
preload = {lk}
group = "gearbox"

"#,
            lp1 = arr([ax.sigma * a, 0.0, p.link_above_pinion]),
            lp2 = arr([
                ax.x + ax.sigma * a - xb,
                p.gear_y,
                p.r0 + p.link_above_pinion + p.link_length - p.frame_z
            ]),
            lk = fe(ld.link),
        );
    }
    if transmission {
        let _ = write!(
            t,
            "# ---------------------------------------------------------------------------\n# Drive sets: motor on its hanger, coupling, gear mesh.\n\n"
        );
        for ax in &l.axles {
            let i = ax.i;
            let k = ax.bogie;
            let xb = l.bogies.iter().find(|b| b.0 == k).unwrap().1;
            let a = p.gear_centre_distance;
            let _ = write!(
                t,
                r#"[elements.motor_hanger_{i}]
type = "bushing"
link1 = "frame_{k}"
link2 = "motor_{i}"
origin = {o}
stiffness = [5.0e7, 5.0e7, 5.0e7]
damping = [2.0e4, 2.0e4, 2.0e4]
rot_stiffness = [5.0e6, 5.0e6, 5.0e6]
rot_damping = [1.2e3, 1.2e3, 1.2e3]
preload = [0.0, 0.0, {hp}]
group = "transmission"

[elements.coupling_{i}]
type = "shaft_coupling"
joint1 = "rotor_{i}_bearing"
joint2 = "pn{i}_bearing"
stiffness = 1.0e6
damping = 100.0
group = "transmission"

[elements.mesh_{i}]
type = "gear_mesh"
pinion_joint = "pn{i}_bearing"
gear_joint = "gb{i}_bearing"
helix_sign = 1.0
group = "transmission"

"#,
                o = arr([ax.x + ax.sigma * a - xb, p.motor_y, p.r0 - p.frame_z]),
                hp = fe(ld.hanger),
            );
        }
        for &(k, _) in &l.bogies {
            let rotors: Vec<String> = l
                .axles
                .iter()
                .filter(|a| a.bogie == k)
                .map(|a| format!("\"rotor_{}_bearing\"", a.i))
                .collect();
            let _ = write!(
                t,
                r#"# Inverter of bogie {k} (two motors in parallel). Switch traction off
# (power off, the drive line turns freely): --set switches.traction=false.
[elements.drive_{k}]
type = "traction_drive"
rotor_joints = [{r}]
reference = {{ type = "speed_profile" }}
group = "traction"

"#,
                r = rotors.join(", ")
            );
        }
    }
    if !rig {
        let _ = write!(
            t,
            r#"[elements.resistance]
type = "running_resistance"
link = "car_body"
point = {pt}

"#,
            pt = arr([0.0, 0.0, p.car_z + dz])
        );
    }
    // Sensors.
    let acc_rate = 5000.0;
    let _ = write!(
        t,
        "# ---------------------------------------------------------------------------\n# Sensors: accelerations (world axes: x longitudinal, y lateral, z vertical)\n# at {acc_rate} Hz (anti-alias filtered), drive signals at the step rate.\n\n"
    );
    for ax in &l.axles {
        for side in ["l", "r"] {
            let _ = write!(
                t,
                "[sensors.ab{i}_{side}_acc]\ntype = \"point_acceleration\"\nlink = \"ab{i}_{side}\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n",
                i = ax.i
            );
        }
    }
    for &(k, _) in &l.bogies {
        let _ = write!(
            t,
            "[sensors.frame_{k}_acc]\ntype = \"point_acceleration\"\nlink = \"frame_{k}\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n"
        );
    }
    // Where a test engineer mounts the accelerometers: on the axle-box tops
    // (above the bearing, 0.15 m over the axle centre) and on the frame at
    // the motor seats (the hanger's attachment, where the motor's reaction
    // enters the frame) and at the gearbox suspension points (the link's
    // upper end); lateral and vertical.
    let _ = write!(
        t,
        "# Test-engineer positions: axle-box tops, frame at the motor seats and at the\n# gearbox suspension points (lateral y and vertical z).\n\n"
    );
    for ax in &l.axles {
        for side in ["l", "r"] {
            let _ = write!(
                t,
                "[sensors.ab{i}_{side}_top_acc]\ntype = \"point_acceleration\"\nlink = \"ab{i}_{side}\"\npoint = [0.0, 0.0, {h}]\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n",
                i = ax.i,
                h = fe(AXLE_BOX_TOP_M),
            );
        }
    }
    for ax in &l.axles {
        let i = ax.i;
        let k = ax.bogie;
        let xb = l.bogies.iter().find(|b| b.0 == k).unwrap().1;
        let a = p.gear_centre_distance;
        let seat = arr([ax.x + ax.sigma * a - xb, p.motor_y, p.r0 - p.frame_z]);
        let link = arr([
            ax.x + ax.sigma * a - xb,
            p.gear_y,
            p.r0 + p.link_above_pinion + p.link_length - p.frame_z,
        ]);
        let _ = write!(
            t,
            "[sensors.frame_{k}_motor_seat_{i}_acc]\ntype = \"point_acceleration\"\nlink = \"frame_{k}\"\npoint = {seat}\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n[sensors.frame_{k}_gearbox_link_{i}_acc]\ntype = \"point_acceleration\"\nlink = \"frame_{k}\"\npoint = {link}\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n"
        );
    }
    if !rig {
        for (nm, x) in [("front", p.bogie_x), ("centre", 0.0), ("rear", -p.bogie_x)] {
            let _ = write!(
                t,
                "# Car-body floor (1.1 m above rail) {nm}.\n[sensors.car_{nm}_acc]\ntype = \"point_acceleration\"\nlink = \"car_body\"\npoint = {pt}\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n",
                pt = arr([x, 0.0, 1.1 + dz])
            );
        }
        let _ = write!(
            t,
            "[sensors.car_speed]\ntype = \"point_velocity\"\nlink = \"car_body\"\npoint = {pt}\naxes = \"world\"\ncomponents = \"x\"\nrate_hz = 100.0\n\n[sensors.resistance]\ntype = \"element\"\nelement = \"resistance\"\nrate_hz = 100.0\n\n",
            pt = arr([0.0, 0.0, p.car_z + dz])
        );
    }
    for ax in &l.axles {
        let i = ax.i;
        let _ = write!(
            t,
            "[sensors.pn{i}_acc]\ntype = \"point_acceleration\"\nlink = \"pn{i}\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"z\"\nrate_hz = {acc_rate:.1}\n\n[sensors.motor_{i}_acc]\ntype = \"point_acceleration\"\nlink = \"motor_{i}\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"xyz\"\nrate_hz = {acc_rate:.1}\n\n"
        );
    }
    if transmission {
        let _ = write!(
            t,
            "[sensors.mesh_1]\ntype = \"element\"\nelement = \"mesh_1\"\noutputs = [\"force\", \"mesh_frequency\"]\nrate_hz = {acc_rate:.1}\n\n[sensors.coupling_1]\ntype = \"element\"\nelement = \"coupling_1\"\noutputs = [\"torque\"]\nrate_hz = {acc_rate:.1}\n\n"
        );
        for &(k, _) in &l.bogies {
            let _ = write!(
                t,
                "[sensors.drive_{k}]\ntype = \"element\"\nelement = \"drive_{k}\"\nrate_hz = 10000.0\n\n"
            );
        }
        // Motor hanger 1 moment about the lateral axis: the stator's reaction
        // torque where it enters the frame (tests/metro_mechanisms.rs).
        let _ = write!(
            t,
            "[sensors.motor_hanger_1]\ntype = \"element\"\nelement = \"motor_hanger_1\"\noutputs = [\"ty\"]\nrate_hz = 10000.0\n\n"
        );
    }
    let _ = write!(
        t,
        "[sensors.wheel_1l]\ntype = \"element\"\nelement = \"wheel_1l\"\noutputs = [\"normal\", \"longitudinal\", \"lateral\", \"lateral_offset\"]\nrate_hz = 1000.0\n\n[sensors.wheel_1r]\ntype = \"element\"\nelement = \"wheel_1r\"\noutputs = [\"normal\", \"longitudinal\", \"lateral\", \"lateral_offset\"]\nrate_hz = 1000.0\n\n"
    );
    // Analyses (emvib run --plots DIR): one spectrum per figure family.
    let trace = if transmission {
        "[analysis.traces.rotor]\nchannel = \"drive_1.speed_1\"\nhz_per_unit = 0.15915494309189535\n\n".to_string()
    } else {
        format!(
            "# Rotor frequency from the car speed (the rotors are welded in this variant).\n[analysis.traces.rotor]\nchannel = \"car_speed.x\"\nhz_per_unit = {}\n\n",
            101.0 / 16.0 / (2.0 * PI * p.r0)
        )
    };
    t.push_str("# ---------------------------------------------------------------------------\n# Spectra (Welch, 0.5 s Hann segments after the start-up) and the pinion's time-frequency\n# map, with the 12x rotor and mesh (16x rotor) lines: emvib run ... --plots DIR.\n");
    t.push_str(&trace);
    let lines = "lines = [\n  { orders = { rotor = 12.0 }, label = \"12x rotor\" },\n  { orders = { rotor = 16.0 }, label = \"mesh 16x rotor\" },\n]\n\n";
    let mut spectra: Vec<(&str, Vec<String>, f64)> = vec![
        (
            "frame_lateral",
            l.bogies
                .iter()
                .map(|b| format!("frame_{}_acc.y", b.0))
                .collect(),
            1000.0,
        ),
        (
            "frame_vertical",
            l.bogies
                .iter()
                .map(|b| format!("frame_{}_acc.z", b.0))
                .collect(),
            1000.0,
        ),
        (
            "frame_longitudinal",
            l.bogies
                .iter()
                .map(|b| format!("frame_{}_acc.x", b.0))
                .collect(),
            1000.0,
        ),
        ("axle_box_lateral", vec!["ab1_l_acc.y".into()], 1000.0),
        ("axle_box_vertical", vec!["ab1_l_acc.z".into()], 1000.0),
        ("axle_box_longitudinal", vec!["ab1_l_acc.x".into()], 1000.0),
    ];
    if !rig {
        for (n, c) in [
            ("car_body_vertical", "z"),
            ("car_body_lateral", "y"),
            ("car_body_longitudinal", "x"),
        ] {
            spectra.push((n, vec![format!("car_centre_acc.{c}")], 100.0));
        }
    }
    if transmission {
        spectra.push(("motor_torque", vec!["drive_1.torque_1".into()], 2500.0));
    }
    for (n, ch, fmax) in spectra {
        let chs: Vec<String> = ch.iter().map(|c| format!("\"{c}\"")).collect();
        let _ = write!(
            t,
            "[analysis.spectra.{n}]\nchannels = [{}]\nstart_s = {start:.1}\nsegment_s = 0.5\nf_max_hz = {fmax:.1}\n{lines}",
            chs.join(", "),
            start = if rig { 0.5 } else { 2.0 }
        );
    }
    let _ = write!(
        t,
        "[analysis.spectrograms.pinion_vertical]\nchannel = \"pn1_acc.z\"\nscaling = \"psd\"\nsegment_s = 0.2\noverlap = 0.75\nf_max_hz = 1000.0\nrange_db = 80.0\n{lines}"
    );
    t.push_str("# Switches (all on by default): --set switches.track=false runs on a perfect\n# track, --set switches.traction=false switches the drives off (power off).\n[switches]\n\n");
    let _ = write!(
        t,
        r#"# Step 1e-4 s as in Appendix I; 10 s at uniform speed.
[scenario]
duration = {dur:.1}
dt = 1.0e-4
output_rate_hz = 1000.0
display_rate_hz = 50.0
equilibrium = true
seed = 1
"#,
        dur = if rig { 2.0 } else { 10.0 }
    );
    t
}

fn main() {
    let mut p = params();
    let gm = emvib::drivetrain::GearMesh::new(&emvib::drivetrain::GearMeshSpec::metro_default())
        .unwrap();
    p.gear_centre_distance = gm.geometry().centre_distance;
    let rated = emvib::machines::induction::rated_point(
        &emvib::machines::induction::ImParams::metro_appendix_ii(),
        &emvib::machines::induction::ImRating::metro_appendix_ii(),
    )
    .unwrap();
    p.rated_torque = rated.torque;
    p.pinion_base_radius = gm.geometry().base_radius_pinion;
    p.rated_tooth_force = rated.torque / p.pinion_base_radius;
    let hertz = HertzContact::new(&HertzSpec {
        contact_angle_rad: p.contact_angle,
        ..HertzSpec::metro_default()
    })
    .unwrap();
    for (v, name) in [
        (Variant::Car, "metro_car"),
        (Variant::NoTransmission, "metro_car_no_transmission"),
        (Variant::BogieRig, "metro_bogie_rig"),
    ] {
        let l = layout(&p, v);
        let ld = loads(&p, v, &hertz);
        std::fs::write(format!("urdf/{name}.urdf"), urdf(&p, v, &l, &ld)).unwrap();
        std::fs::write(format!("models/{name}.toml"), toml(&p, v, &l, &ld)).unwrap();
        println!(
            "{name}: car body {:.0} kg, wheel loads {:.0}/{:.0} N, Hertz approach {:.4} mm",
            p.car_body.m,
            ld.wheel[0],
            ld.wheel[1],
            1e3 * ld.dz
        );
    }
}
