//! The right-hand side: the forces on the two cars and their dummies (eq.
//! 1-6) at a state, and everything derived from it that a run reports.

use crate::contact::{Contact, ContactModel, ContactOut, Profile, Relative, Scene, ZonePairs};
use crate::geometry::Vec2;
use crate::layout::{BodyState, idx};
use crate::model::Model;
use crate::occupant::{door_force, dummy_offset, seat_force};
use crate::tyres::tyres;

/// Everything a force evaluation finds out about a state. Reused between calls.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The contact: per-zone deformations and forces, the resultant, the
    /// intrusion at the occupant station.
    pub contact: ContactOut,
    /// Whether this evaluation fills what only step ends and output times
    /// read (the zones' depth flags, the crush profile of A's face).
    pub full: bool,
    /// COG accelerations [m/s^2] of A and B.
    pub acc: [Vec2; 2],
    /// Yaw accelerations [rad/s^2] of A and B.
    pub yaw_acc: [f64; 2],
    /// B's dummy's displacement toward the door \[m\].
    pub s: f64,
    /// Its rate [m/s].
    pub s_dot: f64,
    /// The door-to-hip gap \[m\].
    pub gap: f64,
    /// The door's force on the hip \[N\].
    pub door_force: f64,
}

impl Derived {
    /// Buffers for `m`'s evaluations.
    pub fn new(m: &Model) -> Self {
        Derived {
            contact: ContactOut::new(&m.scene()),
            full: false,
            acc: [Vec2::ZERO; 2],
            yaw_acc: [0.0; 2],
            s: 0.0,
            s_dot: 0.0,
            gap: 0.0,
            door_force: 0.0,
        }
    }
}

/// The right-hand side of a model whose contact model is `C` (picked out
/// of the model once, by the run): the model, its contact model and what
/// the contact reads of the rest.
pub(crate) struct Rhs<'m, C> {
    pub m: &'m Model,
    pub c: &'m C,
    pub sc: Scene<'m>,
}

impl<'m, C: ContactModel> Rhs<'m, C> {
    pub fn new(m: &'m Model, c: &'m C) -> Self {
        Rhs {
            m,
            c,
            sc: m.scene(),
        }
    }

    /// The state derivative `dy` at `y` for the contact memory `mem`,
    /// filling `d` with the derived quantities (and `s`, the contact's
    /// scratch, with what its evaluation found). `door_engaged`: the hip
    /// has been struck (the door contact exists from the hip-impact event
    /// on).
    #[allow(clippy::too_many_arguments)]
    pub fn eval(
        &self,
        y: &[f64],
        mem: &C::Memory,
        door_engaged: bool,
        d: &mut Derived,
        s: &mut C::Scratch,
        dy: &mut [f64],
    ) {
        let m = self.m;
        let sa = BodyState::read(y, 0);
        let sb = BodyState::read(y, 1);
        let rel = Relative::new(&sa, &sb);
        let res = self
            .c
            .eval(&self.sc, &rel, y, mem, d.full, &mut d.contact, s, dy);
        let f_a = sb.g(res.force);
        d.contact.force = f_a;
        d.contact.point = sb.pos + sb.g(d.contact.point);
        let st = &m.station;
        let mut total_force = [f_a, -f_a];
        let mut total_moment = [res.moment_a, res.moment_b];
        for (k, (body, bs)) in [(&m.a, &sa), (&m.b, &sb)].into_iter().enumerate() {
            if k == 1 && m.barrier.is_some() {
                // A barrier's state is fixed: no force moves it, it has no
                // occupant and no door.
                fixed_wall(d, dy);
                continue;
            }
            let (ft, mt, pt) = tyres(body, bs, m.mu_road);
            total_force[k] = total_force[k] + ft;
            total_moment[k] += mt;
            dy[idx::Q_TYRES] += pt;
            // Seat and belt (eq. 1): force on the dummy, body frame.
            let dm = &body.dummy;
            let (e, edot) = dummy_offset(body, bs);
            let (mut f_body, damper_power) = seat_force(body, e, edot);
            dy[idx::Q_SEAT] += damper_power;
            if k == 1 {
                d.s = e.dot(st.toward_door);
                d.s_dot = edot.dot(st.toward_door);
                d.gap = st.gap0 - d.contact.delta - d.s;
                let closing = d.contact.delta_dot + d.s_dot;
                let nf = door_force(st, door_engaged, d.gap, closing);
                d.door_force = nf;
                f_body = f_body - st.toward_door.scale(nf);
                dy[idx::Q_DOOR_CONTACT] += nf * closing;
                dy[idx::Q_DOOR_WORK] += nf * d.contact.delta_dot;
            }
            let f = bs.g(f_body);
            let arm = bs.dummy_pos - bs.pos;
            total_force[k] = total_force[k] - f;
            total_moment[k] -= arm.cross(f);
            let o = k * idx::PER_CAR;
            let acc = total_force[k].scale(1.0 / body.mass);
            let alpha = total_moment[k] / body.inertia;
            d.acc[k] = acc;
            d.yaw_acc[k] = alpha;
            dy[o + idx::X] = bs.vel.x;
            dy[o + idx::Y] = bs.vel.y;
            dy[o + idx::PSI] = bs.w;
            dy[o + idx::VX] = acc.x;
            dy[o + idx::VY] = acc.y;
            dy[o + idx::W] = alpha;
            dy[o + idx::MX] = bs.dummy_vel.x;
            dy[o + idx::MY] = bs.dummy_vel.y;
            dy[o + idx::MVX] = f.x / dm.mass;
            dy[o + idx::MVY] = f.y / dm.mass;
        }
    }
}

/// A right-hand side with the contact's memory and scratch of its model.
struct Held<'m, C: ContactModel> {
    rhs: Rhs<'m, C>,
    mem: C::Memory,
    scratch: C::Scratch,
}

impl<'m, C: ContactModel> Held<'m, C> {
    fn new(m: &'m Model, c: &'m C) -> Self {
        let rhs = Rhs::new(m, c);
        Held {
            mem: c.memory(m.rule == crate::spec::RestitutionRule::GlobalMinDistance),
            scratch: c.scratch(&rhs.sc),
            rhs,
        }
    }

    fn loaded_units(&self) -> usize {
        let mut units = Vec::new();
        C::loaded_units(&self.scratch, &mut units);
        units.len()
    }
}

/// One of the contact models' right-hand sides, with its memory and scratch.
enum Models<'m> {
    ZonePairs(Held<'m, ZonePairs>),
    Profile(Held<'m, Profile>),
}

/// The derivative of a model at states given from outside a run
/// (benchmarks, tools): the model with its contact's virgin memory, the
/// contact's scratch and the derived quantities of the last evaluation.
pub struct Evaluator<'m> {
    models: Models<'m>,
    d: Derived,
}

impl<'m> Evaluator<'m> {
    /// `m`'s derivative with the contact's virgin memory.
    pub fn new(m: &'m Model) -> Self {
        let models = match &m.contact {
            Contact::ZonePairs(c) => Models::ZonePairs(Held::new(m, c)),
            Contact::Profile(c) => Models::Profile(Held::new(m, &**c)),
        };
        Evaluator {
            models,
            d: Derived::new(m),
        }
    }

    /// The state derivative `dy` at `y` (`door_engaged`: the door contact
    /// exists, as from a run's hip impact on); [`Evaluator::derived`] holds
    /// what else it found.
    pub fn eval(&mut self, y: &[f64], door_engaged: bool, dy: &mut [f64]) {
        let d = &mut self.d;
        match &mut self.models {
            Models::ZonePairs(h) => h.rhs.eval(y, &h.mem, door_engaged, d, &mut h.scratch, dy),
            Models::Profile(h) => h.rhs.eval(y, &h.mem, door_engaged, d, &mut h.scratch, dy),
        }
    }

    /// The derived quantities of the last evaluation.
    pub fn derived(&self) -> &Derived {
        &self.d
    }

    /// How many contact units (zone-pair elements or B stations) carried a
    /// normal force in the last evaluation.
    pub fn loaded_units(&self) -> usize {
        match &self.models {
            Models::ZonePairs(h) => h.loaded_units(),
            Models::Profile(h) => h.loaded_units(),
        }
    }
}

/// The wall of a barrier run in B's place: its derivative zero exactly, its
/// occupant quantities absent (NaN gap: the door never reaches a hip).
fn fixed_wall(d: &mut Derived, dy: &mut [f64]) {
    d.acc[1] = Vec2::ZERO;
    d.yaw_acc[1] = 0.0;
    d.s = 0.0;
    d.s_dot = 0.0;
    d.gap = f64::NAN;
    d.door_force = 0.0;
    dy[idx::PER_CAR..2 * idx::PER_CAR].fill(0.0);
}
