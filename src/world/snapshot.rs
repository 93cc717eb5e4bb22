//! Complete saved states: the mechanical state of [`super::state`] plus
//! everything else a step reads and writes — the internal states of the
//! elements and controllers ([`crate::force::ForceElement::save_internal`]),
//! the input values and rates, the excitation slots, the road's position and
//! the prescribed motions — so that a run restored from one continues bit
//! for bit. Loop-closure warm-start impulses of rapier's joint solver are not
//! part of it: a model with loops continues within the solver tolerance.

use super::state::SavedState;
use super::*;
use crate::force::Snapshot;

/// A complete saved world state (see the module doc).
pub struct FullState {
    mech: SavedState,
    elements: Vec<Option<Snapshot>>,
    controllers: Vec<Snapshot>,
    input_values: Vec<f64>,
    input_rates: Vec<f64>,
    excitation: Vec<Excitation>,
    road: Option<crate::road::profile::Road>,
    prescribed: Vec<(usize, usize, DVec3, Pose)>,
    prescribed_free: Vec<(usize, usize, DVec3, f64)>,
}

impl World {
    /// Saves the complete state (see the module doc).
    pub fn save_full_state(&self) -> FullState {
        FullState {
            mech: self.save_state(),
            elements: self.elements.iter().map(|e| e.save_internal()).collect(),
            controllers: self.controllers.iter().map(|c| c.save_internal()).collect(),
            input_values: self.input_values.clone(),
            input_rates: self.input_rates.clone(),
            excitation: self.excitation.clone(),
            road: self.road.road.clone(),
            prescribed: self.prescribed.clone(),
            prescribed_free: self.prescribed_free.clone(),
        }
    }

    /// Restores a state saved by [`Self::save_full_state`] of this world.
    pub fn restore_full_state(&mut self, s: &FullState) {
        for (e, x) in self.elements.iter_mut().zip(&s.elements) {
            if let Some(x) = x {
                e.restore_internal(x);
            }
        }
        for (c, x) in self.controllers.iter_mut().zip(&s.controllers) {
            c.restore_internal(x);
        }
        self.input_values.clone_from(&s.input_values);
        self.input_rates.clone_from(&s.input_rates);
        self.excitation.clone_from(&s.excitation);
        self.road.road.clone_from(&s.road);
        self.prescribed.clone_from(&s.prescribed);
        self.prescribed_free.clone_from(&s.prescribed_free);
        self.restore_state(&s.mech);
    }
}
