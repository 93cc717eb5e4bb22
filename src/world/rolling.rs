//! Rolling-start velocities from body twists: every moving body gets the
//! forward velocity V x̂ plus, where a spin ω about an axis through point p is
//! given, the angular velocity ω and the centre-of-mass velocity
//! V x̂ + ω × (c − p). A free body takes its twist directly; the joint
//! velocities of a multibody solve `J q̇ = twist` for all its links in the
//! least-squares sense (exact when the twists are kinematically consistent,
//! which the residual check confirms). Domains compute the spins (wheels
//! rolling without slip, pinions at the gear ratio) in their start hooks.

use super::*;

impl World {
    /// A wheel's body, spin axis and centre, in the world at the current
    /// pose (`axle` and `centre` in the wheel link's frame, `axle` default
    /// `[0, 1, 0]`).
    pub(crate) fn wheel_axis(
        &self,
        wheel: &str,
        axle: Option<[f64; 3]>,
        centre: [f64; 3],
        what: &str,
    ) -> Result<(usize, DVec3, DVec3)> {
        let model = &self.model;
        let lf = model.resolve_link(wheel, what)?;
        let x0 = self.body_states()[lf.body].pose;
        let axle_l = DVec3::from_array(axle.unwrap_or([0.0, 1.0, 0.0])).normalize();
        let axle = x0.rotation * (lf.x_body_link.rotation * axle_l);
        let c = tp(&x0, model.point_in_body(lf, centre));
        Ok((lf.body, axle, c))
    }

    /// Sets every generalized velocity from the forward speed `v0` [m/s] and
    /// per-body spins `(ω [rad/s, world], a point on the spin axis [m, world])`.
    pub fn set_rolling_velocities(
        &mut self,
        v0: f64,
        spin: &[Option<(DVec3, DVec3)>],
    ) -> Result<()> {
        let nb = self.model.bodies.len();
        let v_lin = DVec3::new(v0, 0.0, 0.0);
        let states = self.body_states().to_vec();
        let twist = |b: usize| -> [f64; 6] {
            let com = states[b].pose.translation;
            let (om, v) = match spin[b] {
                Some((om, p)) => (om, v_lin + om.cross(com - p)),
                None => (DVec3::ZERO, v_lin),
            };
            [v.x, v.y, v.z, om.x, om.y, om.z]
        };
        let mut vel = vec![0.0; self.ndofs];
        for (bi, bl) in self.blocks.iter().enumerate() {
            match bl.kind {
                BlockKind::Free(b) => {
                    vel[bl.offset..bl.offset + 6].copy_from_slice(&twist(b));
                }
                BlockKind::Multibody(_) => {
                    let members: Vec<usize> = (0..nb)
                        .filter(|&b| {
                            matches!(self.dynamics[b], BodyDyn::Link { block, .. } if block == bi)
                        })
                        .collect();
                    let n = bl.ndofs;
                    let mut a = DMatrix::zeros(6 * members.len(), n);
                    let mut t = DVector::zeros(6 * members.len());
                    for (k, &b) in members.iter().enumerate() {
                        let Some((_, j)) = self.body_jacobian(b) else {
                            continue;
                        };
                        a.view_mut((6 * k, 0), (6, n)).copy_from(&j);
                        let tw = twist(b);
                        for i in 0..6 {
                            t[6 * k + i] = tw[i];
                        }
                    }
                    let x = a
                        .clone()
                        .svd(true, true)
                        .solve(&t, 1e-12)
                        .map_err(|e| Error::simulation(0.0, format!("rolling start: {e}")))?;
                    let res = (&a * &x - &t).amax();
                    if res > 1e-6 * (1.0 + t.amax()) {
                        let names: Vec<&str> = members
                            .iter()
                            .map(|&b| self.model.bodies[b].name.as_str())
                            .collect();
                        return Err(Error::input(
                            &self.model.path,
                            format!(
                                "rolling start: the spins of [{}] are not consistent with their joints (residual {res:.3e}); a spinning wheel, pinion or rotor needs a revolute joint about its axle",
                                names.join(", ")
                            ),
                        ));
                    }
                    vel[bl.offset..bl.offset + n].copy_from_slice(x.as_slice());
                }
            }
        }
        self.set_velocities(&vel);
        Ok(())
    }
}
