//! The interface between a `hub_motor` element and the drive behind it (see
//! [`crate::machines::hub`] for the call pattern): one mechanical step at a
//! time, a pure torque for the step, optional outputs and phase currents.

/// A bad drive parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HubDriveError {
    #[error("drive parameter `{name}` = {value}: {hint}")]
    Parameter {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("drive: {0}")]
    Invalid(String),
}

/// The drive of one hub motor (see the module doc).
pub trait HubDrive: Send + Sync + HubDriveSnapshot {
    /// Drive type name (as in the description).
    fn type_name(&self) -> &'static str;
    /// Advances the drive over one mechanical step.
    fn advance(&mut self, dt: f64, theta_m_start: f64, omega_m: f64, torque_demand: f64);
    /// Air-gap torque on the rotor [N m] over the current step, for the
    /// present demand (pure).
    fn torque(&self, torque_demand: f64) -> f64;
    /// Names of extra output channels (default: none).
    fn outputs(&self) -> Vec<String> {
        Vec::new()
    }
    /// Values of the extra output channels.
    fn eval_outputs(&self, _out: &mut Vec<f64>) {}
    /// Phase currents [A] of the last step (its time mean), for the air-gap
    /// model; `None` for a drive without phase currents (default).
    fn phase_currents(&self) -> Option<[f64; 3]> {
        None
    }
}

/// Copies of a drive, given for every cloneable [`HubDrive`].
pub trait HubDriveSnapshot {
    /// A copy of the drive with its whole internal state (currents, PWM
    /// events, controller integrators), for saved world states.
    fn snapshot(&self) -> Box<dyn HubDrive>;
}

impl<T: HubDrive + Clone + 'static> HubDriveSnapshot for T {
    fn snapshot(&self) -> Box<dyn HubDrive> {
        Box::new(self.clone())
    }
}
