//! Clarke and Park transforms.
//!
//! Two scalings are provided and every caller names the one it uses:
//! - **amplitude-invariant** (factor 2/3): a balanced phase current of peak `I`
//!   becomes a space vector of length `I`; power is `p = 1.5 (u_α i_α + u_β i_β)`
//!   and PMSM torque `T = 1.5 p (ψ_d i_q − ψ_q i_d)`.
//! - **power-invariant** (factor √(2/3)): `p = u_α i_α + u_β i_β`; a balanced peak
//!   `I` becomes `√(3/2) I`; torque `T = p (ψ_α i_β − ψ_β i_α)` with no 3/2.
//!
//! Angles are electrical angles [rad]; `θ = 0` puts the d axis on phase a.

/// Scaling of the Clarke transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClarkeScaling {
    AmplitudeInvariant,
    PowerInvariant,
}

impl ClarkeScaling {
    fn k(self) -> f64 {
        match self {
            ClarkeScaling::AmplitudeInvariant => 2.0 / 3.0,
            ClarkeScaling::PowerInvariant => (2.0f64 / 3.0).sqrt(),
        }
    }
}

/// abc → αβ (zero sequence dropped).
pub fn clarke(abc: [f64; 3], s: ClarkeScaling) -> [f64; 2] {
    let k = s.k();
    let [a, b, c] = abc;
    [
        k * (a - 0.5 * b - 0.5 * c),
        k * (3.0f64.sqrt() / 2.0) * (b - c),
    ]
}

/// αβ → abc (no zero sequence); the exact inverse of [`clarke`] on balanced sets.
pub fn inverse_clarke(ab: [f64; 2], s: ClarkeScaling) -> [f64; 3] {
    // Inverse of the 2x3 map restricted to zero-sum vectors: x = (1/(k·1.5)) Cᵀ y.
    let g = 1.0 / (s.k() * 1.5);
    let [al, be] = ab;
    let r3 = 3.0f64.sqrt() / 2.0;
    [g * al, g * (-0.5 * al + r3 * be), g * (-0.5 * al - r3 * be)]
}

/// αβ → dq at electrical angle `theta`.
pub fn park(ab: [f64; 2], theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * ab[0] + s * ab[1], -s * ab[0] + c * ab[1]]
}

/// dq → αβ at electrical angle `theta`.
pub fn inverse_park(dq: [f64; 2], theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * dq[0] - s * dq[1], s * dq[0] + c * dq[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_scalings() {
        let th: f64 = 0.7;
        for s in [
            ClarkeScaling::AmplitudeInvariant,
            ClarkeScaling::PowerInvariant,
        ] {
            let abc = [
                th.cos(),
                (th - 2.0943951023931953).cos(),
                (th + 2.0943951023931953).cos(),
            ];
            let ab = clarke(abc, s);
            let back = inverse_clarke(ab, s);
            for i in 0..3 {
                assert!((back[i] - abc[i]).abs() < 1e-12);
            }
            let len = (ab[0] * ab[0] + ab[1] * ab[1]).sqrt();
            let expect = match s {
                ClarkeScaling::AmplitudeInvariant => 1.0,
                ClarkeScaling::PowerInvariant => 1.5f64.sqrt(),
            };
            assert!((len - expect).abs() < 1e-12);
            // Aligned with d at θ: q component vanishes.
            let dq = park(ab, th);
            assert!(dq[1].abs() < 1e-12 && (dq[0] - expect).abs() < 1e-12);
            let ab2 = inverse_park(dq, th);
            assert!((ab2[0] - ab[0]).abs() < 1e-12 && (ab2[1] - ab[1]).abs() < 1e-12);
        }
    }
}
