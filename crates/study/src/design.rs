//! Designs: point sets stored row-major, and the plain constructors (Latin
//! hypercube, full-factorial grid, crossed designs, the Saltelli scheme).

use serde::{Deserialize, Serialize};

use crate::StudyError;
use crate::rng::Rng;

/// A set of `n` points (samples, rows) in `d` dimensions (factors, columns),
/// stored row-major: point `i`, factor `j` is `x[i * d + j]`.
///
/// The hypercube constructors ([`latin_hypercube`], [`space_filling_lhs`],
/// [`saltelli`]) put every coordinate in the unit interval [0, 1); mapping
/// them onto factor ranges is the caller's business. [`full_factorial`] and
/// the sensitivity functions use the same type for factor values in their own
/// units.
///
/// [`space_filling_lhs`]: crate::space_filling_lhs
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Number of points (rows).
    pub n: usize,
    /// Number of factors (columns).
    pub d: usize,
    /// Coordinates, row-major, `n * d` values.
    pub x: Vec<f64>,
}

impl Design {
    /// A design from row-major data; checks `x.len() == n * d`, `n, d > 0`
    /// and that every value is finite.
    pub fn new(n: usize, d: usize, x: Vec<f64>) -> Result<Self, StudyError> {
        if n == 0 {
            return Err(StudyError::ZeroSamples);
        }
        if d == 0 {
            return Err(StudyError::ZeroDimensions);
        }
        let expected = n.checked_mul(d).ok_or(StudyError::TooManyRows {
            what: "n * d values",
        })?;
        if x.len() != expected {
            return Err(StudyError::ShapeMismatch {
                what: "design values (n * d)",
                expected,
                found: x.len(),
            });
        }
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StudyError::NonFinite {
                what: "design value",
                index,
                value,
            });
        }
        Ok(Self { n, d, x })
    }

    /// A design from a list of rows, all of the same length.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Self, StudyError> {
        let n = rows.len();
        let d = rows.first().map_or(0, |r| r.as_ref().len());
        let mut x = Vec::with_capacity(n * d);
        for r in rows {
            let r = r.as_ref();
            if r.len() != d {
                return Err(StudyError::ShapeMismatch {
                    what: "design row length",
                    expected: d,
                    found: r.len(),
                });
            }
            x.extend_from_slice(r);
        }
        Self::new(n, d, x)
    }

    /// Point `i` (its `d` coordinates). Panics if `i >= n`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.d..(i + 1) * self.d]
    }

    /// The points in order.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, f64> {
        self.x.chunks_exact(self.d)
    }

    /// Coordinate `j` of point `i`. Panics when out of range.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(j < self.d, "factor {j} out of range (d = {})", self.d);
        self.x[i * self.d + j]
    }

    /// Factor `j` over all points (a copy). Panics if `j >= d`.
    pub fn column(&self, j: usize) -> Vec<f64> {
        assert!(j < self.d, "factor {j} out of range (d = {})", self.d);
        self.rows().map(|r| r[j]).collect()
    }

    /// The crossed (product) design: every point of `self` joined with every
    /// point of `other`, `self.n * other.n` points of `self.d + other.d`
    /// coordinates; `self`'s point varies slowest. For "each layout of a
    /// hypercube at each speed of a list", cross the layouts with a
    /// one-column [`full_factorial`] of the speeds.
    pub fn cross(&self, other: &Design) -> Result<Design, StudyError> {
        let n = self.n.checked_mul(other.n).ok_or(StudyError::TooManyRows {
            what: "crossed design",
        })?;
        let d = self.d + other.d;
        let mut x = Vec::with_capacity(n * d);
        for a in self.rows() {
            for b in other.rows() {
                x.extend_from_slice(a);
                x.extend_from_slice(b);
            }
        }
        Ok(Design {
            n,
            d: self.d + other.d,
            x,
        })
    }

    /// Rows `range` as a design of their own (e.g. one shard's block).
    /// Panics if the range is empty or out of bounds.
    pub fn slice_rows(&self, range: std::ops::Range<usize>) -> Design {
        assert!(
            range.start < range.end && range.end <= self.n,
            "row range {range:?} out of 0..{}",
            self.n
        );
        Design {
            n: range.len(),
            d: self.d,
            x: self.x[range.start * self.d..range.end * self.d].to_vec(),
        }
    }
}

/// The point of stratum `k` of `n` at relative position `u` in [0, 1):
/// `(k + u) / n`, nudged so that rounding never moves it into the next
/// stratum (`floor(x * n) == k` always holds) or onto 1.
pub(crate) fn stratum_point(k: usize, n: usize, u: f64) -> f64 {
    let nf = n as f64;
    let kf = k as f64;
    let mut x = (kf + u) / nf;
    while x * nf >= kf + 1.0 || x >= 1.0 {
        x = x.next_down();
    }
    while x * nf < kf {
        x = x.next_up();
    }
    x
}

fn check_size(n: usize, d: usize) -> Result<(), StudyError> {
    if n == 0 {
        return Err(StudyError::ZeroSamples);
    }
    if d == 0 {
        return Err(StudyError::ZeroDimensions);
    }
    n.checked_mul(d).ok_or(StudyError::TooManyRows {
        what: "n * d values",
    })?;
    Ok(())
}

/// Fills a row-major `n x d` Latin hypercube from `rng`: each column is an
/// independent random permutation of the `n` strata, each point placed
/// uniformly at random inside its stratum.
pub(crate) fn fill_lhs(n: usize, d: usize, rng: &mut Rng) -> Vec<f64> {
    let mut x = vec![0.0; n * d];
    let mut perm: Vec<usize> = (0..n).collect();
    for j in 0..d {
        rng.shuffle(&mut perm);
        for (i, &k) in perm.iter().enumerate() {
            x[i * d + j] = stratum_point(k, n, rng.uniform());
        }
    }
    x
}

/// Points of a design computed on demand, one at a time: what the study
/// runs, tables and quality measures read, so that a design never has to be
/// held whole (a [`LatinHypercube`] computes its points; a [`Design`] is
/// one stored).
pub trait PointSource: Sync {
    /// Number of points.
    fn n(&self) -> usize;
    /// Number of coordinates of a point.
    fn d(&self) -> usize;
    /// Point `i` into `out` (`d` values). Panics if `i >= n`.
    fn point_into(&self, i: usize, out: &mut [f64]);
}

impl PointSource for Design {
    fn n(&self) -> usize {
        self.n
    }
    fn d(&self) -> usize {
        self.d
    }
    fn point_into(&self, i: usize, out: &mut [f64]) {
        out.copy_from_slice(self.row(i));
    }
}

/// Rounds of the Feistel network of a [`Permutation`].
const FEISTEL_ROUNDS: usize = 8;

/// A keyed pseudo-random permutation of `0..n` evaluated point by point in
/// constant memory: a balanced Feistel network on the `2h`-bit integers
/// (the smallest even width holding `n - 1`), restricted to `0..n` by cycle
/// walking (apply the network again until the value falls below `n`; on
/// average fewer than four times). A Feistel network is a bijection
/// whatever its round function, so the restriction is a bijection of
/// `0..n`; the round function is SplitMix64's mixer of the half and a
/// round key.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Permutation {
    n: u64,
    half: u32,
    keys: [u64; FEISTEL_ROUNDS],
}

impl Permutation {
    pub(crate) fn new(n: usize, rng: &mut Rng) -> Self {
        let bits = 64 - (n.max(2) as u64 - 1).leading_zeros();
        let half = bits.div_ceil(2).max(1);
        let mut keys = [0; FEISTEL_ROUNDS];
        keys.iter_mut().for_each(|k| *k = rng.next_u64());
        Permutation {
            n: n as u64,
            half,
            keys,
        }
    }

    fn network(&self, x: u64) -> u64 {
        let mask = (1u64 << self.half) - 1;
        let (mut l, mut r) = (x >> self.half, x & mask);
        for &k in &self.keys {
            let mut z = r ^ k;
            let f = crate::rng::splitmix64(&mut z) & mask;
            (l, r) = (r, l ^ f);
        }
        (l << self.half) | r
    }

    /// The image of `i` (`i < n`).
    pub(crate) fn apply(&self, i: usize) -> usize {
        let mut x = self.network(i as u64);
        while x >= self.n {
            x = self.network(x);
        }
        x as usize
    }
}

/// A plain (random) Latin hypercube computed point by point, in memory
/// that does not depend on `n`: coordinate `j` of point `i` lies in stratum
/// `pi_j(i)` of `n`, where each `pi_j` is an independent keyed permutation
/// (a Feistel network restricted to `0..n` by cycle walking), at a uniform position inside it drawn from a
/// counter-based hash of `(seed, j, i)`. So every column has exactly one
/// point in each stratum, as for a shuffled hypercube. [`latin_hypercube`]
/// stores its points.
#[derive(Clone, Debug, PartialEq)]
pub struct LatinHypercube {
    n: usize,
    d: usize,
    columns: Vec<(Permutation, u64)>,
}

impl LatinHypercube {
    /// `n` points in `[0, 1)^d` from `seed`. Errors when `n` or `d` is zero.
    pub fn new(n: usize, d: usize, seed: u64) -> Result<Self, StudyError> {
        check_size(n, d)?;
        let columns = (0..d)
            .map(|j| {
                let mut rng = Rng::stream(seed, j as u64);
                (Permutation::new(n, &mut rng), rng.next_u64())
            })
            .collect();
        Ok(LatinHypercube { n, d, columns })
    }

    /// Coordinate `j` of point `i`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (perm, key) = &self.columns[j];
        let mut z = key ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let u = (crate::rng::splitmix64(&mut z) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        stratum_point(perm.apply(i), self.n, u)
    }

    /// All points, stored.
    pub fn to_design(&self) -> Design {
        let mut x = vec![0.0; self.n * self.d];
        for (i, row) in x.chunks_exact_mut(self.d).enumerate() {
            self.point_into(i, row);
        }
        Design {
            n: self.n,
            d: self.d,
            x,
        }
    }
}

impl PointSource for LatinHypercube {
    fn n(&self) -> usize {
        self.n
    }
    fn d(&self) -> usize {
        self.d
    }
    fn point_into(&self, i: usize, out: &mut [f64]) {
        assert!(i < self.n, "point {i} out of 0..{}", self.n);
        for (j, v) in out.iter_mut().enumerate() {
            *v = self.get(i, j);
        }
    }
}

/// A plain (random) Latin hypercube of `n` points in `[0, 1)^d`: every column
/// has exactly one point in each of the `n` strata `[k/n, (k+1)/n)`, columns
/// are independent random permutations, and each point sits uniformly at
/// random inside its stratum. The same `seed` always gives the same design:
/// the points of [`LatinHypercube::new`], stored.
///
/// Errors when `n` or `d` is zero.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Result<Design, StudyError> {
    Ok(LatinHypercube::new(n, d, seed)?.to_design())
}

/// `n` independent uniform points in `[0, 1)^d` (plain Monte Carlo), from
/// `seed`.
pub fn random_design(n: usize, d: usize, seed: u64) -> Result<Design, StudyError> {
    check_size(n, d)?;
    let mut rng = Rng::new(seed);
    Ok(Design {
        n,
        d,
        x: (0..n * d).map(|_| rng.uniform()).collect(),
    })
}

/// The full-factorial grid over the given level lists (factor values in
/// their own units, e.g. impact speeds `[40, 45, ..., 65]` km/h): one point
/// per combination, `prod(levels[j].len())` points, in lexicographic order
/// with the first factor varying slowest (nested loops, last factor
/// innermost).
///
/// Errors when there are no factors, a factor has no levels, a level is not
/// finite, or the grid would not fit in memory.
pub fn full_factorial<L: AsRef<[f64]>>(levels: &[L]) -> Result<Design, StudyError> {
    let d = levels.len();
    if d == 0 {
        return Err(StudyError::ZeroDimensions);
    }
    let mut n: usize = 1;
    for (factor, l) in levels.iter().enumerate() {
        let l = l.as_ref();
        if l.is_empty() {
            return Err(StudyError::EmptyLevels { factor });
        }
        if let Some((index, &value)) = l.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StudyError::NonFinite {
                what: "factor level",
                index,
                value,
            });
        }
        n = n.checked_mul(l.len()).ok_or(StudyError::TooManyRows {
            what: "full-factorial grid",
        })?;
    }
    n.checked_mul(d).ok_or(StudyError::TooManyRows {
        what: "full-factorial grid",
    })?;
    let mut x = Vec::with_capacity(n * d);
    let mut idx = vec![0usize; d];
    for _ in 0..n {
        for (j, l) in levels.iter().enumerate() {
            x.push(l.as_ref()[idx[j]]);
        }
        // Odometer increment, last factor fastest.
        for j in (0..d).rev() {
            idx[j] += 1;
            if idx[j] < levels[j].as_ref().len() {
                break;
            }
            idx[j] = 0;
        }
    }
    Ok(Design { n, d, x })
}

/// Where the two independent base matrices of a Saltelli design come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SaltelliBase {
    /// A plain Latin hypercube of `2d` columns; `A` is its first `d` columns,
    /// `B` the last `d` (both stratified in every column, and independent).
    LatinHypercube,
    /// Independent uniform points (plain Monte Carlo).
    Random,
}

/// A Saltelli design for first-order and total Sobol indices (Saltelli et al.
/// 2010): two independent base matrices `A` and `B` of `n_base` points, and
/// for each factor `i` the mix `A_B^(i)`, which is `A` with column `i` taken
/// from `B`.
///
/// `points` holds `n_base * (d + 2)` points in blocks of `n_base` rows: block 0
/// is `A`, block 1 is `B`, block `2 + i` is `A_B^(i)`. Point `j` of block `b`
/// is row `b * n_base + j`. Evaluate the model on every row in that order and
/// hand the outputs to [`sobol_indices`](crate::sobol_indices).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SaltelliDesign {
    /// Number of points in each base matrix (`N` in Saltelli's notation).
    pub n_base: usize,
    /// Number of factors.
    pub d: usize,
    /// All `n_base * (d + 2)` points, blocks `A`, `B`, `A_B^(0)`, ...
    pub points: Design,
}

impl SaltelliDesign {
    /// Builds the design from given base matrices `A` and `B` (same shape; in
    /// whatever coordinates the model takes).
    pub fn from_base(a: &Design, b: &Design) -> Result<Self, StudyError> {
        if a.n != b.n || a.d != b.d {
            return Err(StudyError::ShapeMismatch {
                what: "Saltelli base matrix B (n * d, same as A)",
                expected: a.n * a.d,
                found: b.n * b.d,
            });
        }
        let (n, d) = (a.n, a.d);
        let rows = n.checked_mul(d + 2).ok_or(StudyError::TooManyRows {
            what: "Saltelli design",
        })?;
        rows.checked_mul(d).ok_or(StudyError::TooManyRows {
            what: "Saltelli design",
        })?;
        let mut x = Vec::with_capacity(rows * d);
        x.extend_from_slice(&a.x);
        x.extend_from_slice(&b.x);
        for i in 0..d {
            for j in 0..n {
                let start = x.len();
                x.extend_from_slice(a.row(j));
                x[start + i] = b.get(j, i);
            }
        }
        Ok(Self {
            n_base: n,
            d,
            points: Design { n: rows, d, x },
        })
    }

    /// Block `b` (0 = `A`, 1 = `B`, `2 + i` = `A_B^(i)`) as a slice of
    /// row-major values. Panics if `b >= d + 2`.
    pub fn block(&self, b: usize) -> &[f64] {
        assert!(b < self.d + 2, "block {b} out of 0..{}", self.d + 2);
        let len = self.n_base * self.d;
        &self.points.x[b * len..(b + 1) * len]
    }
}

/// A Saltelli design in `[0, 1)^d` with `n_base` points per base matrix
/// (`n_base * (d + 2)` model runs in all), from `seed`. See
/// [`SaltelliDesign`] for the row order.
pub fn saltelli(
    n_base: usize,
    d: usize,
    seed: u64,
    base: SaltelliBase,
) -> Result<SaltelliDesign, StudyError> {
    check_size(n_base, d)?;
    let both = match base {
        SaltelliBase::LatinHypercube => latin_hypercube(n_base, 2 * d, seed)?,
        SaltelliBase::Random => random_design(n_base, 2 * d, seed)?,
    };
    let mut a = Vec::with_capacity(n_base * d);
    let mut b = Vec::with_capacity(n_base * d);
    for r in both.rows() {
        a.extend_from_slice(&r[..d]);
        b.extend_from_slice(&r[d..]);
    }
    SaltelliDesign::from_base(
        &Design { n: n_base, d, x: a },
        &Design { n: n_base, d, x: b },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_latin(design: &Design) {
        for j in 0..design.d {
            let mut seen = vec![false; design.n];
            for (i, r) in design.rows().enumerate() {
                let v = r[j];
                assert!((0.0..1.0).contains(&v), "point {i} factor {j} = {v}");
                let k = (v * design.n as f64).floor() as usize;
                assert!(!seen[k], "factor {j}: stratum {k} hit twice");
                seen[k] = true;
            }
        }
    }

    #[test]
    fn lhs_has_one_point_per_stratum() {
        for (n, d, seed) in [(1, 1, 0), (2, 3, 1), (10, 4, 2), (997, 7, 3)] {
            assert_latin(&latin_hypercube(n, d, seed).unwrap());
        }
    }

    #[test]
    fn permutations_are_bijections_for_every_size() {
        let mut rng = Rng::new(7);
        for n in (1..=300).chain([1000, 1023, 1024, 1025, 65_537]) {
            let p = Permutation::new(n, &mut rng);
            let mut seen = vec![false; n];
            for i in 0..n {
                let k = p.apply(i);
                assert!(k < n && !seen[k], "n {n}: {i} -> {k} twice or out of range");
                seen[k] = true;
            }
        }
    }

    #[test]
    fn on_demand_hypercube_fills_like_a_shuffled_one() {
        // Same n and d, 8 seeds each: the mean squared centred discrepancy,
        // minimum distance and column correlation of the keyed-permutation
        // hypercube agree with those of Fisher-Yates shuffled columns
        // (their spread over seeds is a few per cent).
        let (n, d) = (500, 6);
        let mean = |f: &dyn Fn(u64) -> Design| {
            let qs: Vec<crate::Quality> = (0..8).map(|s| f(s).quality()).collect();
            let m = |g: fn(&crate::Quality) -> f64| qs.iter().map(g).sum::<f64>() / 8.0;
            (
                m(|q| q.cd2),
                m(|q| q.min_distance),
                m(|q| q.max_abs_correlation),
            )
        };
        let keyed = mean(&|s| latin_hypercube(n, d, s).unwrap());
        let shuffled = mean(&|s| Design {
            n,
            d,
            x: fill_lhs(n, d, &mut Rng::new(s)),
        });
        assert!(
            (keyed.0 / shuffled.0 - 1.0).abs() < 0.1,
            "CD2 {keyed:?} vs {shuffled:?}"
        );
        assert!(
            (keyed.1 / shuffled.1 - 1.0).abs() < 0.25,
            "min distance {keyed:?} vs {shuffled:?}"
        );
        assert!(
            (keyed.2 / shuffled.2 - 1.0).abs() < 0.35,
            "max |corr| {keyed:?} vs {shuffled:?}"
        );
        // A column pair's correlation is that of independent permutations:
        // about N(0, 1/n), so well within 5 / sqrt(n).
        assert!(keyed.2 < 5.0 / (n as f64).sqrt(), "{keyed:?}");
    }

    #[test]
    fn lhs_is_deterministic_and_seed_dependent() {
        let a = latin_hypercube(50, 3, 42).unwrap();
        let b = latin_hypercube(50, 3, 42).unwrap();
        let c = latin_hypercube(50, 3, 43).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn stratum_point_never_leaves_its_stratum() {
        let top = 1.0f64.next_down();
        for n in [1usize, 3, 7, 10, 1000, 12345, 1 << 20] {
            for k in [0, n / 2, n - 1] {
                for u in [0.0, 0.5, top] {
                    let x = stratum_point(k, n, u);
                    let s = (x * n as f64).floor() as usize;
                    assert!(x < 1.0 && s == k, "n {n} k {k} u {u}: x {x} in stratum {s}");
                }
            }
        }
    }

    #[test]
    fn zero_sizes_are_errors() {
        assert_eq!(latin_hypercube(0, 2, 0), Err(StudyError::ZeroSamples));
        assert_eq!(latin_hypercube(2, 0, 0), Err(StudyError::ZeroDimensions));
    }

    #[test]
    fn full_factorial_speed_sweep() {
        let speeds: Vec<f64> = (0..6).map(|k| 40.0 + 5.0 * k as f64).collect();
        let g = full_factorial(std::slice::from_ref(&speeds)).unwrap();
        assert_eq!((g.n, g.d), (6, 1));
        assert_eq!(g.x, speeds);

        let g = full_factorial(&[vec![1.0, 2.0], vec![10.0, 20.0, 30.0]]).unwrap();
        assert_eq!((g.n, g.d), (6, 2));
        let expected = [
            [1.0, 10.0],
            [1.0, 20.0],
            [1.0, 30.0],
            [2.0, 10.0],
            [2.0, 20.0],
            [2.0, 30.0],
        ];
        for (i, r) in g.rows().enumerate() {
            assert_eq!(r, expected[i], "row {i}");
        }
        assert_eq!(
            full_factorial(&[vec![1.0], vec![]]),
            Err(StudyError::EmptyLevels { factor: 1 })
        );
        assert_eq!(
            full_factorial::<Vec<f64>>(&[]),
            Err(StudyError::ZeroDimensions)
        );
    }

    #[test]
    fn crossed_design_layouts_times_speeds() {
        let layouts = latin_hypercube(4, 2, 5).unwrap();
        let speeds = full_factorial(&[[40.0, 50.0, 60.0]]).unwrap();
        let c = layouts.cross(&speeds).unwrap();
        assert_eq!((c.n, c.d), (12, 3));
        for (i, r) in c.rows().enumerate() {
            assert_eq!(&r[..2], layouts.row(i / 3), "row {i}");
            assert_eq!(r[2], speeds.x[i % 3], "row {i}");
        }
    }

    #[test]
    fn saltelli_blocks() {
        let (n, d) = (16, 3);
        let s = saltelli(n, d, 9, SaltelliBase::LatinHypercube).unwrap();
        assert_eq!(s.points.n, n * (d + 2));
        let a = Design::new(n, d, s.block(0).to_vec()).unwrap();
        let b = Design::new(n, d, s.block(1).to_vec()).unwrap();
        assert_latin(&a);
        assert_latin(&b);
        for i in 0..d {
            let ab = s.block(2 + i);
            for j in 0..n {
                for k in 0..d {
                    let expected = if k == i { b.get(j, k) } else { a.get(j, k) };
                    assert_eq!(ab[j * d + k], expected, "AB_{i} point {j} factor {k}");
                }
            }
        }
        let r = saltelli(8, 2, 1, SaltelliBase::Random).unwrap();
        assert_eq!(r.points.n, 32);
    }

    #[test]
    fn design_new_checks_shape_and_values() {
        assert!(matches!(
            Design::new(2, 2, vec![0.0; 3]),
            Err(StudyError::ShapeMismatch {
                expected: 4,
                found: 3,
                ..
            })
        ));
        assert!(matches!(
            Design::new(1, 2, vec![0.0, f64::NAN]),
            Err(StudyError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            Design::from_rows(&[vec![0.0, 1.0], vec![2.0]]),
            Err(StudyError::ShapeMismatch { .. })
        ));
    }
}
