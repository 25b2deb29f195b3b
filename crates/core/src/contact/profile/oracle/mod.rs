//! Today's station kernel, kept verbatim as a test oracle for the fast one
//! (issue 21): the full evaluation of the crush-profile contact, every B
//! station through the general series split of `solve.rs` as it was
//! before the fast kernel. Built for tests only (`cfg(test)`, or the
//! `oracle` feature, which the scenario crate's tests turn on to compare
//! both kernels on states recorded from the shipped scenarios).

pub mod check;
mod solve;

use super::{
    AFacing, ASeen, MemoryView, Profile, ProfileMemory, Scratch, friction, observed, peak_rate,
};
use crate::contact::{ContactOut, Relative, Resultant};
use crate::geometry::Vec2;
use crate::layout::idx;
use solve::Edge;

/// The crush-profile contact at `rel` as today's kernel finds it (see
/// [`crate::contact::eval`]), `y` the state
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
    let na_zones = m.a.zones.len();
    let (a, b) = (&p.a, &p.b);
    let pb = observed(m, p, y);
    let pk = MemoryView::of(mem);
    let mut res = Resultant::default();
    let mut normal_sum = 0.0;
    let mut point = Vec2::ZERO;
    let edge = Edge::new(p, rel);
    let range = edge.as_ref().map_or((0, 0), |e| e.range(b));
    s.range = range;
    // B's zones: the integral of crush over each, the stations at rest
    // contributing their permanent sets (kept per zone by the memory), the
    // columns facing A what they carry beyond them where they lie.
    out.zone_p_b.copy_from_slice(&mem.rest_b);
    let (mut hip_excess, mut hip_excess_dot) = (0.0, 0.0);
    let mut guess = None;
    for k in range.0..range.1 {
        let law = &b.stations[k];
        s.n_a_cols[k] = 0;
        let (a_cols, n_a_cols) = (&mut s.a_cols[k], &mut s.n_a_cols[k]);
        let solved = edge.as_ref().and_then(|e| {
            solve::station(p, e, &pk, &mem.hints, rel, k, guess, |c| {
                if (*n_a_cols as usize) < a_cols.len() {
                    a_cols[*n_a_cols as usize] = AFacing {
                        zone: c.a_zone,
                        c: c.c_a,
                        rate: c.d_dot - c.rate_b,
                    };
                    *n_a_cols += 1;
                }
                let fric = friction(m, c.f_n, c.v_t);
                let f = Vec2::new(fric, p.b_sign * c.f_n);
                res.force = res.force + f;
                res.moment_a += (c.point - rel.off).cross(f);
                res.moment_b -= c.point.cross(f);
                normal_sum += c.f_n;
                point = point + c.point.scale(c.f_n);
                // Powers: the spring's work splits into B's (its own crush
                // rate, B's stations being material points) and A's (the
                // rest); the damper and the friction work on the relative
                // motion.
                let spring = c.f_s * c.v_close;
                let to_b = c.f_s * c.rate_b;
                dy[idx::Q_ZONES + c.a_zone] += spring - to_b;
                out.zone_force_a[c.a_zone] += c.f_n;
                for i in 0..law.n {
                    let (zb, w) = (law.zones[i], law.frac[i]);
                    dy[idx::Q_ZONES + na_zones + zb] += to_b * w;
                    out.zone_force_b[zb] += c.f_n * w;
                    let (lo, hi) = b.zone_spans[zb];
                    let (area, rate) = c.excess_over(lo, hi);
                    out.zone_p_b[zb] += area;
                    out.zone_rate_b[zb] += rate;
                }
                if let Some((lo, hi, covered)) = p.hip_window {
                    let (e, r) = c.excess_over(lo, hi);
                    hip_excess += e / covered;
                    hip_excess_dot += r / covered;
                }
                dy[idx::Q_VISC] += (c.f_n - c.f_s) * c.v_close;
                dy[idx::Q_FRICTION] += -fric * c.v_t;
                if let Some(wall) = &m.barrier {
                    // A barrier's load cells: the column's force over its
                    // width across the wall.
                    let u = c.point.x + p.b_cog_u;
                    let half = 0.5 * c.width();
                    wall.spread(u - half, u + half, c.f_n, &mut out.barrier_columns);
                }
            })
        });
        guess = solved.as_ref().and_then(|st| st.guess);
        let Some(st) = solved else {
            s.loaded[k] = false;
            continue;
        };
        s.loaded[k] = true;
        s.c_b[k] = st.c_b;
        s.c_peak[k] = st.c_peak;
        s.rate_peak[k] = st.rate_peak;
        s.rate_b[k] = st.rate_b;
        s.c_a_at[k] = st.c_a;
        s.rate_a_at[k] = st.rate_a;
        s.frac[k] = st.frac;
    }
    out.normal_sum = normal_sum;
    out.point = if normal_sum > 0.0 {
        point.scale(1.0 / normal_sum)
    } else {
        Vec2::ZERO
    };
    // How the largest crush of each station facing A grows.
    let off = m.peaks_offset();
    for k in range.0..range.1 {
        if !s.loaded[k] {
            s.c_b[k] = pk.b_rest(b, k);
            s.rate_b[k] = 0.0;
            continue;
        }
        if !mem.envelope_only {
            dy[off + k] = peak_rate(s.c_peak[k], s.rate_peak[k], pb[k]);
        }
    }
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
        (delta, delta_dot) = (hip_excess, hip_excess_dot);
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
    out.delta = delta;
    out.delta_dot = delta_dot;
    if full {
        // Every station, for the commit and the outputs: B's at rest at
        // their permanent sets, A's read from B's.
        for k in (0..range.0).chain(range.1..b.len()) {
            s.loaded[k] = false;
            s.c_b[k] = pk.b_rest(b, k);
            s.rate_b[k] = 0.0;
        }
        a_profile(p, edge.as_ref(), &pk, s);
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
    res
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
fn a_profile(p: &Profile, edge: Option<&Edge>, pk: &MemoryView, s: &mut Scratch) {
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
