//! One run's state vector: its length, the initial state and the energies
//! that are functions of it (its layout is in `layout.rs`).

use crate::body::Body;
use crate::contact::ContactModel;
use crate::layout::{BodyState, idx};
use crate::model::Model;
use crate::occupant::dummy_offset;

/// What a run carries from one accepted step to the next.
pub(crate) struct RunState<C: ContactModel> {
    /// Time \[s\].
    pub(crate) t: f64,
    /// The state vector (layout in [`idx`]).
    pub(crate) y: Vec<f64>,
    /// The contact's memory: the largest deformations the springs follow.
    pub(crate) mem: C::Memory,
    /// Under the paper's rule the springs follow the loading curve until the
    /// common switch; `peak` keeps their real largest deformation meanwhile.
    pub(crate) peak: C::Memory,
    /// Whether the springs have turned to restitution (at once under the
    /// other rules).
    pub(crate) switched: bool,
    /// Whether the door has reached the hip.
    pub(crate) door: bool,
}

/// Number of states of a model: 20 mechanical, 6 ledger terms, one energy
/// per zone, and under the profile model the largest crush each station of
/// B's side has reached since its memory was last committed \[m\] (an
/// observer, integrated with the motion, that finds a peak inside a step).
pub fn state_len(m: &Model) -> usize {
    m.peaks_offset() + m.contact.observed_states()
}

/// Initial state: the cars at their start positions, the dummies at rest on their seats.
pub fn initial_state(m: &Model) -> Vec<f64> {
    let mut y = vec![0.0; state_len(m)];
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let o = k * idx::PER_CAR;
        y[o + idx::X] = body.init_pos.x;
        y[o + idx::Y] = body.init_pos.y;
        y[o + idx::PSI] = body.init_yaw;
        y[o + idx::VX] = body.init_vel.x;
        y[o + idx::VY] = body.init_vel.y;
        y[o + idx::W] = body.init_yaw_rate;
        let r = Body::to_global(body.dummy.rest, body.init_yaw);
        let p = body.init_pos + r;
        let v = body.init_vel + r.perp().scale(body.init_yaw_rate);
        y[o + idx::MX] = p.x;
        y[o + idx::MY] = p.y;
        y[o + idx::MVX] = v.x;
        y[o + idx::MVY] = v.y;
    }
    y
}

/// Kinetic energy of the four masses \[J\].
pub fn kinetic_energy(m: &Model, y: &[f64]) -> f64 {
    let mut e = 0.0;
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let s = BodyState::read(y, k);
        e += 0.5 * body.mass * s.vel.dot(s.vel) + 0.5 * body.inertia * s.w * s.w;
        e += 0.5 * body.dummy.mass * s.dummy_vel.dot(s.dummy_vel);
    }
    e
}

/// COG velocity of car `k` [m/s] as (vx, vy).
pub(crate) fn speed(y: &[f64], k: usize) -> (f64, f64) {
    let o = k * idx::PER_CAR;
    (y[o + idx::VX], y[o + idx::VY])
}

/// `(x_A - x_B) . (v_A - v_B)`: negative while the COGs approach [m^2/s];
/// its root is the end of compression (the minimum of their distance).
/// Against a barrier, A's velocity along the wall's normal [m/s] (negative
/// while A approaches it; its root: A's largest advance into the wall).
pub(crate) fn com_closing(m: &Model, y: &[f64]) -> f64 {
    let a = BodyState::read(y, 0);
    if let Some(w) = &m.barrier {
        return a.vel.dot(w.normal);
    }
    let b = BodyState::read(y, 1);
    (a.pos - b.pos).dot(a.vel - b.vel)
}

/// Elastic energy stored in the seat springs \[J\].
pub fn seat_energy(m: &Model, y: &[f64]) -> f64 {
    let mut e = 0.0;
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let s = BodyState::read(y, k);
        let (d, _) = dummy_offset(body, &s);
        e += 0.5 * (body.dummy.k_u * d.x * d.x + body.dummy.k_v * d.y * d.y);
    }
    e
}
