//! Discrete PI controller with output clamp and back-calculation-free anti-windup
//! (integration stops while the output saturates in the direction of the error).
//!
//! `u = k_p e + k_i ∫ e dt`, clamped to `[min, max]`. Used by current loops,
//! speed loops and drivers.

/// PI controller state and gains.
#[derive(Clone, Debug)]
pub struct Pi {
    pub kp: f64,
    pub ki: f64,
    pub min: f64,
    pub max: f64,
    integral: f64,
}

impl Pi {
    pub fn new(kp: f64, ki: f64, min: f64, max: f64) -> Self {
        Self {
            kp,
            ki,
            min,
            max,
            integral: 0.0,
        }
    }

    /// Current integral term (k_i ∫e dt) [output units].
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Presets the integral term, e.g. to start at a feed-forward value.
    pub fn set_integral(&mut self, v: f64) {
        self.integral = v.clamp(self.min, self.max);
    }

    /// Advances by `dt` with error `e` and returns the clamped output.
    pub fn update(&mut self, e: f64, dt: f64) -> f64 {
        let p = self.kp * e;
        let trial = self.integral + self.ki * e * dt;
        let u = p + trial;
        let saturating_up = u > self.max && e > 0.0;
        let saturating_down = u < self.min && e < 0.0;
        if !(saturating_up || saturating_down) {
            self.integral = trial.clamp(self.min, self.max);
        }
        (p + self.integral).clamp(self.min, self.max)
    }

    /// Output for error `e` without changing the state.
    pub fn peek(&self, e: f64) -> f64 {
        (self.kp * e + self.integral).clamp(self.min, self.max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_and_clamps() {
        let mut pi = Pi::new(2.0, 10.0, -5.0, 5.0);
        let u = pi.update(1.0, 0.1);
        assert!((u - 3.0).abs() < 1e-12);
        for _ in 0..100 {
            pi.update(1.0, 0.1);
        }
        assert_eq!(pi.peek(1.0), 5.0);
        // Windup bounded: one negative step brings it off the clamp quickly.
        let u = pi.update(-1.0, 0.1);
        assert!(u < 5.0);
    }
}
