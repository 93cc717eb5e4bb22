//! Distance-grid road: left and right tracks sampled every `h` metres by
//! exact OU steps (see [`super::iso8608`]), kept in a ring buffer that spans
//! the wheels plus a reverse margin, linearly interpolated in distance.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::LeftRight;
use super::iso8608::OuGrid;

/// Distance kept behind the rearmost contact point \[m\], so that a vehicle
/// may roll back this far (e.g. at a launch) and read the same profile.
pub(crate) const REVERSE_MARGIN_M: f64 = 1.0;

/// Stream ids of the ChaCha8 generator (one independent stream per track).
pub(crate) const STREAM_LEFT: u64 = 1;
pub(crate) const STREAM_AUX: u64 = 2;

#[derive(Clone, Debug)]
pub(crate) struct GridRoad {
    h: f64,
    /// Grid index of `left[0]` (and `right[0]`).
    base: i64,
    left: VecDeque<f64>,
    /// Empty when the right track is identical to the left one.
    right: VecDeque<f64>,
    rho: f64,
    rho_c: f64,
    identical: bool,
    gen_left: OuGrid,
    gen_aux: Option<OuGrid>,
    fade_in: f64,
}

fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

impl GridRoad {
    /// Track covering contact points from `p_min` to `p_max` \[m\] at s = 0.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        sigma: f64,
        nc: f64,
        h: f64,
        lr: LeftRight,
        seed: u64,
        fade_in: f64,
        p_min: f64,
        p_max: f64,
    ) -> Self {
        let (identical, rho) = match lr {
            LeftRight::Identical => (true, 1.0),
            LeftRight::Independent => (false, 0.0),
            LeftRight::Correlation(r) => (r == 1.0, r),
        };
        let gen_aux = (!identical).then(|| OuGrid::new(sigma, nc, h, stream(seed, STREAM_AUX)));
        let mut g = Self {
            h,
            base: ((p_min - REVERSE_MARGIN_M) / h).floor() as i64,
            left: VecDeque::new(),
            right: VecDeque::new(),
            rho,
            rho_c: (1.0 - rho * rho).max(0.0).sqrt(),
            identical,
            gen_left: OuGrid::new(sigma, nc, h, stream(seed, STREAM_LEFT)),
            gen_aux,
            fade_in,
        };
        g.extend_to(p_max);
        g
    }

    fn last_index(&self) -> i64 {
        self.base + self.left.len() as i64 - 1
    }

    /// Generates samples until the grid covers `p_max` (plus one node).
    pub(crate) fn extend_to(&mut self, p_max: f64) {
        let need = (p_max / self.h).floor() as i64 + 1;
        while self.last_index() < need {
            let l = self.gen_left.next_sample();
            self.left.push_back(l);
            if let Some(aux) = self.gen_aux.as_mut() {
                let a = aux.next_sample();
                self.right.push_back(self.rho * l + self.rho_c * a);
            }
        }
    }

    /// Whether a contact point at `p_min` is still inside the buffer.
    pub(crate) fn covers(&self, p_min: f64) -> bool {
        (p_min / self.h).floor() as i64 >= self.base
    }

    /// Distance of the oldest retained node \[m\].
    pub(crate) fn first_distance(&self) -> f64 {
        self.base as f64 * self.h
    }

    /// Drops nodes more than the reverse margin behind `p_min`.
    pub(crate) fn trim_behind(&mut self, p_min: f64) {
        let keep = ((p_min - REVERSE_MARGIN_M) / self.h).floor() as i64;
        while self.base < keep && self.left.len() > 2 {
            self.left.pop_front();
            self.right.pop_front();
            self.base += 1;
        }
    }

    fn fade(&self, p: f64) -> (f64, f64) {
        if self.fade_in <= 0.0 {
            return (1.0, 0.0);
        }
        if p <= 0.0 {
            return (0.0, 0.0);
        }
        if p >= self.fade_in {
            return (1.0, 0.0);
        }
        let x = p / self.fade_in;
        (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / self.fade_in)
    }

    /// Height \[m\] and slope dq/ds [-] at contact distance `p` on one side.
    /// `p` must be covered (see [`Self::covers`] and [`Self::extend_to`]).
    pub(crate) fn eval(&self, left_side: bool, p: f64) -> (f64, f64) {
        let x = p / self.h;
        let i = x.floor();
        let frac = x - i;
        let k = (i as i64 - self.base) as usize;
        let buf = if left_side || self.identical {
            &self.left
        } else {
            &self.right
        };
        let (q0, q1) = (buf[k], buf[k + 1]);
        let q = q0 + frac * (q1 - q0);
        let dq = (q1 - q0) / self.h;
        let (r, dr) = self.fade(p);
        (r * q, dr * q + r * dq)
    }

    /// Number of retained nodes per track (memory check).
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.left.len()
    }
}
