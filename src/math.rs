//! Small math helpers on glam's f64 types (re-exported by rapier).
//!
//! Frames: a [`Pose`] `x_ab` maps coordinates in frame B to frame A
//! (`p_a = x_ab * p_b`). URDF `rpy` is the fixed-axis roll–pitch–yaw
//! convention `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.

pub use rapier3d_f64::glamx::{DMat3, DQuat, DVec3};
pub use rapier3d_f64::math::Pose;

/// Rotation from URDF roll–pitch–yaw [rad].
pub fn quat_from_rpy(rpy: [f64; 3]) -> DQuat {
    DQuat::from_rotation_z(rpy[2]) * DQuat::from_rotation_y(rpy[1]) * DQuat::from_rotation_x(rpy[0])
}

/// Pose from URDF `xyz` [m] and `rpy` [rad].
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(DVec3::from_array(xyz), quat_from_rpy(rpy))
}

/// Rotation taking the x axis onto the unit vector `axis`.
pub fn quat_x_to(axis: DVec3) -> DQuat {
    DQuat::from_rotation_arc(DVec3::X, axis.normalize())
}

/// Transforms a point.
pub fn tp(x: &Pose, p: DVec3) -> DVec3 {
    x.rotation * p + x.translation
}

/// Skew-symmetric cross-product matrix `[v]×` (so `[v]× w = v × w`).
pub fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// Rotation vector (axis × angle) of a unit quaternion, angle in (−π, π].
///
/// `θ = 2 atan2(|v|, w)` with `v` the vector part, so small rotations keep
/// full relative precision (an `acos(w)` form loses about 1e-8 rad near the
/// identity, which stiff rotational springs turn into spurious torques).
pub fn rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let n = v.length();
    if n < 1e-300 {
        DVec3::ZERO
    } else {
        v * (2.0 * n.atan2(q.w) / n)
    }
}

/// Rotation from a rotation vector.
pub fn quat_from_rotation_vector(r: DVec3) -> DQuat {
    let a = r.length();
    if a < 1e-300 {
        DQuat::IDENTITY
    } else {
        DQuat::from_axis_angle(r / a, a)
    }
}

/// Symmetric 3×3 matrix from the six URDF inertia entries.
pub fn inertia_matrix(ixx: f64, ixy: f64, ixz: f64, iyy: f64, iyz: f64, izz: f64) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(ixx, ixy, ixz),
        DVec3::new(ixy, iyy, iyz),
        DVec3::new(ixz, iyz, izz),
    )
}

/// Eigenvalues of a symmetric 3×3 matrix, ascending (closed form, Smith 1961).
pub fn sym3_eigenvalues(m: DMat3) -> [f64; 3] {
    let a = m.to_cols_array_2d();
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let tr = a[0][0] + a[1][1] + a[2][2];
    let scale = a
        .iter()
        .flatten()
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(1e-300);
    if p1 <= 1e-30 * scale * scale {
        let mut e = [a[0][0], a[1][1], a[2][2]];
        e.sort_by(f64::total_cmp);
        return e;
    }
    let q = tr / 3.0;
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = (m - DMat3::from_diagonal(DVec3::splat(q))) * (1.0 / p);
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

/// Parallel-axis shift: inertia about a point displaced by `d` from the COM.
pub fn parallel_axis(i_com: DMat3, mass: f64, d: DVec3) -> DMat3 {
    i_com + (DMat3::from_diagonal(DVec3::splat(d.length_squared())) - outer(d, d)) * mass
}

/// Outer product `a bᵀ`.
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Weight of node `i` of composite Simpson's rule over `n` (even) intervals:
/// 1 at the ends, 4 at odd and 2 at even inner nodes (times h/3).
pub(crate) fn simpson_weight(i: usize, n: usize) -> f64 {
    if i == 0 || i == n {
        1.0
    } else if i % 2 == 1 {
        4.0
    } else {
        2.0
    }
}

/// Clears the upper halves of the AVX registers (`vzeroupper`) on an x86-64
/// CPU that has AVX; does nothing elsewhere.
///
/// A vectorised routine that returns with non-zero upper register halves
/// (faer's eigen-solver kernels, used by the step check, do) leaves the core
/// in a state where every later legacy-SSE instruction — the f64 code of
/// emvib and rapier when compiled for baseline x86-64 (`RUSTFLAGS=""`; the
/// default x86-64-v3 build of `.cargo/config.toml` emits VEX-encoded code,
/// which has no such penalty) — carries a false dependency on those halves
/// (the SSE/AVX transition penalty of Intel cores), until something clears
/// them. In a baseline build, one eigen-decomposition in the middle of a
/// coupled-EV run made every later step 12–14 % slower (one core, the bench
/// in `README.md`, Speed). `vzeroupper` leaves the low
/// 128 bits, the only part SSE code uses, untouched; it costs about a cycle.
/// [`crate::world::World::step`] calls it first, so whatever ran before on
/// the thread cannot slow the step.
#[inline]
pub fn clear_simd_upper_state() {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above).
            unsafe { zero_upper() }
        }
    }
}

/// `vzeroupper` (AVX).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn zero_upper() {
    std::arch::x86_64::_mm256_zeroupper();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_fixed_axis_convention() {
        // Roll 90° maps y onto z.
        let r = quat_from_rpy([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        assert!((r * DVec3::Y - DVec3::Z).length() < 1e-12);
        // Yaw after pitch: (0, pi/2, pi/2) maps x -> -z then stays -z; z -> x -> y.
        let r = quat_from_rpy([
            0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_2,
        ]);
        assert!((r * DVec3::Z - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn eigenvalues_of_rotated_diagonal() {
        let d = DMat3::from_diagonal(DVec3::new(1.0, 2.0, 4.0));
        let r = DMat3::from_quat(quat_from_rpy([0.3, -0.7, 1.1]));
        let e = sym3_eigenvalues(r * d * r.transpose());
        assert!(
            (e[0] - 1.0).abs() < 1e-12 && (e[1] - 2.0).abs() < 1e-12 && (e[2] - 4.0).abs() < 1e-12
        );
    }

    #[test]
    fn rotation_vector_round_trip() {
        let v = DVec3::new(0.2, -0.4, 1.3);
        assert!((rotation_vector(quat_from_rotation_vector(v)) - v).length() < 1e-12);
        // Small rotations keep their relative precision.
        for a in [1e-4, 1e-7, 1e-10, 1e-13] {
            let v = DVec3::new(0.3, -0.5, 0.8).normalize() * a;
            let back = rotation_vector(quat_from_rotation_vector(v));
            assert!(
                (back - v).length() < 1e-12 * a,
                "angle {a}: {back:?} vs {v:?}"
            );
        }
    }

    #[test]
    fn rotation_vector_of_tiny_rotations_has_no_dead_zone() {
        // A rotation of 1e-10 rad: the quaternion is (sin(θ/2) n, cos(θ/2)),
        // built directly so the reference does not depend on the code under test.
        for theta in [1e-14f64, 1e-10, 3e-9, 1e-6] {
            let n = DVec3::new(0.6, 0.0, -0.8);
            let h = 0.5 * theta;
            let q = DQuat::from_xyzw(n.x * h.sin(), n.y * h.sin(), n.z * h.sin(), h.cos());
            let r = rotation_vector(q);
            assert!((r - n * theta).length() < 1e-12 * theta, "{theta}: {r}");
        }
    }

    #[test]
    fn clearing_the_upper_simd_state_keeps_f64_values() {
        // The f64 arithmetic lives in the low 128 bits, which vzeroupper keeps.
        let v: Vec<f64> = (0..64).map(|i| (i as f64 * 0.37).sin()).collect();
        let before: f64 = v.iter().map(|x| x * x).sum();
        let mid = std::hint::black_box(v[17] * 3.0);
        clear_simd_upper_state();
        assert_eq!(std::hint::black_box(mid), v[17] * 3.0);
        let after: f64 = v.iter().map(|x| x * x).sum();
        assert_eq!(before, after);
    }
}
