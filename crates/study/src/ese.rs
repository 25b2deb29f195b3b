//! Space-filling Latin hypercubes: the enhanced stochastic evolutionary (ESE)
//! algorithm of Jin, Chen & Sudjianto (2005) with `O(n)` updates per trial
//! swap. The criterion is documented on [`space_filling_lhs`].

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::design::fill_lhs;
use crate::quality::{cd_pair_factor, cd_point_factor, cd2_from_sums};
use crate::rng::Rng;
use crate::{Design, StudyError};

/// Largest number of points [`space_filling_lhs`] accepts: each chain keeps
/// two `n x n` tables of `f64` (16 n^2 bytes, 256 MB at this size).
pub const MAX_OPTIMISED_POINTS: usize = 4000;

/// Settings of the ESE optimiser ([`space_filling_lhs`]). The defaults reach,
/// for 1,000 points in 15 dimensions, a larger minimum distance and a smaller
/// discrepancy than scipy's `random-cd` and egobox's ESE hypercubes, in a few
/// seconds on two cores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EseOptions {
    /// Independent chains, each from its own random hypercube; the best is
    /// kept (ties go to the lower chain index). They run in parallel, but the
    /// result depends only on the seed and this number, never on the number
    /// of threads. Memory grows with the chains that run at once.
    pub restarts: usize,
    /// Outer iterations per chain (each adapts the acceptance threshold once).
    pub outer_iterations: usize,
    /// Inner iterations per outer iteration (`M`); `None` for Jin et al.'s
    /// `min(2 n_e d / J, 100)` with `n_e = n (n - 1) / 2`.
    pub inner_iterations: Option<usize>,
    /// Trial swaps per inner iteration, the best of which is the move (`J`);
    /// `None` for Jin et al.'s `min(n_e / 5, 50)`, at least 1.
    pub candidates: Option<usize>,
    /// Exponent `p` of the `phi_p` maximin criterion (positive; larger is
    /// closer to plain maximin).
    pub p: u32,
    /// Weight `w` of the log-discrepancy term (0 for pure `phi_p` maximin).
    pub discrepancy_weight: f64,
}

impl Default for EseOptions {
    fn default() -> Self {
        Self {
            restarts: 1,
            outer_iterations: 50,
            inner_iterations: None,
            candidates: None,
            p: 50,
            discrepancy_weight: 1.0,
        }
    }
}

impl EseOptions {
    fn validate(&self) -> Result<(), StudyError> {
        let bad = |name, value: String, expected| {
            Err(StudyError::InvalidOption {
                name,
                value,
                expected,
            })
        };
        if self.restarts == 0 {
            return bad("restarts", "0".into(), "at least 1");
        }
        if self.p == 0 {
            return bad("p", "0".into(), "a positive exponent");
        }
        if self.p > 400 {
            return bad("p", self.p.to_string(), "at most 400 (f64 range)");
        }
        if !(self.discrepancy_weight.is_finite() && self.discrepancy_weight >= 0.0) {
            return bad(
                "discrepancy_weight",
                self.discrepancy_weight.to_string(),
                "a finite weight >= 0",
            );
        }
        if self.inner_iterations == Some(0) {
            return bad("inner_iterations", "0".into(), "at least 1");
        }
        if self.candidates == Some(0) {
            return bad("candidates", "0".into(), "at least 1");
        }
        Ok(())
    }
}

/// A space-filling Latin hypercube of `n` points in `[0, 1)^d`: a plain
/// [`latin_hypercube`](crate::latin_hypercube) optimised by the enhanced
/// stochastic evolutionary algorithm. Still exactly one point per stratum in
/// every column. The same `seed` and options always give the same design,
/// whatever the number of threads.
///
/// The criterion, minimised, is
///
/// ```text
/// C(X) = ln phi_p(X) + w ln CD(X),   phi_p = (sum_{i<j} d_ij^-p)^(1/p)
/// ```
///
/// with `d_ij` the Euclidean distance between points `i` and `j`, `CD` the
/// centred L2 discrepancy (the square root of [`Quality::cd2`]) and `w` the
/// [`EseOptions::discrepancy_weight`]. Large `p` makes `phi_p` a smooth
/// stand-in for `1 / min d_ij` (maximin). Maximin alone spreads the points
/// apart but not evenly (1,000 points in 15 dimensions, `w = 0`: minimum
/// distance 0.95 but squared discrepancy 0.013, worse than scipy's 0.0095);
/// the discrepancy term evens them out at a small cost in distance (`w = 1`:
/// 0.91 and 0.0080). Both terms are logarithms, so `C` does not depend on
/// the scale of either, and a change of `C` by 0.01 is a 1 % relative change.
///
/// A move swaps two entries of one column, so the Latin property is kept
/// exactly. The optimiser keeps `n x n` tables of squared distances and of
/// discrepancy kernel values; a swap changes two rows of each, so a trial
/// swap costs `O(n)` instead of the `O(n^2 d)` of re-evaluating the design.
///
/// The algorithm (Jin et al. 2005): each inner iteration draws `J` trial
/// swaps in the next column, takes the best, and accepts it if it worsens
/// `C` by less than a threshold `T` times a uniform random number; after
/// each block of `M` inner iterations `T` is lowered while the search
/// improves and raised (then lowered again) while it explores. Half of the
/// trial swaps move a point picked by a tournament on its share of the
/// maximin sum, which steers the search to the closest pairs. The trial
/// swaps of an inner iteration are evaluated in parallel for 256 points or
/// more.
///
/// Errors when `n` or `d` is zero, `n` exceeds [`MAX_OPTIMISED_POINTS`] or an
/// option is out of range. With fewer than 3 points there is nothing to
/// optimise and the plain hypercube is returned.
///
/// [`Quality::cd2`]: crate::Quality::cd2
pub fn space_filling_lhs(
    n: usize,
    d: usize,
    seed: u64,
    options: &EseOptions,
) -> Result<Design, StudyError> {
    options.validate()?;
    if n == 0 {
        return Err(StudyError::ZeroSamples);
    }
    if d == 0 {
        return Err(StudyError::ZeroDimensions);
    }
    if n > MAX_OPTIMISED_POINTS {
        return Err(StudyError::TooLargeToOptimise {
            n,
            max: MAX_OPTIMISED_POINTS,
            mib: (16u128 * (n as u128) * (n as u128) / (1 << 20)) as usize,
        });
    }
    if n < 3 {
        return crate::latin_hypercube(n, d, seed);
    }
    let results: Vec<(f64, Vec<f64>)> = (0..options.restarts)
        .into_par_iter()
        .map(|r| {
            let mut rng = Rng::stream(seed, r as u64);
            let start = fill_lhs(n, d, &mut rng);
            let mut chain = Chain::new(n, d, &start, options.p, options.discrepancy_weight);
            chain.run(options, &mut rng)
        })
        .collect();
    // First chain with the smallest criterion: ties go to the lower index.
    let mut best = 0;
    for (r, res) in results.iter().enumerate() {
        if res.0 < results[best].0 {
            best = r;
        }
    }
    let xc = &results[best].1;
    let mut x = vec![0.0; n * d];
    for k in 0..d {
        for i in 0..n {
            x[i * d + k] = xc[k * n + i];
        }
    }
    Ok(Design { n, d, x })
}

/// Designs of at least this many points evaluate their trial swaps in
/// parallel (below it a swap is too cheap to share out).
const PARALLEL_TRIALS_FROM: usize = 256;

/// A swap that removes a maximin term larger than this multiple of the
/// remaining sum triggers an exact recomputation of the sums (relative
/// error then stays below about `1e3 * f64::EPSILON`).
const CANCELLATION_LIMIT: f64 = 1e3;

/// Points drawn in the tournament of [`Chain::pick_first`].
const TOURNAMENT: usize = 8;

/// Outer iterations between rebuilds of the tables from the coordinates.
const REBUILD_EVERY: usize = 10;

/// `t^q` by squaring; unrolls when `q` is a constant.
#[inline(always)]
fn powu(mut t: f64, mut q: u32) -> f64 {
    let mut r = 1.0;
    while q > 0 {
        if q & 1 == 1 {
            r *= t;
        }
        t *= t;
        q >>= 1;
    }
    r
}

/// One optimisation chain with its incremental tables.
struct Chain {
    n: usize,
    d: usize,
    /// Coordinates, column-major: factor `k` of point `i` at `k * n + i`.
    xc: Vec<f64>,
    /// Squared distances, `n x n`, symmetric, zero diagonal.
    d2: Vec<f64>,
    /// Centred-L2 kernel `K(x_i, x_j)`, `n x n`, symmetric, diagonal included.
    kern: Vec<f64>,
    /// Single-point discrepancy terms `prod_k h(x_ik)`.
    h: Vec<f64>,
    /// Per-point share of the maximin sum: `sum_{j != i} (scale / d2_ij)^(p/2)`.
    row_phi: Vec<f64>,
    /// `sum_{i<j} (scale / d2_ij)^(p/2)`.
    phi_sum: f64,
    /// `sum_i h_i`.
    point_sum: f64,
    /// `sum_i sum_j K_ij`.
    pair_sum: f64,
    /// Squared distance the powers are taken relative to (keeps them near 1).
    scale: f64,
    p: u32,
    w: f64,
}

/// The inner loop of a trial swap of `a` (row `i1`) and `b` (row `i2`) in
/// one column, over a contiguous run of other points.
struct Span {
    scale: f64,
    p: u32,
    a: f64,
    b: f64,
}

/// Lanes of the hand-unrolled loop (independent accumulators let the
/// compiler use SIMD without reassociating a single sum).
const LANES: usize = 4;

impl Span {
    /// `t^(p/2)` for `t = scale / d2` (see [`Chain::pw`]).
    #[inline(always)]
    fn pw_inv<const Q: u32>(&self, t: f64) -> f64 {
        if Q > 0 {
            powu(t, Q)
        } else {
            let v = powu(t, self.p / 2);
            if self.p % 2 == 1 { v * t.sqrt() } else { v }
        }
    }

    /// One point `j`: (change of the maximin sum, change of the kernel sum
    /// over rows i1 and i2), given its coordinate `c`, its squared distances
    /// `o1`, `o2` and kernel values `k1`, `k2` to rows i1, i2.
    #[inline(always)]
    fn term<const Q: u32, const CD: bool>(
        &self,
        c: f64,
        o1: f64,
        o2: f64,
        k1: f64,
        k2: f64,
    ) -> (f64, f64) {
        let (a, b) = (self.a, self.b);
        // |x_i1 - x_j|^2 changes by (b-c)^2 - (a-c)^2 = (b-a)(a+b-2c).
        let t = (b - a) * (a + b - 2.0 * c);
        let s = self.scale;
        let phi = self.pw_inv::<Q>(s / (o1 + t)) + self.pw_inv::<Q>(s / (o2 - t))
            - self.pw_inv::<Q>(s / o1)
            - self.pw_inv::<Q>(s / o2);
        let k = if CD {
            let fa = cd_pair_factor(a, c);
            let fb = cd_pair_factor(b, c);
            let inv = 1.0 / (fa * fb);
            // Row i1 gets factor fb/fa, row i2 fa/fb.
            k1 * (fb * fb * inv - 1.0) + k2 * (fa * fa * inv - 1.0)
        } else {
            0.0
        };
        (phi, k)
    }

    #[inline(always)]
    fn sums<const Q: u32, const CD: bool>(
        &self,
        c: &[f64],
        o1: &[f64],
        o2: &[f64],
        k1: &[f64],
        k2: &[f64],
    ) -> (f64, f64) {
        let m = c.len();
        let (mut phi, mut k) = ([0.0; LANES], [0.0; LANES]);
        let full = m / LANES * LANES;
        for s in (0..full).step_by(LANES) {
            for l in 0..LANES {
                let j = s + l;
                let (p, q) = self.term::<Q, CD>(c[j], o1[j], o2[j], k1[j], k2[j]);
                phi[l] += p;
                k[l] += q;
            }
        }
        let (mut phi_sum, mut k_sum) = (phi.iter().sum::<f64>(), k.iter().sum::<f64>());
        for j in full..m {
            let (p, q) = self.term::<Q, CD>(c[j], o1[j], o2[j], k1[j], k2[j]);
            phi_sum += p;
            k_sum += q;
        }
        (phi_sum, k_sum)
    }
}

/// The change a trial swap would make.
#[derive(Clone, Copy)]
struct Delta {
    phi: f64,
    point: f64,
    pair: f64,
}

impl Chain {
    fn new(n: usize, d: usize, rows: &[f64], p: u32, w: f64) -> Self {
        let mut xc = vec![0.0; n * d];
        for i in 0..n {
            for k in 0..d {
                xc[k * n + i] = rows[i * d + k];
            }
        }
        let mut c = Self {
            n,
            d,
            xc,
            d2: vec![0.0; n * n],
            kern: vec![0.0; n * n],
            h: vec![0.0; n],
            row_phi: vec![0.0; n],
            phi_sum: 0.0,
            point_sum: 0.0,
            pair_sum: 0.0,
            scale: 1.0,
            p,
            w,
        };
        c.rebuild();
        c
    }

    /// `(scale / d2)^(p/2)`. `Q` is `p / 2` known at compile time (so the
    /// power unrolls into a few multiplications), or 0 for any `p`.
    #[inline(always)]
    fn pw<const Q: u32>(&self, d2: f64) -> f64 {
        let t = self.scale / d2;
        if Q > 0 {
            powu(t, Q)
        } else {
            let v = powu(t, self.p / 2);
            if self.p % 2 == 1 { v * t.sqrt() } else { v }
        }
    }

    /// Recomputes every table from the coordinates (clears rounding drift)
    /// and rescales the maximin powers to the current minimum distance.
    fn rebuild(&mut self) {
        let (n, d) = (self.n, self.d);
        self.d2.fill(0.0);
        self.kern.fill(1.0);
        for k in 0..d {
            let col = &self.xc[k * n..(k + 1) * n];
            for i in 0..n {
                let a = col[i];
                let d2_row = &mut self.d2[i * n..(i + 1) * n];
                for j in 0..n {
                    let t = a - col[j];
                    d2_row[j] += t * t;
                }
                let k_row = &mut self.kern[i * n..(i + 1) * n];
                for j in 0..n {
                    k_row[j] *= cd_pair_factor(a, col[j]);
                }
            }
        }
        for i in 0..n {
            self.h[i] = (0..d)
                .map(|k| cd_point_factor(self.xc[k * n + i]))
                .product();
        }
        self.point_sum = self.h.iter().sum();
        self.pair_sum = self.kern.iter().sum();
        self.rescale();
    }

    /// Recomputes the maximin sums relative to the current minimum distance.
    fn rescale(&mut self) {
        let n = self.n;
        let mut min_d2 = f64::INFINITY;
        for i in 0..n {
            for j in i + 1..n {
                min_d2 = min_d2.min(self.d2[i * n + j]);
            }
        }
        self.scale = min_d2;
        let mut total = 0.0;
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                if j != i {
                    s += self.pw::<0>(self.d2[i * n + j]);
                }
            }
            self.row_phi[i] = s;
            total += s;
        }
        self.phi_sum = 0.5 * total;
    }

    /// `ln phi_p` for a maximin sum `phi_sum` at the current scale.
    fn ln_phi(&self, phi_sum: f64) -> f64 {
        phi_sum.ln() / self.p as f64 - 0.5 * self.scale.ln()
    }

    fn criterion_of(&self, phi_sum: f64, point_sum: f64, pair_sum: f64) -> f64 {
        let mut j = self.ln_phi(phi_sum);
        if self.w > 0.0 {
            let cd2 = cd2_from_sums(self.n, self.d, point_sum, pair_sum).max(f64::MIN_POSITIVE);
            j += self.w * 0.5 * cd2.ln();
        }
        j
    }

    fn criterion(&self) -> f64 {
        self.criterion_of(self.phi_sum, self.point_sum, self.pair_sum)
    }

    /// The change of the sums if entries `i1` and `i2` of column `k` were
    /// swapped (`i1 != i2`).
    fn delta<const Q: u32>(&self, k: usize, i1: usize, i2: usize) -> Delta {
        let n = self.n;
        let col = &self.xc[k * n..(k + 1) * n];
        let (a, b) = (col[i1], col[i2]);
        let r1 = &self.d2[i1 * n..(i1 + 1) * n];
        let r2 = &self.d2[i2 * n..(i2 + 1) * n];
        let k1 = &self.kern[i1 * n..(i1 + 1) * n];
        let k2 = &self.kern[i2 * n..(i2 + 1) * n];
        let (lo, hi) = (i1.min(i2), i1.max(i2));
        let with_cd = self.w > 0.0;
        let span = Span {
            scale: self.scale,
            p: self.p,
            a,
            b,
        };
        let (mut dphi, mut dk) = (0.0, 0.0);
        for range in [0..lo, lo + 1..hi, hi + 1..n] {
            let (c, o1, o2) = (&col[range.clone()], &r1[range.clone()], &r2[range.clone()]);
            let (q1, q2) = (&k1[range.clone()], &k2[range]);
            let (p, k) = if with_cd {
                span.sums::<Q, true>(c, o1, o2, q1, q2)
            } else {
                span.sums::<Q, false>(c, o1, o2, q1, q2)
            };
            dphi += p;
            dk += k;
        }
        let (mut dpoint, mut dpair) = (0.0, 0.0);
        if with_cd {
            // K(x_i1, x_i2) is symmetric in the swapped pair, so unchanged.
            let (ga, gb) = (1.0 + (a - 0.5).abs(), 1.0 + (b - 0.5).abs());
            let (ha, hb) = (cd_point_factor(a), cd_point_factor(b));
            dpair = 2.0 * dk + k1[i1] * (gb / ga - 1.0) + self.kern[i2 * n + i2] * (ga / gb - 1.0);
            dpoint = self.h[i1] * (hb / ha - 1.0) + self.h[i2] * (ha / hb - 1.0);
        }
        Delta {
            phi: dphi,
            point: dpoint,
            pair: dpair,
        }
    }

    /// Performs the swap of entries `i1` and `i2` of column `k`, updating
    /// every table and sum.
    fn apply<const Q: u32>(&mut self, k: usize, i1: usize, i2: usize) {
        let n = self.n;
        let (a, b) = (self.xc[k * n + i1], self.xc[k * n + i2]);
        let (ba, apb) = (b - a, a + b);
        let (mut phi1, mut phi2) = (0.0, 0.0);
        let (mut dphi, mut dk) = (0.0, 0.0);
        let mut removed_max: f64 = 0.0;
        for j in 0..n {
            if j == i1 || j == i2 {
                continue;
            }
            let c = self.xc[k * n + j];
            let t = ba * (apb - 2.0 * c);
            let (o1, o2) = (self.d2[i1 * n + j], self.d2[i2 * n + j]);
            let (n1, n2) = (o1 + t, o2 - t);
            let (p1, p2) = (self.pw::<Q>(n1), self.pw::<Q>(n2));
            let (q1, q2) = (self.pw::<Q>(o1), self.pw::<Q>(o2));
            removed_max = removed_max.max(q1.max(q2));
            let change = p1 + p2 - q1 - q2;
            self.row_phi[j] += change;
            dphi += change;
            phi1 += p1;
            phi2 += p2;
            self.d2[i1 * n + j] = n1;
            self.d2[j * n + i1] = n1;
            self.d2[i2 * n + j] = n2;
            self.d2[j * n + i2] = n2;

            let fa = cd_pair_factor(a, c);
            let fb = cd_pair_factor(b, c);
            let (o1, o2) = (self.kern[i1 * n + j], self.kern[i2 * n + j]);
            let (k1, k2) = (o1 * fb / fa, o2 * fa / fb);
            dk += k1 - o1 + k2 - o2;
            self.kern[i1 * n + j] = k1;
            self.kern[j * n + i1] = k1;
            self.kern[i2 * n + j] = k2;
            self.kern[j * n + i2] = k2;
        }
        let p12 = self.pw::<Q>(self.d2[i1 * n + i2]);
        self.row_phi[i1] = phi1 + p12;
        self.row_phi[i2] = phi2 + p12;
        self.phi_sum += dphi;

        let (ga, gb) = (1.0 + (a - 0.5).abs(), 1.0 + (b - 0.5).abs());
        let (o1, o2) = (self.kern[i1 * n + i1], self.kern[i2 * n + i2]);
        let (k1, k2) = (o1 * gb / ga, o2 * ga / gb);
        self.kern[i1 * n + i1] = k1;
        self.kern[i2 * n + i2] = k2;
        self.pair_sum += 2.0 * dk + (k1 - o1) + (k2 - o2);

        let (ha, hb) = (cd_point_factor(a), cd_point_factor(b));
        let (o1, o2) = (self.h[i1], self.h[i2]);
        self.h[i1] = o1 * hb / ha;
        self.h[i2] = o2 * ha / hb;
        self.point_sum += self.h[i1] - o1 + self.h[i2] - o2;
        self.xc.swap(k * n + i1, k * n + i2);
        // Removing a term that dwarfs what is left loses the digits of the
        // rest to cancellation (a pair at half the smallest distance weighs
        // 2^p times more); recompute the maximin sums exactly then.
        if removed_max > CANCELLATION_LIMIT * self.phi_sum {
            self.rescale();
        }
    }

    /// The first point of a trial swap: half the time any point, half the
    /// time the one with the largest maximin share among 8 drawn at random
    /// (a tournament that steers moves towards the closest pairs).
    fn pick_first(&self, rng: &mut Rng) -> usize {
        if rng.below(2) == 0 {
            return rng.below(self.n);
        }
        let mut best = rng.below(self.n);
        for _ in 1..TOURNAMENT {
            let c = rng.below(self.n);
            if self.row_phi[c] > self.row_phi[best] {
                best = c;
            }
        }
        best
    }

    /// Runs the ESE outer/inner loops; returns the best criterion and the
    /// best design (column-major).
    fn run(&mut self, options: &EseOptions, rng: &mut Rng) -> (f64, Vec<f64>) {
        // Unrolled powers for the common exponents, a loop for the rest.
        match self.p {
            10 => self.run_q::<5>(options, rng),
            20 => self.run_q::<10>(options, rng),
            30 => self.run_q::<15>(options, rng),
            40 => self.run_q::<20>(options, rng),
            50 => self.run_q::<25>(options, rng),
            64 => self.run_q::<32>(options, rng),
            80 => self.run_q::<40>(options, rng),
            100 => self.run_q::<50>(options, rng),
            _ => self.run_q::<0>(options, rng),
        }
    }

    /// The ESE loops with the power `Q` unrolled (0: a loop over `p`):
    /// `outer_iterations` rounds of `inner` trial moves, each the best of
    /// `cand` swaps in one column, accepted under the threshold, which the
    /// round's acceptance then adapts.
    fn run_q<const Q: u32>(&mut self, options: &EseOptions, rng: &mut Rng) -> (f64, Vec<f64>) {
        let (n, d) = (self.n, self.d);
        let pairs = n * (n - 1) / 2;
        let cand = options.candidates.unwrap_or((pairs / 5).clamp(1, 50));
        let inner = options
            .inner_iterations
            .unwrap_or((2 * pairs * d / cand).clamp(1, 100));

        let mut current = self.criterion();
        let mut best = current;
        let mut best_x = self.xc.clone();
        let mut threshold = Threshold::new();
        let mut column = 0;
        let mut trials: Vec<(usize, usize)> = Vec::with_capacity(cand);
        let mut values: Vec<f64> = Vec::with_capacity(cand);
        for outer in 0..options.outer_iterations {
            let best_before = best;
            let mut accepted = 0usize;
            let mut improved = 0usize;
            for _ in 0..inner {
                let k = column;
                column = (column + 1) % d;
                let (i1, i2, value) = self.best_trial::<Q>(k, cand, rng, &mut trials, &mut values);
                if value - current <= threshold.value * rng.uniform() {
                    self.apply::<Q>(k, i1, i2);
                    // The sums after the move, not the prediction: they are
                    // exact even where the prediction suffered cancellation.
                    current = self.criterion();
                    accepted += 1;
                    if current < best {
                        best = current;
                        best_x.copy_from_slice(&self.xc);
                        improved += 1;
                    }
                }
            }
            if (outer + 1) % REBUILD_EVERY == 0 {
                // Clear rounding drift and re-anchor the powers; the
                // criterion is unchanged up to rounding.
                self.rebuild();
                current = self.criterion();
            }
            let ratio = accepted as f64 / inner as f64;
            threshold.adapt(best < best_before - 1e-12, ratio, improved < accepted);
        }
        (best, best_x)
    }

    /// The best of `cand` trial swaps in column `k`: draws them in order,
    /// evaluates them (in parallel for large designs: evaluation is pure,
    /// so the thread count cannot change the outcome) and keeps the first
    /// best, as `(i1, i2, criterion after the swap)`. `trials` and `values`
    /// are scratch space.
    fn best_trial<const Q: u32>(
        &self,
        k: usize,
        cand: usize,
        rng: &mut Rng,
        trials: &mut Vec<(usize, usize)>,
        values: &mut Vec<f64>,
    ) -> (usize, usize, f64) {
        trials.clear();
        for _ in 0..cand {
            let i1 = self.pick_first(rng);
            let mut i2 = rng.below(self.n - 1);
            if i2 >= i1 {
                i2 += 1;
            }
            trials.push((i1, i2));
        }
        let eval = |&(i1, i2): &(usize, usize)| {
            let delta = self.delta::<Q>(k, i1, i2);
            self.criterion_of(
                self.phi_sum + delta.phi,
                self.point_sum + delta.point,
                self.pair_sum + delta.pair,
            )
        };
        if self.n >= PARALLEL_TRIALS_FROM {
            trials
                .par_iter()
                .with_min_len(4)
                .map(eval)
                .collect_into_vec(values);
        } else {
            values.clear();
            values.extend(trials.iter().map(eval));
        }
        let mut pick = 0;
        for (t, &v) in values.iter().enumerate() {
            if v < values[pick] {
                pick = t;
            }
        }
        (trials[pick].0, trials[pick].1, values[pick])
    }
}

/// The acceptance threshold of ESE (Jin et al. 2005) and its adaptation
/// after each outer round.
struct Threshold {
    /// A move that worsens the criterion by less than `value` times a
    /// uniform draw is accepted.
    value: f64,
    /// In the exploration process: warming (raising the threshold) or
    /// cooling.
    warming: bool,
}

impl Threshold {
    /// Jin et al.: T0 = 0.005 * criterion; the criterion is a logarithm
    /// here, so that relative 0.5 % is an absolute 0.005.
    fn new() -> Self {
        Threshold {
            value: 0.005,
            warming: true,
        }
    }

    /// After a round that accepted the fraction `ratio` of its moves: while
    /// the best improves (`improving`), cool when many moves pass and not
    /// all of them improved (`some_not_improving`), warm when few pass;
    /// otherwise explore: warm until most moves pass, then cool until few do.
    fn adapt(&mut self, improving: bool, ratio: f64, some_not_improving: bool) {
        if improving {
            if ratio > 0.1 && some_not_improving {
                self.value *= 0.8;
            } else if ratio <= 0.1 {
                self.value /= 0.8;
            }
        } else {
            if ratio < 0.1 {
                self.warming = true;
            } else if ratio > 0.8 {
                self.warming = false;
            }
            if self.warming {
                self.value /= 0.7;
            } else {
                self.value *= 0.9;
            }
        }
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// The incremental delta must agree with a rebuild from scratch.
    #[test]
    fn incremental_delta_matches_recomputation() {
        let (n, d) = (40, 5);
        let mut rng = Rng::new(3);
        let x = fill_lhs(n, d, &mut rng);
        let mut dominant_steps = 0;
        for w in [0.0, 1.0] {
            let mut c = Chain::new(n, d, &x, 50, w);
            for step in 0..200 {
                let k = rng.below(d);
                let i1 = rng.below(n);
                let i2 = (i1 + 1 + rng.below(n - 1)) % n;
                let delta = c.delta::<25>(k, i1, i2);
                let predicted = c.criterion_of(
                    c.phi_sum + delta.phi,
                    c.point_sum + delta.point,
                    c.pair_sum + delta.pair,
                );
                // Largest maximin term the swap removes, relative to the sum.
                let removed = (0..n)
                    .filter(|&j| j != i1 && j != i2)
                    .map(|j| c.pw::<0>(c.d2[i1 * n + j]).max(c.pw::<0>(c.d2[i2 * n + j])))
                    .fold(0.0, f64::max);
                let c_phi_before = c.phi_sum;
                c.apply::<0>(k, i1, i2);
                let incremental = c.criterion();
                let mut fresh = Chain::new(n, d, &c.rows(), 50, w);
                // Same scale so that the maximin sums are comparable.
                fresh.scale = c.scale;
                fresh.rescale_with_scale();
                let exact = fresh.criterion();
                assert!(
                    (incremental - exact).abs() < 1e-9,
                    "w {w} step {step}: incremental {incremental}, recomputed {exact}"
                );
                // The prediction is exact unless the swap removes a dominant term.
                let dominant = removed > 1e3 * (c_phi_before + delta.phi).abs();
                assert!(
                    dominant || (predicted - exact).abs() < 1e-9,
                    "w {w} step {step}: predicted {predicted}, recomputed {exact}"
                );
                dominant_steps += usize::from(dominant);
            }
        }
        assert!(
            dominant_steps < 100,
            "{dominant_steps} of 400 random swaps removed a dominant pair"
        );
    }

    impl Chain {
        fn rows(&self) -> Vec<f64> {
            let (n, d) = (self.n, self.d);
            let mut x = vec![0.0; n * d];
            for i in 0..n {
                for k in 0..d {
                    x[i * d + k] = self.xc[k * n + i];
                }
            }
            x
        }

        fn rescale_with_scale(&mut self) {
            let n = self.n;
            let mut total = 0.0;
            for i in 0..n {
                for j in 0..n {
                    if j != i {
                        total += self.pw::<0>(self.d2[i * n + j]);
                    }
                }
            }
            self.phi_sum = 0.5 * total;
        }
    }
}
