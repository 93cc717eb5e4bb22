//! Generalized-coordinate access to the world state: save/restore, tangent
//! displacements, velocities, and DOF names.

use super::*;
use crate::model::urdf::JointKind;
use rapier3d_f64::dynamics::MultibodyJoint;

/// A saved state (positions and velocities; element internal states are not included).
#[derive(Clone)]
pub struct SavedState {
    multibodies: Vec<(Vec<MultibodyJoint>, Vec<f64>)>,
    free: Vec<(Pose, DVec3, DVec3)>,
    t: f64,
}

/// The multibody `mi` of a joint set.
fn multibody(set: &MultibodyJointSet, mi: MultibodyIndex) -> &Multibody {
    set.get_multibody(mi).expect("multibody")
}

/// The multibody `mi` of a joint set, mutable.
fn multibody_mut(set: &mut MultibodyJointSet, mi: MultibodyIndex) -> &mut Multibody {
    set.get_multibody_mut(mi).expect("multibody")
}

impl World {
    /// Saves positions and velocities.
    pub fn save_state(&self) -> SavedState {
        let mut multibodies = Vec::new();
        let mut free = Vec::new();
        for bl in &self.blocks {
            match bl.kind {
                BlockKind::Multibody(mi) => {
                    let mb = multibody(&self.phys.multibody_joints, mi);
                    let joints = mb.links().map(|l| *l.joint()).collect();
                    multibodies.push((joints, mb.generalized_velocity().iter().copied().collect()));
                }
                BlockKind::Free(b) => {
                    let rb = &self.phys.bodies[self.handles[b]];
                    free.push((*rb.position(), rb.linvel(), rb.angvel()));
                }
            }
        }
        SavedState {
            multibodies,
            free,
            t: self.t,
        }
    }

    /// Restores a saved state and refreshes the state view.
    pub fn restore_state(&mut self, s: &SavedState) {
        let (mut im, mut ifr) = (0, 0);
        for bl in self.blocks.clone() {
            match bl.kind {
                BlockKind::Multibody(mi) => {
                    let (joints, vel) = &s.multibodies[im];
                    im += 1;
                    let mb = multibody_mut(&mut self.phys.multibody_joints, mi);
                    for (k, j) in joints.iter().enumerate() {
                        mb.link_mut(k).expect("link").joint = *j;
                    }
                    mb.generalized_velocity_mut().copy_from_slice(vel);
                    mb.forward_kinematics(&self.phys.bodies, false);
                    mb.update_rigid_bodies(&mut self.phys.bodies, true);
                }
                BlockKind::Free(b) => {
                    let (p, v, w) = s.free[ifr];
                    ifr += 1;
                    let rb = &mut self.phys.bodies[self.handles[b]];
                    rb.set_position(p, false);
                    rb.set_linvel(v, false);
                    rb.set_angvel(w, false);
                }
            }
        }
        self.t = s.t;
        self.refresh();
    }

    /// Applies a tangent displacement `dq` (length `ndofs`) to the positions.
    pub fn displace(&mut self, dq: &[f64]) {
        self.per_block(
            dq,
            |mb, bodies, d| {
                mb.apply_displacements(d);
                mb.forward_kinematics(bodies, false);
                mb.update_rigid_bodies(bodies, true);
            },
            |rb, d| {
                let p = *rb.position();
                let r = quat_from_rotation_vector(DVec3::new(d[3], d[4], d[5])) * p.rotation;
                let np =
                    Pose::from_parts(p.translation + DVec3::new(d[0], d[1], d[2]), r.normalize());
                rb.set_position(np, false);
            },
        );
    }

    /// Hands each block its slice of `v` (length `ndofs`): a multibody with
    /// the body set, or a free body; then refreshes the state view.
    fn per_block(
        &mut self,
        v: &[f64],
        mut multi: impl FnMut(&mut Multibody, &mut RigidBodySet, &[f64]),
        mut free: impl FnMut(&mut RigidBody, &[f64]),
    ) {
        assert_eq!(v.len(), self.ndofs);
        for bl in self.blocks.clone() {
            let d = &v[bl.offset..bl.offset + bl.ndofs];
            match bl.kind {
                BlockKind::Multibody(mi) => multi(
                    multibody_mut(&mut self.phys.multibody_joints, mi),
                    &mut self.phys.bodies,
                    d,
                ),
                BlockKind::Free(b) => free(&mut self.phys.bodies[self.handles[b]], d),
            }
        }
        self.refresh();
    }

    /// Generalized velocities in the global layout.
    pub fn velocities(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.ndofs];
        for bl in &self.blocks {
            match bl.kind {
                BlockKind::Multibody(mi) => {
                    let mb = multibody(&self.phys.multibody_joints, mi);
                    v[bl.offset..bl.offset + bl.ndofs]
                        .copy_from_slice(mb.generalized_velocity().as_slice());
                }
                BlockKind::Free(b) => {
                    let rb = &self.phys.bodies[self.handles[b]];
                    let (l, a) = (rb.linvel(), rb.angvel());
                    v[bl.offset..bl.offset + 6].copy_from_slice(&[l.x, l.y, l.z, a.x, a.y, a.z]);
                }
            }
        }
        v
    }

    /// Sets generalized velocities and refreshes the state view.
    pub fn set_velocities(&mut self, v: &[f64]) {
        self.per_block(
            v,
            |mb, _, d| mb.generalized_velocity_mut().copy_from_slice(d),
            |rb, d| {
                rb.set_linvel(DVec3::new(d[0], d[1], d[2]), false);
                rb.set_angvel(DVec3::new(d[3], d[4], d[5]), false);
            },
        );
    }

    /// Global DOF index of a joint's first coordinate.
    pub fn joint_dof(&self, joint: usize) -> usize {
        let (block, _, off) = self.joint_dofs[joint];
        self.blocks[block].offset + off
    }

    /// Global DOF index of a free or root body's first coordinate, if it has its own 6 DOF.
    pub fn body_dof(&self, body: usize) -> Option<usize> {
        match self.dynamics[body] {
            BodyDyn::Free { block } => Some(self.blocks[block].offset),
            BodyDyn::Link { block, link: 0 } => Some(self.blocks[block].offset),
            _ => None,
        }
    }
}

pub(super) fn dof_names(w: &World) -> Vec<String> {
    let mut names = vec![String::new(); w.ndofs];
    let six = ["x", "y", "z", "rx", "ry", "rz"];
    for (b, d) in w.dynamics.iter().enumerate() {
        if let Some(off) = w.body_dof(b) {
            let _ = d;
            for (k, s) in six.iter().enumerate() {
                names[off + k] = format!("{}.{s}", w.model.bodies[b].name);
            }
        }
    }
    for (k, j) in w.model.joints.iter().enumerate() {
        let off = w.joint_dof(k);
        let sub: &[&str] = match j.kind {
            JointKind::Planar => &["x", "y", "theta"],
            JointKind::Spherical => &["rx", "ry", "rz"],
            _ => &["q"],
        };
        for (i, s) in sub.iter().enumerate() {
            names[off + i] = format!("{}.{s}", j.name);
        }
    }
    names
}
