//! One evaluation of the crush-profile contact: the sweep over the B
//! stations facing A's front, what their columns add up to, the stations'
//! observers, the intrusion at the hip, A's crush profile, and the partial
//! evaluations of the event searches.

use super::solve::{self, Edge, Solved};
use super::{MemoryView, Profile, ProfileMemory, StationLaw};
use crate::contact::{ContactOut, Relative, Resultant};
use crate::geometry::Vec2;
use crate::layout::idx;
use crate::smooth::tanh_ratio;

/// A's crush facing one column of a B station: A's zone there, its crush
/// \[m\] and its rate for A's material [m/s].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct AFacing {
    pub(super) zone: usize,
    pub(super) c: f64,
    pub(super) rate: f64,
}

/// What a B station shows one of A's zones: nothing (it carries no load,
/// or lies off the face), A's crush and rate in a column facing the zone,
/// or only columns facing other zones (with the station's average over
/// them).
#[derive(Clone, Copy, Debug)]
pub(super) enum ASeen {
    Rest,
    Zone((f64, f64)),
    Other((f64, f64)),
}

impl ASeen {
    /// A's crush and rate it shows (its column facing the zone's, or its
    /// average over the columns facing others), or `rest` where it carries
    /// no load.
    pub(super) fn value_or(self, rest: (f64, f64)) -> (f64, f64) {
        match self {
            ASeen::Rest => rest,
            ASeen::Zone(v) | ASeen::Other(v) => v,
        }
    }
}

/// What an evaluation finds at each B station, and A's crush at its
/// stations.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    /// The range of B stations facing A's front in the last sweep.
    pub(super) range: (usize, usize),
    /// Per B station: whether it carries load, its crush [m], the crush
    /// its memory follows [m] and its rate [m/s], its crush rate [m/s], A's
    /// crush there [m], its rate there [m/s] and A's share `c_A / d` [-].
    pub(super) loaded: Vec<bool>,
    pub(super) c_b: Vec<f64>,
    pub(super) c_peak: Vec<f64>,
    pub(super) rate_peak: Vec<f64>,
    pub(super) rate_b: Vec<f64>,
    pub(super) c_a_at: Vec<f64>,
    pub(super) rate_a_at: Vec<f64>,
    /// Per B station: A's crush and its rate facing each of its columns,
    /// with A's zone there (up to three, one per material of A facing it),
    /// and how many.
    pub(super) a_cols: Vec<[AFacing; 3]>,
    pub(super) n_a_cols: Vec<u8>,
    pub(super) frac: Vec<f64>,
    /// Per A station: its crush [m] and the crush rate of its material [m/s].
    pub(super) c_a: Vec<f64>,
    pub(super) rate_a: Vec<f64>,
    /// Per B station: the largest crush its memory followed [m] over the
    /// evaluations of the step numbered in `seen_step` (the memory's
    /// [`ProfileMemory::step`]). The commit records no largest crush above
    /// it: the observer integrates the rates sampled at the stages, and a
    /// pulse in a rate narrower than the step (where A's front slides
    /// past a jump between two neighbouring A stations' memories, a rate
    /// that grows as 1/h with the station spacing h) would otherwise carry
    /// it far past any crush the station reached.
    pub(super) seen: Vec<f64>,
    pub(super) seen_step: Vec<u64>,
}

impl Scratch {
    pub fn new(p: &Profile) -> Self {
        let (na, nb) = (p.a.len(), p.b.len());
        Scratch {
            range: (0, 0),
            loaded: vec![false; nb],
            c_b: vec![0.0; nb],
            c_peak: vec![0.0; nb],
            rate_peak: vec![0.0; nb],
            rate_b: vec![0.0; nb],
            c_a_at: vec![0.0; nb],
            rate_a_at: vec![0.0; nb],
            a_cols: vec![[AFacing::default(); 3]; nb],
            n_a_cols: vec![0; nb],
            frac: vec![f64::NAN; nb],
            c_a: vec![0.0; na],
            rate_a: vec![0.0; na],
            seen: vec![f64::NEG_INFINITY; nb],
            seen_step: vec![u64::MAX; nb],
        }
    }

    /// The largest crush B station `k`'s memory followed [m] in the
    /// evaluations of step `step` (minus infinity where none found it
    /// loaded).
    pub(super) fn seen_in(&self, k: usize, step: u64) -> f64 {
        if self.seen_step[k] == step {
            self.seen[k]
        } else {
            f64::NEG_INFINITY
        }
    }

    /// What B station `k` (an index as a float, possibly off the face)
    /// showed A's zone `zone` in the last full sweep.
    pub(super) fn a_seen(&self, k: f64, zone: usize) -> ASeen {
        let (k0, k1) = self.range;
        if !(k >= k0 as f64 && k < k1 as f64 && self.loaded[k as usize]) {
            return ASeen::Rest;
        }
        let k = k as usize;
        let cols = &self.a_cols[k][..self.n_a_cols[k] as usize];
        match cols.iter().find(|f| f.zone == zone) {
            Some(f) => ASeen::Zone((f.c, f.rate)),
            None => ASeen::Other((self.c_a_at[k], self.rate_a_at[k])),
        }
    }

    /// B station `k`'s share `c_A / d` if it carried load.
    pub fn hint(&self, k: usize) -> Option<f64> {
        (k >= self.range.0 && k < self.range.1 && self.loaded[k]).then(|| self.frac[k])
    }

    /// The loaded B stations.
    pub fn loaded(&self, into: &mut Vec<usize>) {
        into.extend((self.range.0..self.range.1).filter(|&k| self.loaded[k]));
    }

    /// A's crush at every station [m] and B's at every station [m], as of
    /// the last full evaluation.
    pub fn profiles(&self) -> (&[f64], &[f64]) {
        (&self.c_a, &self.c_b)
    }

    /// B's crush rate at every station [m/s], as of the last full evaluation.
    pub fn rates_b(&self) -> &[f64] {
        &self.rate_b
    }
}

/// The observed largest crushes of B's stations in the state `y`.
pub(crate) fn observed<'a>(m: &crate::contact::Scene, p: &Profile, y: &'a [f64]) -> &'a [f64] {
    let off = m.peaks_offset();
    &y[off..off + p.b.len()]
}

/// How fast a station's observed largest crush `c_p` [m] grows at crush
/// `c` [m] growing at `rate` [m/s]: with it while the crush is at its
/// largest, and pulled up to it (time constant [`PULL_S`]) where the
/// integration has let it fall behind; held while the station unloads.
/// The observer feeds no force: it keeps the peak a station reaches inside
/// a step (or as A's front leaves it) for the commit at the step's end.
#[inline]
pub(super) fn peak_rate(c: f64, rate: f64, c_p: f64) -> f64 {
    if c >= c_p {
        rate.max(0.0) + (c - c_p) / PULL_S
    } else {
        0.0
    }
}

/// The time constant that pulls an observed largest crush up to the crush
/// where the two drift apart [s]: long against the steps, so it stiffens
/// nothing.
pub(super) const PULL_S: f64 = 2e-3;

/// The friction force on A along B's face \[N\] of a column with normal
/// force `f_n` \[N\] sliding at `v_t` [m/s].
#[inline]
pub(super) fn friction(m: &crate::contact::Scene, f_n: f64, v_t: f64) -> f64 {
    -m.mu_contact * f_n * tanh_ratio(v_t, m.v_eps_contact) * v_t
}

/// What the loaded columns of one evaluation add up to: the resultant,
/// the normal forces and where they act, and the hip window's crush.
#[derive(Default)]
pub(super) struct Sums {
    pub(super) res: Resultant,
    pub(super) normal_sum: f64,
    /// The normal-force-weighted sum of the columns' points [N m].
    pub(super) point: Vec2,
    /// The columns' crush beyond their stations' permanent sets over the
    /// hip's window, per unit of its length covered [m], and its rate [m/s].
    pub(super) hip_excess: f64,
    pub(super) hip_excess_dot: f64,
}

impl Sums {
    /// Adds column `c` of a B station with law `law`: its force and
    /// moments, the zones' forces, deformation areas and powers in `out`
    /// and `dy`, the hip window's crush, a barrier's load cells.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(super) fn add(
        &mut self,
        m: &crate::contact::Scene,
        p: &Profile,
        rel: &Relative,
        law: &StationLaw,
        c: &solve::Column,
        out: &mut ContactOut,
        dy: &mut [f64],
    ) {
        let na_zones = m.a.zones.len();
        let fric = friction(m, c.f_n, c.v_t);
        let f = Vec2::new(fric, p.b_sign * c.f_n);
        self.res.force = self.res.force + f;
        self.res.moment_a += (c.point - rel.off).cross(f);
        self.res.moment_b -= c.point.cross(f);
        self.normal_sum += c.f_n;
        self.point = self.point + c.point.scale(c.f_n);
        // Powers: the spring's work splits into B's (its own crush rate,
        // B's stations being material points) and A's (the rest); the
        // damper and the friction work on the relative motion.
        let spring = c.f_s * c.v_close;
        let to_b = c.f_s * c.rate_b;
        dy[idx::Q_ZONES + c.a_zone] += spring - to_b;
        out.zone_force_a[c.a_zone] += c.f_n;
        for i in 0..law.n {
            let (zb, w) = (law.zones[i], law.frac[i]);
            dy[idx::Q_ZONES + na_zones + zb] += to_b * w;
            out.zone_force_b[zb] += c.f_n * w;
            let (lo, hi) = p.b.zone_spans[zb];
            let (area, rate) = c.excess_over(lo, hi);
            out.zone_p_b[zb] += area;
            out.zone_rate_b[zb] += rate;
        }
        if let Some((lo, hi, covered)) = p.hip_window {
            let (e, r) = c.excess_over(lo, hi);
            self.hip_excess += e / covered;
            self.hip_excess_dot += r / covered;
        }
        dy[idx::Q_VISC] += (c.f_n - c.f_s) * c.v_close;
        dy[idx::Q_FRICTION] += -fric * c.v_t;
        if let Some(wall) = &m.barrier {
            // A barrier's load cells: the column's force over its width
            // across the wall.
            let u = c.point.x + p.b_cog_u;
            let half = 0.5 * c.width();
            wall.spread(u - half, u + half, c.f_n, &mut out.barrier_columns);
        }
    }
}

/// The crush-profile contact at `rel` (see [`super::eval`]), `y` the state
/// (whose tail holds the stations' largest crushes, whose rates this fills in `dy`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn eval(
    m: &crate::contact::Scene,
    p: &Profile,
    rel: &Relative,
    y: &[f64],
    mem: &ProfileMemory,
    full: bool,
    out: &mut ContactOut,
    s: &mut Scratch,
    dy: &mut [f64],
) -> Resultant {
    out.clear_zones();
    for q in &mut dy[idx::DYN..] {
        *q = 0.0;
    }
    let pk = MemoryView::of(mem);
    let edge = Edge::new(p, rel);
    let range = edge.as_ref().map_or((0, 0), |e| e.range(&p.b));
    s.range = range;
    // B's zones: the integral of crush over each, the stations at rest
    // contributing their permanent sets (kept per zone by the memory), the
    // columns facing A what they carry beyond them where they lie.
    out.zone_p_b.copy_from_slice(&mem.rest_b);
    let sums = match &edge {
        Some(e) => sweep(m, p, rel, e, &pk, mem, out, s, dy),
        None => Sums::default(),
    };
    out.normal_sum = sums.normal_sum;
    out.point = if sums.normal_sum > 0.0 {
        sums.point.scale(1.0 / sums.normal_sum)
    } else {
        Vec2::ZERO
    };
    observer_rates(m, p, y, &pk, mem, s, dy);
    (out.delta, out.delta_dot) = intrusion(p, &pk, s, &sums);
    if full {
        full_outputs(p, edge.as_ref(), &pk, s, out);
    }
    sums.res
}

/// Solves the B stations facing A's front (`s.range`), each by the fast
/// kernel where it can and by the general one where not, into `s`, and
/// adds up their columns.
#[allow(clippy::too_many_arguments)]
pub(super) fn sweep(
    m: &crate::contact::Scene,
    p: &Profile,
    rel: &Relative,
    e: &Edge,
    pk: &MemoryView,
    mem: &ProfileMemory,
    out: &mut ContactOut,
    s: &mut Scratch,
    dy: &mut [f64],
) -> Sums {
    let mut sums = Sums::default();
    let mut guess = None;
    for k in s.range.0..s.range.1 {
        let law = &p.b.stations[k];
        s.n_a_cols[k] = 0;
        let (a_cols, n_a_cols) = (&mut s.a_cols[k], &mut s.n_a_cols[k]);
        let mut on_column = |c: &solve::Column| {
            if (*n_a_cols as usize) < a_cols.len() {
                a_cols[*n_a_cols as usize] = AFacing {
                    zone: c.a_zone,
                    c: c.c_a,
                    rate: c.d_dot - c.rate_b,
                };
                *n_a_cols += 1;
            }
            sums.add(m, p, rel, law, c, out, dy);
        };
        let solved = solve::fast_station(p, e, pk, &mem.hints, rel, k, guess, &mut on_column)
            .unwrap_or_else(|| solve::station(p, e, pk, &mem.hints, rel, k, guess, &mut on_column));
        guess = solved.as_ref().and_then(|st| st.guess);
        let Some(st) = solved else {
            s.loaded[k] = false;
            continue;
        };
        s.loaded[k] = true;
        s.c_b[k] = st.c_b;
        s.c_peak[k] = st.c_peak;
        s.seen[k] = st.c_peak.max(s.seen_in(k, mem.step));
        s.seen_step[k] = mem.step;
        s.rate_peak[k] = st.rate_peak;
        s.rate_b[k] = st.rate_b;
        s.c_a_at[k] = st.c_a;
        s.rate_a_at[k] = st.rate_a;
        s.frac[k] = st.frac;
    }
    sums
}

/// How the largest crush of each station facing A grows (into `dy`); the
/// unloaded ones at rest at their permanent sets in `s`.
pub(super) fn observer_rates(
    m: &crate::contact::Scene,
    p: &Profile,
    y: &[f64],
    pk: &MemoryView,
    mem: &ProfileMemory,
    s: &mut Scratch,
    dy: &mut [f64],
) {
    let pb = observed(m, p, y);
    let off = m.peaks_offset();
    for k in s.range.0..s.range.1 {
        if !s.loaded[k] {
            s.c_b[k] = pk.b_rest(&p.b, k);
            s.rate_b[k] = 0.0;
            continue;
        }
        if !mem.envelope_only {
            dy[off + k] = peak_rate(s.c_peak[k], s.rate_peak[k], pb[k]);
        }
    }
}

/// The intrusion at the occupant station [m] and its rate [m/s].
pub(super) fn intrusion(p: &Profile, pk: &MemoryView, s: &Scratch, sums: &Sums) -> (f64, f64) {
    let (b, range) = (&p.b, s.range);
    let at_b = |k: usize| {
        if k >= range.0 && k < range.1 {
            (s.c_b[k], s.rate_b[k])
        } else {
            (pk.b_rest(b, k), 0.0)
        }
    };
    let (mut delta, mut delta_dot) = (0.0, 0.0);
    if p.hip_window.is_some() {
        // Over the window: the stations' permanent sets, and the columns'
        // crush beyond them where they lie.
        (delta, delta_dot) = (sums.hip_excess, sums.hip_excess_dot);
        for &(k, w) in &p.hip {
            delta += w * pk.b_rest(b, k);
        }
    } else {
        for &(k, w) in &p.hip {
            let (c, r) = at_b(k);
            delta += w * c;
            delta_dot += w * r;
        }
    }
    (delta, delta_dot)
}

/// What only a full evaluation fills: every station, for the commit and
/// the outputs (B's at rest at their permanent sets, A's read from B's),
/// A's zones' deformation areas and both faces' depth flags.
pub(super) fn full_outputs(
    p: &Profile,
    edge: Option<&Edge>,
    pk: &MemoryView,
    s: &mut Scratch,
    out: &mut ContactOut,
) {
    let (a, b, range) = (&p.a, &p.b, s.range);
    for k in (0..range.0).chain(range.1..b.len()) {
        s.loaded[k] = false;
        s.c_b[k] = pk.b_rest(b, k);
        s.rate_b[k] = 0.0;
    }
    a_profile(p, edge, pk, s);
    for (i, law) in a.stations.iter().enumerate() {
        for q in 0..law.n {
            out.zone_p_a[law.zones[q]] += s.c_a[i] * law.frac[q] * a.h_m;
        }
    }
    out.depth_a.iter_mut().for_each(|v| *v = false);
    out.depth_b.iter_mut().for_each(|v| *v = false);
    for (i, &c) in s.c_a.iter().enumerate() {
        if let Some(j) = a.past_depth(i, c) {
            out.depth_a[j] = true;
        }
    }
    for (k, &c) in s.c_b.iter().enumerate() {
        if let Some(j) = b.past_depth(k, c) {
            out.depth_b[j] = true;
        }
    }
}

/// A's crush at its stations, read between the B stations that faced them
/// (each station's own permanent set where nothing presses on it), and its
/// rate for A's material: the rate at the facing point of B's face, plus
/// the crush's gradient along B's face times the point's sliding speed.
///
/// Each A station reads only its own material's crush: from the columns
/// of those B stations that faced A's zone of the station (the larger
/// part of it, for one straddling a boundary), a B station facing only
/// another zone of A giving way to its neighbour. Across a boundary
/// between A's materials the crush steps, and read through the step, as
/// the cars slide, its gradient would give the station a rate (and a
/// loading flag) of the other material's.
pub(super) fn a_profile(p: &Profile, edge: Option<&Edge>, pk: &MemoryView, s: &mut Scratch) {
    let (a, b) = (&p.a, &p.b);
    let (k0, k1) = s.range;
    for i in 0..a.len() {
        let rest = pk.a_rest(a, i);
        let Some(e) = edge.filter(|_| k1 > k0) else {
            s.c_a[i] = rest;
            s.rate_a[i] = 0.0;
            continue;
        };
        let lambda = (i as f64 + 0.5) / a.len() as f64;
        let at = e.s0 + lambda * e.ds;
        let kappa = (b.start_m - at) / b.h_m - 0.5;
        let kf = kappa.floor();
        let tau = kappa - kf;
        let zone = a.stations[i].main_zone();
        let at_rest = (rest, 0.0);
        let ((c0, r0), (c1, r1)) = match (s.a_seen(kf, zone), s.a_seen(kf + 1.0, zone)) {
            (ASeen::Zone(v0), ASeen::Zone(v1)) => (v0, v1),
            (ASeen::Zone(v), ASeen::Other(_)) | (ASeen::Other(_), ASeen::Zone(v)) => (v, v),
            (ASeen::Zone(v), ASeen::Rest) => (v, at_rest),
            (ASeen::Rest, ASeen::Zone(v)) => (at_rest, v),
            (v0, v1) => (v0.value_or(at_rest), v1.value_or(at_rest)),
        };
        let c = (1.0 - tau) * c0 + tau * c1;
        if c <= rest {
            s.c_a[i] = rest;
            s.rate_a[i] = 0.0;
            continue;
        }
        // kappa grows toward B's rear, against u: d c / d u = -(c1 - c0) / h.
        let slide = e.s0_dot + lambda * e.ds_dot;
        s.c_a[i] = c;
        s.rate_a[i] = (1.0 - tau) * r0 + tau * r1 - (c1 - c0) / b.h_m * slide;
    }
}

/// The cars at one pose, for the partial evaluations (the searches of the
/// contact's start and end, of a zone's threshold, of the hip impact and of
/// the force's peak): each sweeps only the B stations it needs, and finds
/// what the full evaluation ([`eval`]) finds there.
pub(crate) struct Pose<'a> {
    /// The crush profiles.
    pub p: &'a Profile,
    /// A relative to B.
    pub rel: &'a Relative,
    /// The stations' memory.
    pub mem: &'a ProfileMemory,
}

impl Pose<'_> {
    /// Sweeps the B stations `ks` and hands each to `visit` (and each
    /// loaded column to `column`).
    pub(super) fn sweep(
        &self,
        ks: impl Iterator<Item = usize>,
        mut visit: impl FnMut(usize, Option<&Solved>, &MemoryView),
        mut column: impl FnMut(&solve::Column),
    ) {
        let (p, mem) = (self.p, self.mem);
        let pk = MemoryView::of(mem);
        let edge = Edge::new(p, self.rel);
        let mut last: Option<(usize, Solved)> = None;
        for k in ks {
            let guess = last.filter(|l| l.0 + 1 == k).and_then(|l| l.1.guess);
            let st = edge.as_ref().and_then(|e| {
                let (hints, rel) = (&mem.hints, self.rel);
                solve::fast_station(p, e, &pk, hints, rel, k, guess, &mut column)
                    .unwrap_or_else(|| solve::station(p, e, &pk, hints, rel, k, guess, &mut column))
            });
            last = st.map(|st| (k, st));
            visit(k, st.as_ref(), &pk);
        }
    }

    /// The B stations facing A's front.
    pub(super) fn facing(&self) -> std::ops::Range<usize> {
        let (k0, k1) = Edge::new(self.p, self.rel).map_or((0, 0), |e| e.range(&self.p.b));
        k0..k1
    }

    /// The resultant contact force on A \[N\] in B's frame (`m` for the friction).
    pub(crate) fn contact_force(&self, m: &crate::contact::Scene) -> Vec2 {
        let mut f = Vec2::ZERO;
        self.sweep(
            self.facing(),
            |_, _, _| {},
            |c| {
                f = f + Vec2::new(friction(m, c.f_n, c.v_t), self.p.b_sign * c.f_n);
            },
        );
        f
    }

    /// The sum of the stations' normal forces \[N\].
    pub(crate) fn normal_sum(&self) -> f64 {
        let mut f = 0.0;
        self.sweep(
            self.facing(),
            |_, st, _| f += st.map_or(0.0, |st| st.normal),
            |_| {},
        );
        f
    }

    /// Whether any of the B stations `units` carries load.
    pub(crate) fn any_loaded(&self, units: &[usize]) -> bool {
        let mut any = false;
        self.sweep(
            units.iter().copied(),
            |_, st, _| any |= st.is_some_and(|st| st.normal > 0.0),
            |_| {},
        );
        any
    }

    /// B zone `j`'s deformation area [m^2] from its stations only.
    pub(crate) fn zone_area_b(&self, j: usize) -> f64 {
        let b = &self.p.b;
        let (k0, k1) = b.zone_stations[j];
        let (lo, hi) = b.zone_spans[j];
        let (mut rest, mut excess) = (0.0, 0.0);
        self.sweep(
            k0..k1,
            |k, _, pk| {
                let law = &b.stations[k];
                for i in 0..law.n {
                    if law.zones[i] == j {
                        rest += pk.b_rest(b, k) * law.frac[i] * b.h_m;
                    }
                }
            },
            |c| excess += c.excess_over(lo, hi).0,
        );
        rest + excess
    }

    /// The intrusion at the occupant station [m] from the hip's stations only.
    pub(crate) fn station_intrusion(&self) -> f64 {
        let p = self.p;
        let (mut delta, mut excess) = (0.0, 0.0);
        let mut w_of = p.hip.iter();
        let window = p.hip_window;
        self.sweep(
            p.hip.iter().map(|h| h.0),
            |k, st, pk| {
                let w = w_of.next().map_or(0.0, |h| h.1);
                let rest = pk.b_rest(&p.b, k);
                delta += w * match window {
                    Some(_) => rest,
                    None => st.map_or(rest, |st| st.c_b),
                };
            },
            |c| {
                if let Some((lo, hi, covered)) = window {
                    excess += c.excess_over(lo, hi).0 / covered;
                }
            },
        );
        delta + excess
    }
}
