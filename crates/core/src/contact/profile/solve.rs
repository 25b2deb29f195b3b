//! One B station against A's front: the depth A reaches there, the series
//! split with A's material facing it, and the station's crush and force.
//!
//! A station whose width faces a boundary between two different materials
//! of A's front is split there into columns, each solved against one
//! material; the station's crush is the columns' crushes averaged over its
//! width (the part of it A does not reach resting at its permanent set).
//! As A slides, a boundary or a corner of A's front moves across the
//! station and its crush follows linearly in the boundary's position: the
//! stations of a window then add up to a smooth total, where reading the
//! boundary between stations would make every station jump at once, in
//! step with the grid.

use super::memory::VIRGIN;
use super::{FaceProfile, MemoryView, Profile, StationMemory};
use crate::contact::Relative;
use crate::geometry::Vec2;
use broadside_zones::{Hysteresis, Memory, PerWidth, Split, Zone, cubic_force_slope, series_solve};

/// The most zone ends of A's front an evaluation keeps (its zones' count).
const MAX_ZONES: usize = 16;

/// A's front in B's frame at one pose: its two ends, their B-face
/// coordinates and depths, the rates of these, and where A's zones end
/// along B's face.
pub(super) struct Edge {
    /// B-face coordinate (u, footprint frame) of A's first end [m] and the
    /// second's less it.
    pub s0: f64,
    pub ds: f64,
    /// Depth of the first end past B's surface [m] and the second's less it.
    pub d0: f64,
    pub dd: f64,
    /// Their rates [m/s].
    pub s0_dot: f64,
    pub ds_dot: f64,
    pub d0_dot: f64,
    pub dd_dot: f64,
    /// A's face length per unit of B's, `|dsigma / ds|` [-], and its rate [1/s].
    pub j: f64,
    pub j_dot: f64,
    /// The B-face interval A's front spans [m], and its ends' rates [m/s].
    pub s_lo: f64,
    pub s_hi: f64,
    s_lo_dot: f64,
    s_hi_dot: f64,
    /// A's material boundaries along B's face, ascending: position [m],
    /// rate [m/s], the zone below and the zone above.
    cuts: [(f64, f64, usize, usize); MAX_ZONES],
    n_cuts: usize,
    /// A's zones along B's face, ascending: the upper end of each [m] and
    /// the zone (the last reaching past the face's end).
    zones: [(f64, usize); MAX_ZONES],
    n_zones: usize,
}

impl Edge {
    /// None when A's front is edge-on to B's face or nowhere past it.
    #[inline]
    pub fn new(p: &Profile, rel: &Relative) -> Option<Edge> {
        let len_a = p.a.h_m * p.a.len() as f64;
        let e0 = rel.place_point(Vec2::new(p.a_u, p.a.start_m - p.a_cog_v));
        let e1 = rel.place_point(Vec2::new(p.a_u, p.a.start_m - len_a - p.a_cog_v));
        let (v0, v1) = (rel.field.at(e0), rel.field.at(e1));
        let (s0, s1) = (e0.x + p.b_cog_u, e1.x + p.b_cog_u);
        let (d0, d1) = (p.b_sign * (p.b_v - e0.y), p.b_sign * (p.b_v - e1.y));
        let ds = s1 - s0;
        if ds.abs() < 1e-6 * len_a || d0.max(d1) <= 0.0 {
            return None;
        }
        let j = len_a / ds.abs();
        let ds_dot = v1.x - v0.x;
        let (s_lo, s_hi, s_lo_dot, s_hi_dot) = if ds > 0.0 {
            (s0, s1, v0.x, v1.x)
        } else {
            (s1, s0, v1.x, v0.x)
        };
        let mut e = Edge {
            s0,
            ds,
            d0,
            dd: d1 - d0,
            s0_dot: v0.x,
            ds_dot,
            d0_dot: -p.b_sign * v0.y,
            dd_dot: -p.b_sign * (v1.y - v0.y),
            j,
            j_dot: -j * ds_dot / ds,
            s_lo,
            s_hi,
            s_lo_dot,
            s_hi_dot,
            cuts: [(0.0, 0.0, 0, 0); MAX_ZONES],
            n_cuts: 0,
            zones: [(0.0, 0); MAX_ZONES],
            n_zones: 0,
        };
        // A's zone ends and material boundaries, in B-face order.
        let rising = ds > 0.0;
        let nz = p.a_zone_ends.len().min(MAX_ZONES);
        for q in 0..nz {
            // Zones run along lambda; ascending s is ascending lambda when rising.
            let z = if rising { q } else { nz - 1 - q };
            let upper = if rising {
                p.a_zone_ends[z]
            } else if z == 0 {
                0.0
            } else {
                p.a_zone_ends[z - 1]
            };
            e.zones[q] = (s0 + upper * ds, z);
        }
        e.zones[nz - 1].0 = f64::INFINITY;
        e.n_zones = nz;
        let nb = p.a_bounds.len().min(MAX_ZONES);
        for q in 0..nb {
            let bd = p.a_bounds[if rising { q } else { nb - 1 - q }];
            let (low, high) = if rising {
                (bd.before, bd.after)
            } else {
                (bd.after, bd.before)
            };
            e.cuts[q] = (s0 + bd.lambda * ds, v0.x + bd.lambda * ds_dot, low, high);
        }
        e.n_cuts = nb;
        Some(e)
    }

    /// The B stations whose width overlaps A's front: `[k0, k1)`.
    #[inline]
    pub fn range(&self, b: &FaceProfile) -> (usize, usize) {
        let h = b.h_m;
        let k0 = ((b.start_m - self.s_hi) / h).floor().max(0.0);
        let k1 = ((b.start_m - self.s_lo) / h).ceil().min(b.len() as f64);
        if k1 <= k0 {
            (0, 0)
        } else {
            (k0 as usize, k1 as usize)
        }
    }

    /// The depth [m] A's front reaches past B's surface at B-face position `s`.
    #[inline]
    pub fn depth(&self, s: f64) -> f64 {
        self.d0 + (s - self.s0) / self.ds * self.dd
    }

    /// The rate of that depth [m/s] at a point moving along B's face at `s_dot`.
    #[inline]
    pub fn depth_rate(&self, s: f64, s_dot: f64) -> f64 {
        let lambda = (s - self.s0) / self.ds;
        let lambda_dot = (s_dot - self.s0_dot - lambda * self.ds_dot) / self.ds;
        self.d0_dot + lambda_dot * self.dd + lambda * self.dd_dot
    }

    /// A's zone at B-face position `s`.
    #[inline]
    fn zone_at(&self, s: f64) -> usize {
        self.zones[..self.n_zones]
            .iter()
            .find(|z| s <= z.0)
            .map_or(self.zones[self.n_zones - 1].1, |z| z.1)
    }
}

/// A's material at a point of its front between stations `i0` and `i1`
/// (weight `t` of the second): the two stations' laws interpolated
/// linearly, each with its own memory, a station still loading (its
/// material's crush grew over the last step) on its envelope. A station's
/// crush between stations is read between their values: without the
/// loading flag, a point between two loading stations would find itself
/// below the larger neighbour's committed peak, on its steep unloading
/// branch. Only A's zone `zone` counts: a station that straddles a
/// boundary between materials carries its other zone for the other column.
struct AMaterial<'a> {
    face: &'a FaceProfile,
    i0: usize,
    i1: usize,
    t: f64,
    /// The component of each station's law that is the zone.
    q0: usize,
    q1: usize,
    /// The two stations' laws of the zone and their memories.
    law0: (&'a PerWidth, &'a Memory),
    law1: (&'a PerWidth, &'a Memory),
    /// Whether one evaluation serves both (t = 0, or the same memory).
    one: bool,
    /// The crush at and below which the point carries no force [m].
    c_r: f64,
}

impl<'a> AMaterial<'a> {
    #[inline]
    fn new(face: &'a FaceProfile, pk: &'a MemoryView, lambda: f64, zone: usize) -> Self {
        let n = face.len();
        let x = (lambda * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        // x >= 0: truncation is the floor.
        let mut i0 = (x as usize).min(n - 1);
        let mut i1 = (i0 + 1).min(n - 1);
        let mut t = if i1 == i0 { 0.0 } else { x - i0 as f64 };
        let (mut q0, mut q1) = (face.component(i0, zone), face.component(i1, zone));
        // A station without the zone does not count.
        match (q0, q1) {
            (None, _) => (i0, q0, t) = (i1, q1, 0.0),
            (_, None) => (i1, q1, t) = (i0, q0, 0.0),
            _ => {}
        }
        let (q0, q1) = (q0.unwrap_or(0), q1.unwrap_or(0));
        let memory = |i: usize| -> &'a StationMemory {
            if pk.envelope_only || pk.loading_a[i] {
                &VIRGIN
            } else {
                &pk.a[i]
            }
        };
        let (m0, m1) = (memory(i0), memory(i1));
        let one = t == 0.0 || m0.comps[q0] == m1.comps[q1];
        let c_r = if t == 0.0 {
            m0.comps[q0].p_r
        } else {
            m0.comps[q0].p_r.min(m1.comps[q1].p_r)
        };
        AMaterial {
            face,
            i0,
            i1,
            t,
            q0,
            q1,
            law0: face.component_law(i0, q0, m0),
            law1: face.component_law(i1, q1, m1),
            one,
            c_r,
        }
    }

    /// Force per unit width [N/m] and slope at crush `c` [m].
    #[inline]
    fn law(&self, c: f64) -> (f64, f64) {
        let (f0, s0) = self.law0.0.force_slope(c, self.law0.1);
        if self.one {
            return (f0, s0);
        }
        let (f1, s1) = self.law1.0.force_slope(c, self.law1.1);
        let t = self.t;
        ((1.0 - t) * f0 + t * f1, (1.0 - t) * s0 + t * s1)
    }

    /// How the force at crush `c` changes along A's face per station
    /// spacing [N/m]: the second station's force less the first's.
    #[inline]
    fn slope_along(&self, c: f64) -> f64 {
        if self.one {
            return 0.0;
        }
        self.law1.0.force_slope(c, self.law1.1).0 - self.law0.0.force_slope(c, self.law0.1).0
    }

    /// The zone of A this point belongs to (for the zones' forces and energies).
    fn zone(&self) -> usize {
        let (i, q) = if self.t > 0.5 {
            (self.i1, self.q1)
        } else {
            (self.i0, self.q0)
        };
        self.face.stations[i].zones[q]
    }
}

/// One column of a B station against one material of A's front.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Column {
    /// Its ends along B's face (footprint frame u) [m] and their rates [m/s].
    pub lo: f64,
    pub hi: f64,
    pub lo_dot: f64,
    pub hi_dot: f64,
    /// The permanent set of its B station [m].
    pub rest_b: f64,
    /// Crush of B and of A there [m], B's crush rate [m/s].
    pub c_b: f64,
    pub c_a: f64,
    pub rate_b: f64,
    /// Spring and total normal force \[N\] (over the column's width).
    pub f_s: f64,
    pub f_n: f64,
    /// Where it acts, B's frame [m], and the relative velocity there [m/s].
    pub point: Vec2,
    pub v_close: f64,
    pub v_t: f64,
    /// A's zone facing it.
    pub a_zone: usize,
    /// The depth [m], its rate [m/s] and how B's crush grows with it, `dc_B/dd` [-].
    pub d: f64,
    pub d_dot: f64,
    pub share_b: f64,
    /// A's share `c_A / d` [-].
    pub frac: f64,
}

impl Column {
    /// Its width along B's face [m].
    #[inline]
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// The rate of its width [m/s].
    #[inline]
    pub fn width_dot(&self) -> f64 {
        self.hi_dot - self.lo_dot
    }

    /// B's crush beyond its station's permanent set, integrated over the
    /// part of the column inside `[a, b]` (fixed on B's face) [m^2], and
    /// the rate of that integral [m^2/s]: the column's crush times the
    /// overlap, whose ends move with the column's where they are its own.
    /// Over a whole station, its columns add up to its crush over its
    /// width; over part of it, they place its crush where it lies (a step
    /// in B's crush, where a boundary between A's materials crosses the
    /// station, on its side of the part), where the station's average
    /// would spread it over the station.
    #[inline]
    pub fn excess_over(&self, a: f64, b: f64) -> (f64, f64) {
        let (hi, hi_dot) = if self.hi < b {
            (self.hi, self.hi_dot)
        } else {
            (b, 0.0)
        };
        let (lo, lo_dot) = if self.lo > a {
            (self.lo, self.lo_dot)
        } else {
            (a, 0.0)
        };
        if hi <= lo {
            return (0.0, 0.0);
        }
        let (len, ex) = (hi - lo, self.c_b - self.rest_b);
        (ex * len, self.rate_b * len + ex * (hi_dot - lo_dot))
    }
}

/// A first guess for a station's split: B's crush `c_b` [m] where the
/// depth was `d` [m], growing with it at `share_b` [-] (a neighbour's).
#[derive(Clone, Copy, Debug)]
pub(super) struct Guess {
    d: f64,
    c_b: f64,
    share_b: f64,
}

impl Guess {
    fn of(c: &Column) -> Self {
        Guess {
            d: c.d,
            c_b: c.c_b,
            share_b: c.share_b,
        }
    }
}

/// A B station as a sweep finds it (its columns handed to the sweep's
/// visitor one by one).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Solved {
    /// The station's crush [m] (averaged over its width, the part A does
    /// not reach at its permanent set) and its rate [m/s].
    pub c_b: f64,
    pub rate_b: f64,
    /// A's crush facing the station [m] (averaged over the columns), its
    /// rate at this point of B's face [m/s] and A's share.
    pub c_a: f64,
    pub rate_a: f64,
    pub frac: f64,
    /// What its memory records [m]: wholly under A, the smallest of its
    /// columns' crushes (each column stays on its loading curve, the commit
    /// changes no force); partly under A, the crush of its most deeply
    /// pressed point (not the station's average with the part A does not
    /// reach, which would leave the material under A's corner below its
    /// peak, to be given back elastically as the cars part).
    pub c_peak: f64,
    /// Its rate [m/s].
    pub rate_peak: f64,
    /// The normal force on the station \[N\].
    pub normal: f64,
    /// The next station's first guess.
    pub guess: Option<Guess>,
}

/// A span of a B station facing one material of A.
#[derive(Clone, Copy, Debug, Default)]
struct Span {
    /// Its ends along B's face (footprint frame u) [m] and their rates [m/s].
    lo: f64,
    hi: f64,
    lo_dot: f64,
    hi_dot: f64,
    /// A's zone facing it.
    zone: usize,
}

/// The pieces of B station `k` facing A's front, cut at A's material
/// boundaries.
#[inline]
fn spans(p: &Profile, edge: &Edge, k: usize, out: &mut [Span; 3]) -> usize {
    let b = &p.b;
    let h = b.h_m;
    let (hi_k, lo_k) = (b.start_m - k as f64 * h, b.start_m - (k + 1) as f64 * h);
    let (lo, lo_dot) = if edge.s_lo > lo_k {
        (edge.s_lo, edge.s_lo_dot)
    } else {
        (lo_k, 0.0)
    };
    let (hi, hi_dot) = if edge.s_hi < hi_k {
        (edge.s_hi, edge.s_hi_dot)
    } else {
        (hi_k, 0.0)
    };
    if hi <= lo {
        return 0;
    }
    let (mut n, mut from, mut from_dot) = (0, lo, lo_dot);
    // The cuts ascend along B's face: past `hi`, none is left to cut at.
    for &(s, s_dot, low, _) in &edge.cuts[..edge.n_cuts] {
        if s >= hi || n == 2 {
            break;
        }
        if s > lo {
            out[n] = Span {
                lo: from,
                hi: s,
                lo_dot: from_dot,
                hi_dot: s_dot,
                zone: low,
            };
            n += 1;
            (from, from_dot) = (s, s_dot);
        }
    }
    out[n] = Span {
        lo: from,
        hi,
        lo_dot: from_dot,
        hi_dot,
        zone: edge.zone_at(0.5 * (from + hi)),
    };
    n + 1
}

/// What a column's split reads of A's material at its point: the general
/// [`AMaterial`] (any law, any station) or the fast kernel's [`FastA`]
/// (two stations inside one zone of the paper's law), which give the same
/// bits where both apply.
trait Material {
    /// Force per unit width [N/m] and slope at crush `c` [m].
    fn law(&self, c: f64) -> (f64, f64);
    /// How the force at crush `c` changes along A's face per station
    /// spacing [N/m].
    fn slope_along(&self, c: f64) -> f64;
    /// Whether one law serves the point (then it does not change along A's face).
    fn one(&self) -> bool;
    /// The crush at and below which the point carries no force [m].
    fn c_r(&self) -> f64;
    /// The two A stations the point lies between, and the second's weight.
    fn between(&self) -> (usize, usize, f64);
    /// The viscous coefficient per width at the point [N s/m^2].
    #[inline]
    fn damping(&self, a: &FaceProfile) -> f64 {
        let (i0, i1, t) = self.between();
        (1.0 - t) * a.stations[i0].damping + t * a.stations[i1].damping
    }
    /// The zone of A the point belongs to.
    fn zone(&self, a: &FaceProfile) -> usize;
}

impl Material for AMaterial<'_> {
    #[inline]
    fn law(&self, c: f64) -> (f64, f64) {
        AMaterial::law(self, c)
    }

    #[inline]
    fn slope_along(&self, c: f64) -> f64 {
        AMaterial::slope_along(self, c)
    }

    #[inline]
    fn one(&self) -> bool {
        self.one
    }

    #[inline]
    fn c_r(&self) -> f64 {
        self.c_r
    }

    #[inline]
    fn between(&self) -> (usize, usize, f64) {
        (self.i0, self.i1, self.t)
    }

    #[inline]
    fn zone(&self, _a: &FaceProfile) -> usize {
        AMaterial::zone(self)
    }
}

/// A's material at a point between two of its stations that lie inside
/// one zone of the paper's law: the zone's cubic and the two stations'
/// memories, read without dispatch ([`broadside_zones::cubic_force_slope`]),
/// to the bits of [`AMaterial`].
struct FastA {
    cubic: [f64; 3],
    m0: Memory,
    m1: Memory,
    t: f64,
    i0: usize,
    i1: usize,
    one: bool,
    c_r: f64,
    zone: usize,
}

impl FastA {
    /// The point at `lambda` along A's front in A's zone `zone`, or None
    /// where a station beside it is not inside that zone alone (then
    /// [`AMaterial`] reads it).
    #[inline]
    fn new(face: &FaceProfile, pk: &MemoryView, lambda: f64, zone: usize) -> Option<Self> {
        let n = face.len();
        let x = (lambda * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        // x >= 0: truncation is the floor.
        let i0 = (x as usize).min(n - 1);
        let i1 = (i0 + 1).min(n - 1);
        let t = if i1 == i0 { 0.0 } else { x - i0 as f64 };
        let (z0, cubic) = face.single[i0]?;
        let (z1, _) = face.single[i1]?;
        if z0 != zone || z1 != zone {
            return None;
        }
        let memory = |i: usize| {
            if pk.envelope_only || pk.loading_a[i] {
                Memory::default()
            } else {
                pk.a[i].comps[0]
            }
        };
        let (m0, m1) = (memory(i0), memory(i1));
        let c_r = if t == 0.0 { m0.p_r } else { m0.p_r.min(m1.p_r) };
        Some(FastA {
            cubic,
            m0,
            m1,
            t,
            i0,
            i1,
            one: t == 0.0 || m0 == m1,
            c_r,
            zone,
        })
    }
}

impl Material for FastA {
    #[inline]
    fn law(&self, c: f64) -> (f64, f64) {
        let (f0, s0) = cubic_force_slope(&self.cubic, c, &self.m0);
        if self.one {
            return (f0, s0);
        }
        let (f1, s1) = cubic_force_slope(&self.cubic, c, &self.m1);
        let t = self.t;
        ((1.0 - t) * f0 + t * f1, (1.0 - t) * s0 + t * s1)
    }

    #[inline]
    fn slope_along(&self, c: f64) -> f64 {
        if self.one {
            return 0.0;
        }
        cubic_force_slope(&self.cubic, c, &self.m1).0
            - cubic_force_slope(&self.cubic, c, &self.m0).0
    }

    #[inline]
    fn one(&self) -> bool {
        self.one
    }

    #[inline]
    fn c_r(&self) -> f64 {
        self.c_r
    }

    #[inline]
    fn between(&self) -> (usize, usize, f64) {
        (self.i0, self.i1, self.t)
    }

    #[inline]
    fn zone(&self, _a: &FaceProfile) -> usize {
        self.zone
    }
}

/// B station `k` as a column's split reads it: its permanent set [m], its
/// viscous coefficient per width [N s/m^2] and its law `(force, slope)`
/// per width at a crush.
struct BSide<L> {
    k: usize,
    rest: f64,
    damping: f64,
    law: L,
}

/// The columns of a B station added up as they are solved.
struct Columns {
    /// How many carried load.
    loaded: usize,
    /// The columns' crush beyond the station's permanent set over their
    /// widths [m^2], their widths [m], A's crush, its rate and share over
    /// their widths.
    sum: f64,
    width: f64,
    c_a: f64,
    rate_a: f64,
    frac: f64,
    /// The station's crush rate times its spacing [m^2/s] and its normal force \[N\].
    rate_b: f64,
    normal: f64,
    /// The shallowest column's crush [m] and rate [m/s].
    low_c: f64,
    low_rate: f64,
}

impl Columns {
    #[inline]
    fn new() -> Self {
        Columns {
            loaded: 0,
            sum: 0.0,
            width: 0.0,
            c_a: 0.0,
            rate_a: 0.0,
            frac: 0.0,
            rate_b: 0.0,
            normal: 0.0,
            low_c: f64::INFINITY,
            low_rate: 0.0,
        }
    }

    #[inline]
    fn add(&mut self, c: &Column, c_r: f64) {
        let w = c.width();
        self.loaded += 1;
        self.sum += w * (c.c_b - c_r);
        self.rate_b += w * c.rate_b + c.width_dot() * (c.c_b - c_r);
        self.width += w;
        self.c_a += w * c.c_a;
        self.rate_a += w * (c.d_dot - c.rate_b);
        self.frac += w * c.frac;
        self.normal += c.f_n;
        if c.c_b < self.low_c {
            (self.low_c, self.low_rate) = (c.c_b, c.rate_b);
        }
    }

    /// The station of spacing `h` [m] and permanent set `c_r` [m] (None
    /// when no column carried load), its memory following its shallowest
    /// column.
    #[inline]
    fn station(&self, h: f64, c_r: f64, guess: Option<Guess>) -> Option<Solved> {
        if self.loaded == 0 {
            return None;
        }
        // The station's crush: the columns over their widths, the rest at the
        // permanent set; its rate follows the columns' widths as well.
        Some(Solved {
            c_b: c_r + self.sum / h,
            rate_b: self.rate_b / h,
            c_a: self.c_a / self.width,
            rate_a: self.rate_a / self.width,
            frac: self.frac / self.width,
            c_peak: self.low_c,
            rate_peak: self.low_rate,
            normal: self.normal,
            guess,
        })
    }
}

/// Solves B station `k` against A's front, handing each loaded column to
/// `column_out`: None when it carries no load. `guess`: the neighbour just
/// solved, if any (else the memory's hint). Any station: the fast kernel
/// ([`fast_station`]) solves most of them, and this the rest.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn station(
    p: &Profile,
    edge: &Edge,
    pk: &MemoryView,
    hints: &[f64],
    rel: &Relative,
    k: usize,
    mut guess: Option<Guess>,
    column_out: &mut impl FnMut(&Column),
) -> Option<Solved> {
    let mut pieces = [Span::default(); 3];
    let n = spans(p, edge, k, &mut pieces);
    let h = p.b.h_m;
    let c_r = pk.b_rest(&p.b, k);
    let mut cols = Columns::new();
    for &span in &pieces[..n] {
        let Some(c) = column(p, edge, pk, hints, rel, k, span, guess) else {
            continue;
        };
        guess = Some(Guess::of(&c));
        column_out(&c);
        cols.add(&c, c_r);
    }
    let mut out = cols.station(h, c_r, guess)?;
    if cols.width < h * (1.0 - 1e-9) {
        // Partly under A (a corner of A's front, or the edge of the contact
        // patch): the crush at its most deeply pressed point, which sweeps
        // the station as the patch's edge moves across it.
        let (mut s_max, mut s_dot, mut d_max, mut z) = (f64::NAN, 0.0, f64::MIN, 0);
        for &Span {
            lo,
            hi,
            lo_dot,
            hi_dot,
            zone,
        } in &pieces[..n]
        {
            for (s, s_d) in [(lo, lo_dot), (hi, hi_dot)] {
                let d = edge.depth(s);
                if d > d_max {
                    (s_max, s_dot, d_max, z) = (s, s_d, d, zone);
                }
            }
        }
        let lambda = (s_max - edge.s0) / edge.ds;
        let mat = AMaterial::new(&p.a, pk, lambda, z);
        if let Some(pt) = point(p, edge, &b_side(p, pk, k), hints, s_max, s_dot, &mat, guess) {
            (out.c_peak, out.rate_peak) = (pt.c_b, pt.rate_b);
        }
    }
    Some(out)
}

/// B station `k` with its general law.
#[inline]
fn b_side<'a>(
    p: &'a Profile,
    pk: &'a MemoryView,
    k: usize,
) -> BSide<impl Fn(f64) -> (f64, f64) + 'a> {
    let mb = pk.b_memory(k);
    BSide {
        k,
        rest: mb.c_r,
        damping: p.b.stations[k].damping,
        law: p.b.law(k, mb),
    }
}

/// The fast kernel: B station `k` when A's front covers all of it, no
/// boundary between A's materials crosses it, it lies inside one zone of
/// the paper's law, and so do the two A stations its centre faces; None
/// (for [`station`]) otherwise. One column, the laws read without
/// dispatch; what it finds is what [`station`] finds, to the bit.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn fast_station(
    p: &Profile,
    edge: &Edge,
    pk: &MemoryView,
    hints: &[f64],
    rel: &Relative,
    k: usize,
    guess: Option<Guess>,
    column_out: &mut impl FnMut(&Column),
) -> Option<Option<Solved>> {
    let b = &p.b;
    let (_, cubic_b) = b.single[k]?;
    let h = b.h_m;
    let (hi, lo) = (b.start_m - k as f64 * h, b.start_m - (k + 1) as f64 * h);
    if p.rigid_b || edge.s_lo > lo || edge.s_hi < hi || hi - lo < h * (1.0 - 1e-9) {
        return None;
    }
    // The cuts ascend along B's face.
    for &(s, ..) in &edge.cuts[..edge.n_cuts] {
        if s >= hi {
            break;
        }
        if s > lo {
            return None;
        }
    }
    let mb = pk.b_memory(k);
    let rest_b = mb.c_r;
    let (d_lo, d_hi) = (edge.depth(lo), edge.depth(hi));
    if d_lo.max(d_hi) <= rest_b {
        return Some(None);
    }
    let zone = edge.zone_at(0.5 * (lo + hi));
    let mat = FastA::new(&p.a, pk, (0.5 * (lo + hi) - edge.s0) / edge.ds, zone)?;
    let rest = mat.c_r + rest_b;
    if d_lo.max(d_hi) <= rest {
        return Some(None);
    }
    if d_lo.min(d_hi) < rest {
        // The contact patch ends inside the station.
        return None;
    }
    let mc = mb.comps[0];
    let side = BSide {
        k,
        rest: rest_b,
        damping: b.stations[k].damping,
        law: |c| cubic_force_slope(&cubic_b, c, &mc),
    };
    let Some(c) = finish_column(p, edge, rel, (lo, hi, 0.0, 0.0), &mat, &side, hints, guess) else {
        return Some(None);
    };
    column_out(&c);
    let mut cols = Columns::new();
    cols.add(&c, rest_b);
    Some(cols.station(h, rest_b, Some(Guess::of(&c))))
}

/// One column (a [`Span`]) of B station `k` against
/// A's zone: None when it carries no load.
#[allow(clippy::too_many_arguments)]
#[inline]
fn column(
    p: &Profile,
    edge: &Edge,
    pk: &MemoryView,
    hints: &[f64],
    rel: &Relative,
    k: usize,
    Span {
        lo,
        hi,
        lo_dot,
        hi_dot,
        zone,
    }: Span,
    guess: Option<Guess>,
) -> Option<Column> {
    let a = &p.a;
    let side = b_side(p, pk, k);
    let rest_b = side.rest;
    // The depth at the span's ends: A's front is straight, so it is linear
    // in between, and the column is the part deeper than the two faces'
    // permanent sets there (read at the span's middle): where the contact
    // patch ends inside a station (a corner of A, or where A's front lifts
    // off as the cars part), the column ends with it.
    let (d_lo, d_hi) = (edge.depth(lo), edge.depth(hi));
    if d_lo.max(d_hi) <= rest_b {
        return None;
    }
    let lambda = (0.5 * (lo + hi) - edge.s0) / edge.ds;
    let mut mat = AMaterial::new(a, pk, lambda, zone);
    let rest = mat.c_r + rest_b;
    if d_lo.max(d_hi) <= rest {
        return None;
    }
    let (mut lo, mut hi, mut lo_dot, mut hi_dot) = (lo, hi, lo_dot, hi_dot);
    if d_lo.min(d_hi) < rest {
        // Where the depth equals the rests, and how fast that point moves
        // along B's face (the depth there changing at the surface's rate).
        let slope = (d_hi - d_lo) / (hi - lo);
        let s_cut = lo + (rest - d_lo) / slope;
        let cut_dot = -edge.depth_rate(s_cut, 0.0) / slope;
        if d_lo < rest {
            (lo, lo_dot) = (s_cut, cut_dot);
        } else {
            (hi, hi_dot) = (s_cut, cut_dot);
        }
        mat = AMaterial::new(a, pk, (0.5 * (lo + hi) - edge.s0) / edge.ds, zone);
    }
    finish_column(
        p,
        edge,
        rel,
        (lo, hi, lo_dot, hi_dot),
        &mat,
        &side,
        hints,
        guess,
    )
}

/// The column `(lo, hi, lo rate, hi rate)` of B station `side` against A's
/// material `mat`: the split at its middle, and the force there.
#[allow(clippy::too_many_arguments)]
#[inline]
fn finish_column(
    p: &Profile,
    edge: &Edge,
    rel: &Relative,
    (lo, hi, lo_dot, hi_dot): (f64, f64, f64, f64),
    mat: &impl Material,
    side: &BSide<impl Fn(f64) -> (f64, f64)>,
    hints: &[f64],
    guess: Option<Guess>,
) -> Option<Column> {
    let s = 0.5 * (lo + hi);
    let at = point(p, edge, side, hints, s, 0.5 * (lo_dot + hi_dot), mat, guess)?;
    // The force acts on B's crushed surface, along B's outward normal.
    let pt = Vec2::new(s - p.b_cog_u, p.b_v - p.b_sign * at.c_b);
    let v_rel = rel.field.at(pt);
    let v_close = -p.b_sign * v_rel.y;
    let width = hi - lo;
    let f_n = Zone::normal_force(at.force, at.damping, v_close) * width;
    Some(Column {
        lo,
        hi,
        lo_dot,
        hi_dot,
        rest_b: side.rest,
        c_b: at.c_b,
        c_a: at.c_a,
        rate_b: at.rate_b,
        f_s: at.force * width,
        f_n,
        point: pt,
        v_close,
        v_t: v_rel.x,
        a_zone: mat.zone(&p.a),
        d: at.d,
        d_dot: at.d_dot,
        share_b: at.share_b,
        frac: at.c_a / at.d,
    })
}

/// The split at one point of B station `k`.
struct Point {
    d: f64,
    d_dot: f64,
    c_a: f64,
    c_b: f64,
    rate_b: f64,
    share_b: f64,
    /// Force per unit width [N/m] and the viscous coefficient per width [N s/m^2].
    force: f64,
    damping: f64,
}

/// The split at B-face position `s` (moving at `s_dot` along B's face) of
/// B station `side` against A's material `mat` there: None where it
/// carries no load.
#[allow(clippy::too_many_arguments)]
#[inline]
fn point(
    p: &Profile,
    edge: &Edge,
    side: &BSide<impl Fn(f64) -> (f64, f64)>,
    hints: &[f64],
    s: f64,
    s_dot: f64,
    mat: &impl Material,
    guess: Option<Guess>,
) -> Option<Point> {
    let a = &p.a;
    let rest_b = side.rest;
    let lambda = (s - edge.s0) / edge.ds;
    let d = edge.d0 + lambda * edge.dd;
    let c_r_a = mat.c_r();
    if d <= c_r_a + rest_b {
        return None;
    }
    let j = edge.j;
    let hint = match guess {
        Some(g) => {
            let c_b = g.c_b + g.share_b * (d - g.d);
            (d - c_b) / d
        }
        None => hints[side.k],
    };
    let split = if p.rigid_b {
        // A rigid face (a barrier): A's crush is the whole depth.
        let (f, s) = mat.law(d);
        Split {
            force: j * f,
            p_a: d,
            p_b: 0.0,
            slope_a: j * s,
            slope_b: f64::MAX,
        }
    } else {
        series_solve(
            |c| {
                let (f, s) = mat.law(c);
                (j * f, j * s)
            },
            c_r_a,
            &side.law,
            rest_b,
            d,
            hint,
        )
    };
    if split.force <= 0.0 {
        return None;
    }
    let (c_a, c_b) = (split.p_a, split.p_b);
    // B's crush rate: the derivative of the split's solution, with the
    // depth, A's material (sliding along A's face) and J changing, at the
    // point (which moves along B's face at s_dot).
    let lambda_dot = (s_dot - edge.s0_dot - lambda * edge.ds_dot) / edge.ds;
    let d_dot = edge.depth_rate(s, s_dot);
    let slide = if mat.one() {
        0.0
    } else {
        j * mat.slope_along(c_a) * a.len() as f64 * lambda_dot
    };
    let stiff = split.slope_a + split.slope_b;
    let (share_b, rate_b) = if p.rigid_b {
        (0.0, 0.0)
    } else if stiff > 0.0 {
        (
            split.slope_a / stiff,
            (edge.j_dot * split.force / j + split.slope_a * d_dot + slide) / stiff,
        )
    } else {
        (0.5, 0.5 * d_dot)
    };
    let damping = {
        let (ca, cb) = (mat.damping(a), side.damping);
        if p.rigid_b {
            ca
        } else if ca > 0.0 && cb > 0.0 {
            ca * cb / (ca + cb)
        } else {
            0.0
        }
    };
    Some(Point {
        d,
        d_dot,
        c_a,
        c_b,
        rate_b,
        share_b,
        force: split.force,
        damping,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Contact;
    use crate::rhs::Derived;
    use crate::spec::ContactModelKind;
    use crate::tests::{Laws, paper, pushed_in, virgin, zoned};

    /// Every B station the fast kernel solves, solved by both kernels at
    /// the states of `m` pushed in (virgin, on the unloading branch, and on
    /// the envelope only), each with its neighbour's guess: the stations
    /// and their columns agree to the bit. Returns how many stations the
    /// fast kernel solved and how many it left to the general one.
    fn compare_on(m: &crate::model::Model, turned: bool) -> (usize, usize) {
        let Contact::Profile(p) = &m.contact else {
            panic!("a crush-profile model")
        };
        let (mut fast, mut general) = (0, 0);
        let mut d = Derived::new(m);
        let mut dy = vec![0.0; crate::state::state_len(m)];
        let (f, _, mut s) = virgin(m, &**p);
        for y in pushed_in(m, turned) {
            let (_, virgin, _) = virgin(m, &**p);
            f.eval(&y, &virgin, false, &mut d, &mut s, &mut dy);
            let beyond = p.committed_beyond(&f.sc, &s, &virgin);
            let envelope = super::super::ProfileMemory::new(p, true);
            for mem in [&virgin, &beyond, &envelope] {
                let pk = MemoryView::of(mem);
                let rel = Relative::at(&y);
                let Some(edge) = Edge::new(p, &rel) else {
                    continue;
                };
                let (k0, k1) = edge.range(&p.b);
                let mut guess = None;
                for k in k0..k1 {
                    let (mut cf, mut cg) = (Vec::new(), Vec::new());
                    let g = station(p, &edge, &pk, &mem.hints, &rel, k, guess, &mut |c| {
                        cg.push(*c)
                    });
                    let f = fast_station(p, &edge, &pk, &mem.hints, &rel, k, guess, &mut |c| {
                        cf.push(*c)
                    });
                    guess = g.and_then(|g| g.guess);
                    let Some(f) = f else {
                        general += 1;
                        continue;
                    };
                    fast += 1;
                    // Debug prints an f64 so that it reads back to the same bits.
                    assert_eq!(format!("{f:?}"), format!("{g:?}"), "station {k}");
                    assert_eq!(
                        format!("{cf:?}"),
                        format!("{cg:?}"),
                        "station {k}'s columns"
                    );
                }
            }
        }
        (fast, general)
    }

    #[test]
    fn the_fast_kernel_agrees_with_the_general_one_where_both_solve() {
        for turned in [false, true] {
            let m = zoned(ContactModelKind::Profile, paper, turned);
            let (fast, general) = compare_on(&m, turned);
            // Both kernels have work: A's zone boundaries and the contact
            // patch's edges go to the general one.
            assert!(
                fast > 100 && general > 10,
                "turned {turned}: {fast} fast, {general} general"
            );
        }
    }

    #[test]
    fn the_fast_kernel_agrees_with_the_oracle_over_a_run() {
        let m = zoned(ContactModelKind::Profile, paper, true);
        let mm = crate::contact::profile::oracle::check::compare_kernels(&m, 1).unwrap();
        assert!(mm.states > 10 && mm.loaded_stations > 100, "{mm:?}");
        assert!(mm.worst <= 1e-12, "{mm:?}");
    }
}
