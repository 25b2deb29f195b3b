//! Contact on crush profiles (docs/model.md section 3b), the default model.
//!
//! Each face (A's front, B's struck side) is a row of *stations* on a grid
//! fixed along the face, `h` apart. A station carries the per-width law of
//! the zone it lies in ([`PerWidth`](broadside_zones::PerWidth): `f(c) = R(c w) / w`), or, where it
//! straddles a zone boundary, the width-weighted sum of its zones' laws,
//! and its own memory. A side of one material therefore has the same
//! stations, and gives the same answer, however it is cut into zones.
//!
//! At each station `k` of B's face, A's undeformed front reaches past B's
//! undeformed surface by a depth `d` along B's inward normal. The two faces
//! share it in series, `c_A + c_B = d`, carrying the same force per unit of
//! B's width, `J f_A(c_A) = f_B(c_B)`, where `J = 1/cos(theta)` is the length
//! of A's face per unit of B's (theta the angle between the faces) and A's
//! law is read between its two stations nearest to the point facing `k`
//! (the forces of the two laws interpolated linearly, so that the law moves
//! continuously along A's face as the cars slide; a station whose width
//! faces a boundary between two materials of A is split there, see
//! `solve.rs`). The force acts along B's
//! outward normal at B's crushed surface, with friction against the local
//! slip; its moments about both COGs follow from that point.
//!
//! The memory is part of the state: each station's largest crush `c_k` is
//! integrated with the motion, growing at the station's crush rate while
//! its crush is at its largest (`dc_k/dt = max(0, dc/dt)` where `c >= c_k`)
//! and held while it unloads. A station's peak is then found wherever it
//! falls, inside a step or not, without a step cut for each of the
//! hundreds of stations' peaks and without a commit that would depend on
//! where the steps end; the force is continuous in the state (a
//! characteristic is continuous at its memory's knee), so the error
//! control sees no jump. The laws' memories (`R_k`, the permanent set, the
//! unloading coefficient) are made from `c_k` when a station is on its
//! unloading branch, and kept while `c_k` holds.

mod commit;
mod contact_model;
mod eval;
mod face;
mod memory;
#[cfg(any(test, feature = "oracle"))]
pub(crate) mod oracle;
mod solve;

pub(crate) use commit::{commit, switch_to_restitution};
#[cfg(any(test, feature = "oracle"))]
use eval::{AFacing, ASeen, friction, observed, peak_rate};
pub(crate) use eval::{Pose, Scratch, eval};
pub use face::{FaceProfile, MAX_STATIONS, Profile, StationLaw};
use memory::MemoryView;
pub use memory::{ProfileMemory, StationMemory};
