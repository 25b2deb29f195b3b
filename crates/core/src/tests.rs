//! Laws of one force evaluation, under both contact models: a memory
//! committed where the run commits it keeps the forces, and the partial
//! evaluations the event searches use agree with the full one.

use crate::contact::profile::Scratch;
use crate::contact::{
    self, Contact, ContactModel, Memories, Profile, ProfileMemory, Scene, ZonePairs, zone_pairs,
};
use crate::layout::idx;
use crate::model::Model;
use crate::rhs::{Derived, Rhs};
use crate::spec::{ContactModelKind, RestitutionRule, ZoneSpec};
use crate::state::{initial_state, state_len};
use crate::test_models::{linear_central, linear_elastic};
use broadside_zones::{CharacteristicSpec, ElasticShare, Hysteresis};

/// The closed-form model cut into several zones per car (A's front in
/// four, B's side in five), A off-centre, so that its zones overlap B's
/// partly; `turned`: at an angle too.
pub(crate) fn zoned(
    kind: ContactModelKind,
    characteristic: impl Fn(f64) -> CharacteristicSpec,
    turned: bool,
) -> Model {
    let mut spec = linear_central(1200.0, 1400.0, 2.0e6, 12.0);
    let zones = |n: usize, w: f64, k: f64| -> Vec<ZoneSpec> {
        (0..n)
            .map(|i| ZoneSpec {
                name: format!("z{i}"),
                width_m: w,
                depth_m: 0.5,
                start_m: None,
                stiffness_scale: 1.0 + 0.3 * i as f64,
                characteristic: characteristic(k),
            })
            .collect()
    };
    spec.car_a.zones.first_zone_start_m = 0.8;
    spec.car_a.zones.zones = zones(4, 0.4, 1.5e6);
    spec.car_b.as_mut().unwrap().zones.first_zone_start_m = 2.0;
    spec.car_b.as_mut().unwrap().zones.zones = zones(5, 0.8, 2.5e6);
    spec.car_a.heading_deg = if turned { -80.0 } else { -90.0 };
    spec.impact.offset_m = 0.3;
    spec.occupant.as_mut().unwrap().hip_u_m = 0.2;
    spec.contact.model = kind;
    Model::from_spec(&spec).unwrap()
}

/// Car A pushed into B along its velocity (turned a little more each time
/// when `turned`).
pub(crate) fn pushed_in(m: &Model, turned: bool) -> impl Iterator<Item = Vec<f64>> {
    let y0 = initial_state(m);
    (1..8).map(move |step| {
        let mut y = y0.clone();
        let s = step as f64;
        y[idx::X] += y0[idx::VX] * 0.004 * s;
        y[idx::Y] += y0[idx::VY] * 0.004 * s;
        if turned {
            y[idx::PSI] += 0.01 * s;
        }
        y[idx::PER_CAR + idx::X] += 0.05 * s;
        y
    })
}

/// The paper's characteristic (a cubic loading curve, a parabola with
/// a 15 % elastic share on unloading) of stiffness about `k` [N/m^2].
pub(crate) fn paper(k: f64) -> CharacteristicSpec {
    CharacteristicSpec::paper(20.0 * k, 0.0, k, ElasticShare::Ratio(0.15))
}

/// The largest magnitude of the motion's derivative.
fn scale(dy: &[f64]) -> f64 {
    dy[..idx::DYN].iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// What these laws do to a contact model's memory besides what the run does.
pub(crate) trait Laws: ContactModel {
    /// A copy of `mem` in which every loaded unit of the evaluation held by
    /// `s` remembers 5 % more deformation than it has: it is then unloading.
    fn committed_beyond(&self, sc: &Scene, s: &Self::Scratch, mem: &Self::Memory) -> Self::Memory;

    /// Commits `mem` where the run does after an accepted step ending at
    /// `y` (`s` the evaluation there); returns whether a force changed.
    fn commit(&self, sc: &Scene, s: &Self::Scratch, y: &mut [f64], mem: &mut Self::Memory) -> bool {
        self.commit_step(sc, s, y, mem)
    }
}

impl Laws for ZonePairs {
    fn committed_beyond(&self, sc: &Scene, s: &zone_pairs::Scratch, mem: &Memories) -> Memories {
        let mut beyond = mem.clone();
        for (e, el) in self.elements.iter().enumerate() {
            if s.el[e].spring > 0.0 {
                let [sa, sb] = s.el[e].share;
                sc.a.zones[el.a]
                    .model
                    .commit(1.05 * sa, &mut beyond.springs[e][0]);
                sc.b.zones[el.b]
                    .model
                    .commit(1.05 * sb, &mut beyond.springs[e][1]);
            }
        }
        beyond
    }

    fn commit(
        &self,
        sc: &Scene,
        s: &zone_pairs::Scratch,
        _y: &mut [f64],
        mem: &mut Memories,
    ) -> bool {
        // The zone pairs commit a spring at its peak; here every loaded
        // spring, at its share.
        zone_pairs::commit(sc, self, s, mem);
        false
    }
}

impl Laws for Profile {
    fn committed_beyond(&self, _sc: &Scene, s: &Scratch, mem: &ProfileMemory) -> ProfileMemory {
        let mut beyond = mem.clone();
        let mut loaded = Vec::new();
        s.loaded(&mut loaded);
        let (_, c_b) = s.profiles();
        for k in loaded {
            beyond.b[k] = self.b.memory_at(k, 1.05 * c_b[k]);
        }
        beyond
    }
}

/// Runs `check` on `m` with its contact model picked out.
fn with_contact(m: &Model, check: impl Checks) {
    match &m.contact {
        Contact::ZonePairs(c) => check.run(m, c),
        Contact::Profile(c) => check.run(m, &**c),
    }
}

/// A check generic over the contact model.
trait Checks {
    fn run<C: Laws>(self, m: &Model, c: &C);
}

/// A right-hand side with the virgin memory and fresh scratch of its model.
pub(crate) fn virgin<'m, C: ContactModel>(
    m: &'m Model,
    c: &'m C,
) -> (Rhs<'m, C>, C::Memory, C::Scratch) {
    let f = Rhs::new(m, c);
    let mem = c.memory(m.rule == RestitutionRule::GlobalMinDistance);
    let s = c.scratch(&f.sc);
    (f, mem, s)
}

struct CommitKeepsTheForces {
    kind: ContactModelKind,
    turned: bool,
}

impl Checks for CommitKeepsTheForces {
    fn run<C: Laws>(self, m: &Model, c: &C) {
        let CommitKeepsTheForces { kind, turned } = self;
        let (f, _, mut s) = virgin(m, c);
        let mut s2 = s.clone();
        let sc = &f.sc;
        let (mut d, mut d2) = (Derived::new(m), Derived::new(m));
        d.full = true;
        d2.full = true;
        let n = state_len(m);
        let (mut dy, mut dy2, mut dy3) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut loaded, mut sensitive, mut kept) = (0, 0, 0);
        let units = |s: &C::Scratch| {
            let mut u = Vec::new();
            contact::loaded_units::<C>(s, &mut u);
            u.len()
        };
        for mut y in pushed_in(m, turned) {
            let (_, mem, _) = virgin(m, c);
            f.eval(&y, &mem, false, &mut d, &mut s, &mut dy);
            let scale = scale(&dy);
            let mut committed = mem.clone();
            let changed = c.commit(sc, &s, &mut y, &mut committed);
            f.eval(&y, &committed, false, &mut d2, &mut s2, &mut dy2);
            let moved = (0..idx::DYN).find(|&i| (dy[i] - dy2[i]).abs() > 1e-10 * scale);
            if let Some(i) = moved {
                assert!(
                    changed,
                    "{kind:?} state {i}: {} before the commit, {} after, and the commit kept the forces",
                    dy[i], dy2[i]
                );
            } else {
                kept += 1;
            }
            assert_eq!(units(&s), units(&s2), "{kind:?}");
            loaded += units(&s);
            // Committing again: B's new memory moves A's crush (the series
            // split), which A's stations may commit in turn; whatever moves, the
            // commit says so.
            let mut again = committed.clone();
            let changed = c.commit(sc, &s2, &mut y, &mut again);
            f.eval(&y, &again, false, &mut d, &mut s, &mut dy3);
            if let Some(i) = (0..idx::DYN).find(|&i| (dy2[i] - dy3[i]).abs() > 1e-10 * scale) {
                assert!(
                    changed,
                    "{kind:?} state {i}: {} after one commit, {} after two, and the second kept the forces",
                    dy2[i], dy3[i]
                );
            }
            f.eval(&y, &mem, false, &mut d, &mut s, &mut dy);
            let beyond = c.committed_beyond(sc, &s, &mem);
            f.eval(&y, &beyond, false, &mut d2, &mut s2, &mut dy3);
            sensitive += usize::from((0..idx::DYN).any(|i| (dy[i] - dy3[i]).abs() > 1e-6 * scale));
        }
        assert!(
            loaded >= 10,
            "{kind:?}: {loaded} loaded units over the states"
        );
        // Every unit loading and committed at its deformation: every force kept.
        assert_eq!(kept, 7, "{kind:?}: {kept} of 7 states kept their forces");
        // The check can fail: a memory committed 5 % beyond the deformations
        // puts the units on their unloading branches, with other forces.
        assert!(sensitive >= 5, "{kind:?}: {sensitive} states");
    }
}

fn commit_keeps_the_forces(kind: ContactModelKind, turned: bool) {
    // Where a unit's memory is committed at its current deformation the
    // unloading branch starts at the loading curve's force, so the motion's
    // derivative is the same before and after the commit; where the forces
    // move, the commit says so and the run evaluates the derivative again.
    // (Not so for a profile station partly under an inclined front, which
    // keeps the crush of its deepest point: see `profile::commit`.)
    let m = zoned(kind, paper, turned);
    with_contact(&m, CommitKeepsTheForces { kind, turned });
}

struct PartialEvaluationsAgree(ContactModelKind);

impl Checks for PartialEvaluationsAgree {
    fn run<C: Laws>(self, m: &Model, c: &C) {
        let kind = self.0;
        let (f, mem, mut s) = virgin(m, c);
        let sc = &f.sc;
        let mut d = Derived::new(m);
        d.full = true;
        let mut dy = vec![0.0; state_len(m)];
        let mut units = Vec::new();
        let mut loaded = 0;
        for (step, y) in pushed_in(m, true).enumerate() {
            f.eval(&y, &mem, false, &mut d, &mut s, &mut dy);
            contact::loaded_units::<C>(&s, &mut units);
            loaded += units.len();
            assert_eq!(
                contact::any_loaded(c, sc, &y, &mem, &s, &units),
                !units.is_empty(),
                "{kind:?} state {step}"
            );
            for j in 0..m.b.zones.len() {
                let p = contact::zone_area_b(c, sc, &y, &mem, &s, j);
                let full = d.contact.zone_p_b[j];
                assert!(
                    (p - full).abs() <= 1e-12 * full.abs().max(1e-9),
                    "{kind:?} state {step} zone {j}: {p} m^2 alone, {full} m^2 in the full evaluation"
                );
            }
            let (delta, gap) = contact::station_gap(c, sc, &y, &mem, &s);
            assert!(
                (delta - d.contact.delta).abs() <= 1e-12 && (gap - d.gap).abs() <= 1e-12,
                "{kind:?} state {step}: intrusion {delta} m and gap {gap} m alone, {} m and {} m in full",
                d.contact.delta,
                d.gap
            );
            let normal = contact::normal_sum(c, sc, &y, &mem, &s);
            assert!(
                (normal - d.contact.normal_sum).abs() <= 1e-10 * normal.abs().max(1.0),
                "{kind:?} state {step}: normal force {normal} N alone, {} N in full",
                d.contact.normal_sum
            );
            let f = contact::contact_force(c, sc, &y, &mem, &s);
            let g = d.contact.force;
            assert!(
                (f.x - g.x).abs() + (f.y - g.y).abs() <= 1e-10 * (g.x.abs() + g.y.abs()).max(1.0),
                "{kind:?} state {step}: force ({}, {}) N alone, ({}, {}) N in full",
                f.x,
                f.y,
                g.x,
                g.y
            );
        }
        // The states load several units, some partly.
        assert!(
            loaded >= 10,
            "{kind:?}: {loaded} loaded units over the states"
        );
    }
}

fn partial_evaluations_agree(kind: ContactModelKind) {
    // The searches for the contact's start and end, a zone's threshold and
    // the hip impact evaluate only the units they need; each must find what
    // the full evaluation finds.
    let m = zoned(kind, linear_elastic, true);
    with_contact(&m, PartialEvaluationsAgree(kind));
}

#[test]
fn zone_pairs_committing_at_the_shares_keeps_the_forces() {
    commit_keeps_the_forces(ContactModelKind::ZonePairs, true);
}

#[test]
fn profile_committing_a_loading_station_keeps_the_forces() {
    commit_keeps_the_forces(ContactModelKind::Profile, false);
}

#[test]
fn zone_pairs_partial_evaluations_agree_with_the_full_one() {
    partial_evaluations_agree(ContactModelKind::ZonePairs);
}

#[test]
fn profile_partial_evaluations_agree_with_the_full_one() {
    partial_evaluations_agree(ContactModelKind::Profile);
}

#[test]
fn a_spacing_that_needs_more_than_a_million_stations_is_refused_with_their_number() {
    // 1e-300 m would need some 1e300 stations on a face: an error
    // naming the key and the count, not an allocation that overflows.
    let mut spec = linear_central(1200.0, 1400.0, 2.0e6, 12.0);
    for spacing in [1e-300, 1e-7] {
        spec.contact.station_spacing_m = spacing;
        let e = Model::from_spec(&spec).map(|_| ()).unwrap_err().to_string();
        assert!(
            e.contains("contact.station_spacing_m") && e.contains("1000000 stations"),
            "{e}"
        );
        assert!(e.contains("would need"), "{e}");
    }
    // At the floor's side of it a model builds.
    spec.contact.station_spacing_m = 1e-4;
    assert!(Model::from_spec(&spec).is_ok());
}
