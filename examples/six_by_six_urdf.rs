//! Writes the URDF of the six-by-six in-wheel-motor vehicle from its hard
//! points (documented in `models/six_by_six.md`):
//!
//! Coordinates: x forward, y left, z up, origin on the ground under the body
//! centre of mass (the middle axle); the body link frame is the world frame
//! at the URDF pose. Per corner (left side; the right side mirrors y):
//! wheel centre `W = (x_a, 0.95, R cos γ)` with R = 0.55 m and camber γ = 5°
//! (top of the wheel outward), so that the lowest point of the cambered wheel
//! `C = W − R (0, sin γ, cos γ)` touches the ground; lower ball joint
//! `B = (x_a, 0.80, 0.25)`; lower control arm pivot `P = (x_a, 0.35, 0.25)`
//! with its revolute axis along x; strut (= kingpin) axis `d ∝ (−tan 3°,
//! −tan 7°, 1)` (caster 3°: top rearward; kingpin inclination 7°: top
//! inboard); top mount `T = B + 0.80 d`; lower spring seat `S = B + 0.35 d`.
//!
//! Three variants of the same mechanism (same links, hard points and
//! inertias; the constraint manifold and so the linear model are the same):
//!
//! - default (`urdf/six_by_six.urdf`): the arm pivot (revolute, body → arm)
//!   and the strut slide (prismatic, knuckle → upper strut) are multibody
//!   joints; the knuckle is a free body and each corner's loop is closed by
//!   two loop joints in the description, the ball joint (spherical, arm ↔
//!   knuckle) and the top mount (universal, body ↔ upper strut). Small
//!   multibodies: the body with its six arms (12 DOF) and six knuckles with
//!   their upper struts (7 DOF each).
//! - `--tree` (`urdf/six_by_six_tree.urdf`): also the ball joint is a
//!   multibody joint; one multibody of 36 DOF (body → arm → knuckle → upper
//!   strut per corner), closed only at the top mounts.
//! - `--maximal` (`urdf/six_by_six_maximal.urdf`): every suspension part is a
//!   free body (`floating` joints); all four joints of each corner are loop
//!   joints (maximal coordinates).
//!
//! ```sh
//! cargo run --example six_by_six_urdf > urdf/six_by_six.urdf
//! cargo run --example six_by_six_urdf -- --tree > urdf/six_by_six_tree.urdf
//! cargo run --example six_by_six_urdf -- --maximal > urdf/six_by_six_maximal.urdf
//! ```

#[path = "shared/six_by_six_geometry.rs"]
#[allow(dead_code)] // write_variant serves the fit example
mod geometry;

fn main() {
    let maximal = std::env::args().any(|a| a == "--maximal");
    let tree = std::env::args().any(|a| a == "--tree");
    print!(
        "{}",
        geometry::urdf(maximal, tree, &geometry::BodyParams::default_model())
    );
}
