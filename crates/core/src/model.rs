//! The immutable model: everything a run needs, validated once and in SI,
//! shared by every thread of a study (MuJoCo's `mjModel`). Its parts are in
//! `body.rs`, `barrier.rs` and `contact`; `compile.rs` builds it from a spec.

use crate::barrier::Barrier;
use crate::body::{Body, Solver, Station};
use crate::contact::{Contact, Scene};
use crate::spec::{RestitutionRule, Spec};

/// The validated model: built once from a [`Spec`], `Sync`, never mutated by a run.
#[derive(Clone, Debug)]
pub struct Model {
    /// Car A, the striking car.
    pub a: Body,
    /// Car B, or the rigid wall's body when [`Model::barrier`] is set.
    pub b: Body,
    /// The rigid wall struck instead of car B (B's state then never changes).
    pub barrier: Option<Barrier>,
    /// The contact model with what it precomputes.
    pub contact: Contact,
    /// Car B's occupant station and the door contact.
    pub station: Station,
    /// The fraction of its peak at which the contact's normal force ends the
    /// first contact phase [-] (0: when nothing carries force).
    pub end_force_fraction: f64,
    /// Zone-to-zone friction coefficient [-].
    pub mu_contact: f64,
    /// Regularisation speed of the contact friction [m/s].
    pub v_eps_contact: f64,
    /// When the springs turn from compression to restitution.
    pub rule: RestitutionRule,
    /// Road friction [-].
    pub mu_road: f64,
    /// Step control and output grid.
    pub solver: Solver,
    /// The spec it was built from (for auditing).
    pub spec: Spec,
}

const _: () = {
    const fn check<T: Sync + Send>() {}
    check::<Model>();
};

impl Model {
    /// Where the stations' observed largest crushes start in the state.
    pub fn peaks_offset(&self) -> usize {
        self.scene().peaks_offset()
    }

    /// What the contact model reads of the rest of the model.
    pub(crate) fn scene(&self) -> Scene<'_> {
        Scene {
            a: &self.a,
            b: &self.b,
            barrier: self.barrier.as_ref(),
            station: &self.station,
            mu_contact: self.mu_contact,
            v_eps_contact: self.v_eps_contact,
        }
    }
}
