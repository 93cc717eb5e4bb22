//! Every registered element kind obeys the element contract: its wrenches
//! balance (action equals reaction) where it acts between bodies, a
//! conservative element's generalized force is −∇V (central differences),
//! its velocity-dependent force does no positive work, its outputs match
//! their names, and evaluation has no side effects. The test walks the
//! registry and fails for a kind without a case here.

use emvib::force::registry::KINDS;
use emvib::force::{ForceElement, Forces};
use emvib::world::World;
use std::path::Path;
use std::sync::Arc;

/// Where the element's reaction goes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reaction {
    /// Between the model's bodies (the ground included): net wrench zero.
    Internal,
    /// On something outside the model (road, rail, air): not checked.
    External,
}

struct Case {
    kind: &'static str,
    /// Shipped model holding an element of the kind (the first one is tested).
    model: &'static str,
    reaction: Reaction,
    /// Forces at rest are −∇V of its `potential_energy`.
    conservative: bool,
    /// Its velocity-dependent forces dissipate (no drives, no slip laws with
    /// internal state).
    passive: bool,
}

const CASES: &[Case] = &[
    Case {
        kind: "spring_damper",
        model: "quarter_car.toml",
        reaction: Reaction::Internal,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "point_tyre",
        model: "quarter_car.toml",
        reaction: Reaction::External,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "joint_spring",
        model: "four_hub_ev.toml",
        reaction: Reaction::Internal,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "bushing",
        model: "four_hub_ev.toml",
        reaction: Reaction::Internal,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "bearing",
        model: "four_hub_ev.toml",
        reaction: Reaction::Internal,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "hub_motor",
        model: "four_hub_ev.toml",
        reaction: Reaction::Internal,
        conservative: false,
        passive: false,
    },
    Case {
        kind: "air_resistance",
        model: "four_hub_ev.toml",
        reaction: Reaction::External,
        conservative: false,
        passive: true,
    },
    Case {
        kind: "magic_formula",
        model: "four_hub_ev.toml",
        reaction: Reaction::External,
        conservative: false,
        passive: false,
    },
    Case {
        kind: "three_axis_tyre",
        model: "six_by_six.toml",
        reaction: Reaction::External,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "wheel_rail",
        model: "metro_bogie_rig.toml",
        reaction: Reaction::External,
        conservative: false,
        passive: false,
    },
    Case {
        kind: "gear_mesh",
        model: "metro_bogie_rig.toml",
        reaction: Reaction::Internal,
        conservative: false,
        passive: true,
    },
    Case {
        kind: "shaft_coupling",
        model: "metro_bogie_rig.toml",
        reaction: Reaction::Internal,
        conservative: true,
        passive: true,
    },
    Case {
        kind: "traction_drive",
        model: "metro_bogie_rig.toml",
        reaction: Reaction::Internal,
        conservative: false,
        passive: false,
    },
    Case {
        kind: "running_resistance",
        model: "metro_car.toml",
        reaction: Reaction::External,
        conservative: false,
        passive: true,
    },
];

fn world(file: &str) -> World {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(file);
    let m = emvib::model::load(&p, &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
    World::new(Arc::new(m)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// Forces of one element at the world's current state.
fn forces(w: &World, e: &dyn ForceElement) -> Forces {
    let mut f = Forces::new(w.body_states().len());
    e.add_forces(&w.view(), &mut f);
    f
}

/// Generalized force of one element: `Jᵀ w` without gravity.
fn generalized(w: &World, e: &dyn ForceElement) -> Vec<f64> {
    let q = w.generalized_forces(&forces(w, e));
    let g = w.generalized_forces(&Forces::new(w.body_states().len()));
    (q - g).iter().copied().collect()
}

/// A deterministic pseudo-random sequence in [−1, 1].
fn wiggle(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 * 2.0 - 1.0
        })
        .collect()
}

fn check(case: &Case, w: &mut World) {
    let name = case.kind;
    let k = w
        .elements
        .iter()
        .position(|e| e.type_name() == case.kind)
        .unwrap_or_else(|| panic!("{}: no {name} element", case.model));
    let n = w.ndofs;
    let saved = w.save_state();
    // A small displacement and velocity off the URDF pose, so nothing is at a
    // symmetric point.
    let dq: Vec<f64> = wiggle(n, 1).iter().map(|x| 1e-5 * x).collect();
    w.displace(&dq);
    let at = w.save_state();
    let v: Vec<f64> = wiggle(n, 2).iter().map(|x| 1e-2 * x).collect();
    w.set_velocities(&v);
    let e = &*w.elements[k];

    // Outputs: as many values as names, twice the same.
    let names = e.outputs();
    let mut out = Vec::new();
    e.eval_outputs(&w.view(), &mut out);
    assert_eq!(out.len(), names.len(), "{name}: outputs vs names");
    let mut again = Vec::new();
    e.eval_outputs(&w.view(), &mut again);
    assert_eq!(
        out.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        again.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        "{name}: outputs changed between two evaluations"
    );

    // No side effects: the same forces, bit for bit, evaluated twice.
    let f1 = forces(w, e);
    let f2 = forces(w, e);
    for b in 0..f1.f.len() {
        assert_eq!(
            f1.f[b].to_array().map(f64::to_bits),
            f2.f[b].to_array().map(f64::to_bits)
        );
        assert_eq!(
            f1.tau[b].to_array().map(f64::to_bits),
            f2.tau[b].to_array().map(f64::to_bits)
        );
    }
    let scale =
        f1.f.iter()
            .chain(&f1.tau)
            .map(|x| x.length())
            .fold(1.0, f64::max);

    // Action equals reaction: net force and net moment about the origin.
    if case.reaction == Reaction::Internal {
        let s = w.body_states();
        let mut net_f = emvib::math::DVec3::ZERO;
        let mut net_m = emvib::math::DVec3::ZERO;
        for ((f, tau), sb) in f1.f.iter().zip(&f1.tau).zip(s.iter()) {
            net_f += *f;
            net_m += *tau + sb.pose.translation.cross(*f);
        }
        let lever = s
            .iter()
            .map(|b| b.pose.translation.length())
            .fold(1.0, f64::max);
        assert!(
            net_f.length() <= 1e-9 * scale,
            "{name}: net force {net_f:?} (scale {scale:.3e})"
        );
        assert!(
            net_m.length() <= 1e-9 * scale * lever,
            "{name}: net moment {net_m:?} (scale {scale:.3e})"
        );
    }

    // Dissipation: the velocity-dependent part does no positive work.
    if case.passive {
        let q_v = generalized(w, e);
        w.restore_state(&at);
        let e = &*w.elements[k];
        let q_0 = generalized(w, e);
        let p: f64 = (0..n).map(|i| (q_v[i] - q_0[i]) * v[i]).sum();
        let size: f64 = (0..n).map(|i| (q_v[i] * v[i]).abs()).sum::<f64>() + 1e-300;
        assert!(p <= 1e-9 * size, "{name}: damping power {p:.3e} > 0");
    }

    // Conservative: Q = −∂V/∂q at rest, by central differences.
    if case.conservative {
        w.restore_state(&at);
        let e = &*w.elements[k];
        let q = generalized(w, e);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        let qmax = q.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            e.potential_energy(&w.view()).abs() > 0.0 || qmax == 0.0,
            "{name}: a conservative element without energy"
        );
        for i in 0..n {
            let mut d = vec![0.0; n];
            d[i] = h;
            w.restore_state(&at);
            w.displace(&d);
            let vp = w.elements[k].potential_energy(&w.view());
            d[i] = -h;
            w.restore_state(&at);
            w.displace(&d);
            let vm = w.elements[k].potential_energy(&w.view());
            let grad = (vp - vm) / (2.0 * h);
            worst = worst.max((q[i] + grad).abs());
        }
        assert!(
            worst <= 1e-4 * qmax.max(1.0),
            "{name}: |Q + ∇V| = {worst:.3e} (|Q| ≤ {qmax:.3e})"
        );
    }
    w.restore_state(&saved);
}

#[test]
fn every_registered_kind_has_a_case() {
    for k in KINDS {
        assert!(
            CASES.iter().any(|c| c.kind == k.type_name),
            "element kind '{}' has no conformance case in tests/element_conformance.rs",
            k.type_name
        );
    }
    for c in CASES {
        assert!(
            KINDS.iter().any(|k| k.type_name == c.kind),
            "case '{}' names no registered kind",
            c.kind
        );
    }
}

#[test]
fn every_kind_obeys_the_element_contract() {
    let mut models: Vec<&str> = CASES.iter().map(|c| c.model).collect();
    models.dedup();
    for file in models {
        let mut w = world(file);
        for case in CASES.iter().filter(|c| c.model == file) {
            check(case, &mut w);
        }
    }
}
