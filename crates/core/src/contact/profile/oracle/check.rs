//! The fast kernel against the oracle on the states of a run.

use super::super::{Profile, ProfileMemory, Scratch};
use crate::contact::{Contact, ContactOut, Relative, Resultant, Scene};
use crate::error::SimError;
use crate::layout::idx;
use crate::model::Model;

/// The largest disagreement between the fast kernel and the oracle over a
/// run's states: each quantity's difference relative to the largest
/// magnitude of its group (a force's components, a per-zone vector, the
/// stations' observer rates) in the oracle's evaluation.
#[derive(Clone, Debug, Default)]
pub struct Mismatch {
    /// The largest relative difference found.
    pub worst: f64,
    /// The quantity, state and evaluation kind where it was found.
    pub what: String,
    /// How many states were compared (each both as a stage and as a full
    /// evaluation).
    pub states: usize,
    /// How many B stations carried load, summed over the states' full
    /// evaluations (so that a run that never touched shows as such).
    pub loaded_stations: usize,
}

impl Mismatch {
    fn offer(&mut self, what: &str, state: usize, full: bool, new: &[f64], old: &[f64]) {
        let scale = old.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in new.iter().zip(old) {
            let d = if a == b {
                0.0
            } else if scale > 0.0 {
                (a - b).abs() / scale
            } else {
                f64::INFINITY
            };
            if d > self.worst || d.is_nan() {
                self.worst = if d.is_nan() { f64::INFINITY } else { d };
                self.what = format!("{what} at state {state} (full: {full})");
            }
        }
    }
}

/// One kernel's evaluation at a state.
struct Eval {
    res: Resultant,
    out: ContactOut,
    dy: Vec<f64>,
    s: Scratch,
}

fn evaluate(
    (sc, p): (&Scene, &Profile),
    y: &[f64],
    mem: &ProfileMemory,
    full: bool,
    oracle: bool,
) -> Eval {
    let m = sc;
    let rel = Relative::at(y);
    let mut out = ContactOut::new(m);
    let mut s = Scratch::new(p);
    let mut dy = vec![0.0; y.len()];
    let res = if oracle {
        super::eval(m, p, &rel, y, mem, full, &mut out, &mut s, &mut dy)
    } else {
        super::super::eval(m, p, &rel, y, mem, full, &mut out, &mut s, &mut dy)
    };
    Eval { res, out, dy, s }
}

/// Compares the fast kernel with the oracle on every `every`-th accepted
/// step's starting state of a run of `m` (which must use the crush
/// profiles), both as a stage evaluation and as a full one: forces,
/// moments, the per-zone outputs, the intrusion, the contact's state
/// derivatives (the ledger's powers and the stations' observers) and the
/// profiles of both faces. The depth flags and the loaded stations must
/// agree exactly; a disagreement there counts as infinite.
pub fn compare_kernels(m: &Model, every: usize) -> Result<Mismatch, SimError> {
    let Contact::Profile(p) = &m.contact else {
        panic!("the kernel oracle compares crush-profile runs")
    };
    let sc = m.scene();
    let mut mm = Mismatch::default();
    for (i, (y, mem, _door)) in crate::run::accepted_states(m, &**p, every)?
        .iter()
        .enumerate()
    {
        mm.states += 1;
        for full in [false, true] {
            let (a, b) = (
                evaluate((&sc, p), y, mem, full, false),
                evaluate((&sc, p), y, mem, full, true),
            );
            let f = |r: &Resultant| vec![r.force.x, r.force.y];
            mm.offer("force", i, full, &f(&a.res), &f(&b.res));
            mm.offer(
                "moment about A's COG",
                i,
                full,
                &[a.res.moment_a],
                &[b.res.moment_a],
            );
            mm.offer(
                "moment about B's COG",
                i,
                full,
                &[a.res.moment_b],
                &[b.res.moment_b],
            );
            let (oa, ob) = (&a.out, &b.out);
            mm.offer("normal sum", i, full, &[oa.normal_sum], &[ob.normal_sum]);
            mm.offer(
                "point",
                i,
                full,
                &[oa.point.x, oa.point.y],
                &[ob.point.x, ob.point.y],
            );
            mm.offer("intrusion", i, full, &[oa.delta], &[ob.delta]);
            mm.offer("intrusion rate", i, full, &[oa.delta_dot], &[ob.delta_dot]);
            mm.offer("zone_p_a", i, full, &oa.zone_p_a, &ob.zone_p_a);
            mm.offer("zone_force_a", i, full, &oa.zone_force_a, &ob.zone_force_a);
            mm.offer("zone_p_b", i, full, &oa.zone_p_b, &ob.zone_p_b);
            mm.offer("zone_rate_b", i, full, &oa.zone_rate_b, &ob.zone_rate_b);
            mm.offer("zone_force_b", i, full, &oa.zone_force_b, &ob.zone_force_b);
            mm.offer(
                "barrier columns",
                i,
                full,
                &oa.barrier_columns,
                &ob.barrier_columns,
            );
            let zones = idx::Q_ZONES + m.a.zones.len() + m.b.zones.len();
            for (what, r) in [
                ("damper power", idx::Q_VISC..idx::Q_VISC + 1),
                ("friction power", idx::Q_FRICTION..idx::Q_FRICTION + 1),
                ("zone powers", idx::Q_ZONES..zones),
                ("stations' observer rates", zones..y.len()),
            ] {
                mm.offer(what, i, full, &a.dy[r.clone()], &b.dy[r]);
            }
            let (mut la, mut lb) = (Vec::new(), Vec::new());
            a.s.loaded(&mut la);
            b.s.loaded(&mut lb);
            let exact = la == lb && oa.depth_a == ob.depth_a && oa.depth_b == ob.depth_b;
            if !exact {
                mm.worst = f64::INFINITY;
                mm.what = format!("loaded stations or depth flags at state {i} (full: {full})");
            }
            if full {
                mm.loaded_stations += la.len();
                let ((ca, cb), (ca_o, cb_o)) = (a.s.profiles(), b.s.profiles());
                mm.offer("A's crush profile", i, full, ca, ca_o);
                mm.offer("B's crush profile", i, full, cb, cb_o);
                mm.offer("B's crush rates", i, full, a.s.rates_b(), b.s.rates_b());
            }
        }
    }
    Ok(mm)
}
