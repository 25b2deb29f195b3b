//! # broadside-core: one front-to-side collision, end to end
//!
//! Two rigid cars move in the plane (docs/model.md sections 1-7, the paper's eq.
//! 1-6): each with a dummy on seat springs and four tyres; car A's front and
//! car B's struck side are divided into deformation zones. The contact
//! between them is one of two models ([`Contact`]): crush profiles (the
//! default: each face a row of stations with the per-width law of its zone
//! and its own memory, so that the answer does not depend on where the zone
//! boundaries are drawn) or the paper's zone pairs (the overlap polygon of
//! two undeformed zones gives its area `p`, the two zones' characteristics
//! in series give the force). The occupant of car B sits at a station on the
//! side; the door intrudes with B's crush and strikes the hip when the gap
//! closes.
//!
//! A scenario may strike a fixed rigid wall instead of car B (`[barrier]`,
//! [`Barrier`], docs/barrier.md): the wall takes B's place with a zero
//! derivative and a face that never crushes, so both contact models, the
//! events and the outputs serve it unchanged.
//!
//! The layout follows MuJoCo's split: a [`Spec`] as written (deserialised by
//! the caller; this crate does no file I/O), validated once into an immutable
//! [`Model`] (SI units, `Sync`, shared by every thread of a study), and a run
//! [`simulate`]s it with its own state and buffers. A reader finds each idea
//! by its file: `model.rs` (the model) with its parts in `body.rs`,
//! `compile.rs` (the spec checked and built into the model), `layout.rs`
//! (where each quantity sits in the state vector), `state.rs` (a run's state
//! and its energies), `contact/` (both models: each one type, with its
//! memory and scratch as the types that go with it, reading what it needs
//! of the model through a view of its parts, so that it names nothing of
//! the model that holds it), `tyres.rs`, `occupant.rs`,
//! `rhs.rs` (the forces assembled; [`Evaluator`] evaluates them outside a
//! run), `dopri.rs` (the
//! integrator), `events.rs` (roots and peaks inside a step), `run.rs` (the
//! loop, generic over the contact model, which [`simulate`] picks out once),
//! `output.rs` (what a run reports).
//!
//! ```
//! use broadside_core::{simulate, test_models, Model, RunOptions};
//!
//! // Two 1000 kg cars, linear zones, A at 10 m/s into B's side, no tyres, no friction.
//! let spec = test_models::linear_central(1000.0, 1000.0, 2.0e6, 10.0);
//! let model = Model::from_spec(&spec).unwrap();
//! let run = simulate(&model, RunOptions::default()).unwrap();
//! let m = &run.metrics;
//! // Equal masses, elastic springs: A hands its whole momentum over to B.
//! assert!((m.delta_v_a_mps - 10.0).abs() < 0.05 && (m.delta_v_b_mps - 10.0).abs() < 0.05);
//! // The energy ledger closes.
//! assert!(m.energy.imbalance_j.abs() < 1e-3 * 0.5 * 1000.0 * 10.0 * 10.0);
//! ```

#![warn(missing_docs)]
// Numerical loops over several parallel arrays read best indexed.
#![allow(clippy::needless_range_loop)]

mod barrier;
mod body;
mod compile;
pub mod contact;
mod dopri;
mod error;
mod events;
pub mod geometry;
mod layout;
pub mod limits;
mod model;
mod occupant;
mod output;
mod rhs;
mod run;
mod smooth;
pub mod spec;
mod state;
pub mod test_models;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_barrier;
mod tyres;

pub use barrier::{Barrier, LoadCells, WALL_DEPTH_M};
pub use body::{Body, Dummy, Solver, Station, Tyres, ZoneGeom};
/// What [`Model::from_spec_checked`] takes.
pub use broadside_zones::CheckedCharacteristic;
/// The station kernel against today's, kept as its oracle (issue 21).
#[cfg(feature = "oracle")]
#[doc(hidden)]
pub use contact::profile::oracle::check::{Mismatch, compare_kernels};
pub use contact::{Contact, ContactOut};
pub use error::{SimError, SpecError};
pub use layout::{BodyState, idx};
pub use model::Model;
pub use output::{CarSample, EnergyLedger, Metrics, RunOptions, RunOutput, Sample, ZoneMetrics};
pub use rhs::{Derived, Evaluator};
pub use run::simulate;
pub use spec::Spec;
pub use state::{initial_state, kinetic_energy, seat_energy, state_len};
