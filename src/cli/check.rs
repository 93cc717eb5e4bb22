//! `emvib check`: load and validate a model, print its structure.
use super::{ModelArgs, load};
use crate::error::Result;
use crate::model::{BodyParent, Model};
use crate::world::{InputKind, InputSpec, World};
use std::sync::Arc;

/// Load and validate a model; print its structure.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib check models/quarter_car.toml
  emvib check models/metro_car.toml --set switches.traction=false

Prints bodies, joints, loop closures, DOF, mass, force elements with their
output channels and units, sensor channels (rate, unit), inputs and the scenario.")]
pub struct CheckCmd {
    #[command(flatten)]
    pub m: ModelArgs,
}

impl CheckCmd {
    pub fn exec(self) -> Result<u8> {
        let CheckCmd { m } = self;
        {
            let model = load(&m, &[])?;
            check(&model)?;
            // Everything `run` checks before its first step, too.
            if let Some(l) = super::checks::like_run(&model)? {
                println!(
                    "step: dt = {:.3e} s; stability limit {:.3e} s (mode at {:.1} Hz)",
                    model.desc.scenario.dt, l.dt_max, l.frequency_hz
                );
            }
            Ok(0)
        }
    }
}

/// Resolves `[analysis]` against the channels (as `run` does) and lists its
/// spectra and maps with their order lines.
fn print_analysis(model: &Model, channels: &[crate::sensor::Channel]) -> Result<()> {
    let Some(a) = &model.desc.analysis else {
        return Ok(());
    };
    let p = crate::analysis::plan(a, channels)
        .map_err(|e| crate::error::Error::input(&model.path, e))?;
    println!(
        "analysis: {} traces, {} spectra, {} maps (written by run --plots DIR)",
        p.traces.len(),
        p.spectra.len(),
        p.maps.len()
    );
    let lines = |l: &[crate::analysis::lines::Line]| {
        l.iter()
            .map(|x| x.label.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for s in &p.spectra {
        println!(
            "  spectrum_{:<22} {}  lines: {}",
            s.name,
            s.desc.channels.join(", "),
            lines(&s.lines)
        );
    }
    for m in &p.maps {
        println!(
            "  stft_{:<26} {}  lines: {}",
            m.name,
            m.desc.channel,
            lines(&m.lines)
        );
    }
    Ok(())
}

/// `emvib check`.
pub fn check(model: &Model) -> Result<()> {
    let w = crate::world::World::new(Arc::new(model.clone()))?;
    println!("model '{}' ({})", model.name, model.path.display());
    println!(
        "URDF {} — {} links, {} joints",
        model.urdf.path.display(),
        model.urdf.links.len(),
        model.urdf.joints.len()
    );
    print_bodies(model);
    print_joints_and_dofs(model, &w);
    print_elements(model, &w);
    let sensors = crate::sensor::SensorSet::new(&w)?;
    println!("sensor channels ({}):", sensors.channels.len());
    for c in &sensors.channels {
        println!(
            "  {:<32} {:>8} Hz  [{}]",
            c.name,
            c.rate_hz,
            if c.unit.is_empty() { "?" } else { c.unit }
        );
    }
    print_analysis(model, &sensors.channels)?;
    if !w.inputs.is_empty() {
        println!("inputs:");
        for i in &w.inputs {
            println!("  {:<24} {}", i.name, input_description(model, &w, i));
        }
    }
    if let Some(d) = &model.desc.driver {
        println!(
            "driver: speed of '{}', {:?}, torque demands into {}",
            d.speed_link,
            d.profile,
            d.torque_inputs.join(", ")
        );
    }
    let s = &model.desc.scenario;
    println!(
        "scenario: {} s at dt = {} s, outputs at {} Hz, equilibrium start: {}",
        s.duration, s.dt, s.output_rate_hz, s.equilibrium
    );
    for wmsg in &model.warnings {
        println!("warning: {wmsg}");
    }
    Ok(())
}

/// Prints the bodies with their mass, parent and URDF links.
fn print_bodies(model: &Model) {
    println!(
        "bodies ({}; fixed joints merged, body 0 = world):",
        model.bodies.len()
    );
    for (b, body) in model.bodies.iter().enumerate() {
        let kind = match body.parent {
            BodyParent::Ground => "ground".to_string(),
            BodyParent::Welded => "welded to world".to_string(),
            BodyParent::Free => "free body (6 DOF, tied by force elements)".to_string(),
            BodyParent::Joint(j) => format!(
                "child of {} joint '{}'",
                model.joints[j].kind.name(),
                model.joints[j].name
            ),
        };
        let links: Vec<&str> = body
            .links
            .iter()
            .map(|&l| model.urdf.links[l].name.as_str())
            .collect();
        println!(
            "  [{b}] {:<20} {:>10.3} kg  {kind}  links: {}",
            body.name,
            body.mass,
            links.join(", ")
        );
    }
}

/// Prints the multibody joints, the loop closures, the DOF count and the total mass.
fn print_joints_and_dofs(model: &Model, w: &World) {
    println!("multibody joints ({}):", model.joints.len());
    for j in &model.joints {
        println!(
            "  {:<24} {:<10} {} DOF  {} → {}",
            j.name,
            j.kind.name(),
            j.ndofs,
            model.bodies[j.parent_body].name,
            model.bodies[j.child_body].name
        );
    }
    let nc = w.n_constraints();
    println!(
        "loop closures ({}, {} scalar constraints):",
        w.loops.len(),
        nc
    );
    for l in &w.loops {
        println!(
            "  {:<24} {} ↔ {} ({} locked)",
            l.name,
            model.bodies[l.body1].name,
            model.bodies[l.body2].name,
            l.locked.count_ones()
        );
    }
    let tree = model.tree_dofs();
    println!(
        "degrees of freedom: {} (tree) − {} (loop constraints) = {}",
        tree,
        nc,
        tree as isize - nc as isize
    );
    println!("total mass: {:.3} kg", model.total_mass());
}

/// Prints the force elements with their bodies and output channels.
fn print_elements(model: &Model, w: &World) {
    println!("force elements ({}):", w.elements.len());
    for (e, on) in w.elements.iter().zip(&w.enabled) {
        let bodies: Vec<&str> = e
            .bodies()
            .iter()
            .map(|&b| model.bodies[b].name.as_str())
            .collect();
        println!(
            "  {:<28} {:<14} {}{}",
            e.name(),
            e.type_name(),
            bodies.join(" ↔ "),
            if *on { "" } else { "  [switched off]" }
        );
        let names = e.outputs();
        if !names.is_empty() {
            let units = e.output_units();
            let list: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(k, n)| {
                    let u = units
                        .get(k)
                        .copied()
                        .unwrap_or_else(|| crate::sensor::unit_by_name(n));
                    format!("{n} [{}]", if u.is_empty() { "?" } else { u })
                })
                .collect();
            println!("      outputs: {}", list.join(", "));
        }
    }
}

/// What an input drives, in words.
fn input_description(model: &Model, w: &World, i: &InputSpec) -> String {
    match &i.kind {
        InputKind::Force { element } => {
            format!(
                "force or torque [N or N m] of element '{}'",
                w.elements[*element].name()
            )
        }
        InputKind::Road { slot } => {
            let under: Vec<&str> = w
                .elements
                .iter()
                .filter(|e| e.excitation_slot() == Some(*slot))
                .map(|e| e.name())
                .collect();
            format!("road height [m] under {}", under.join(", "))
        }
        InputKind::Prescribed {
            body,
            direction,
            free,
        } => format!(
            "prescribed motion [m] of body '{}' along ({:.3}, {:.3}, {:.3}){}",
            model.bodies[*body].name,
            direction.x,
            direction.y,
            direction.z,
            if *free {
                ", other DOF free"
            } else {
                ", other DOF held"
            }
        ),
        InputKind::Signal => "signal read by elements".to_string(),
    }
}
