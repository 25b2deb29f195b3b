//! Space-filling quality measures of a design in the unit hypercube.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Design;
use crate::design::PointSource;

/// How well a design in `[0, 1)^d` fills its cube. All three are
/// dimensionless (the cube has unit side).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// Smallest Euclidean distance between two points (larger is better;
    /// `+inf` for a single point).
    pub min_distance: f64,
    /// Squared centred L2 discrepancy (Hickernell 1998), exactly what
    /// `scipy.stats.qmc.discrepancy(x, method="CD")` returns (smaller is
    /// better).
    pub cd2: f64,
    /// Largest absolute Pearson correlation between two columns (smaller is
    /// better; 0 for one column; columns without spread are left out).
    pub max_abs_correlation: f64,
}

/// Factor of the centred-L2 kernel for one coordinate pair.
#[inline]
pub(crate) fn cd_pair_factor(a: f64, b: f64) -> f64 {
    1.0 + 0.5 * (a - 0.5).abs() + 0.5 * (b - 0.5).abs() - 0.5 * (a - b).abs()
}

/// Factor of the centred-L2 single-point term for one coordinate.
#[inline]
pub(crate) fn cd_point_factor(a: f64) -> f64 {
    let t = (a - 0.5).abs();
    1.0 + 0.5 * t - 0.5 * t * t
}

/// Squared centred L2 discrepancy from the point-term sum `sum_i prod_k
/// h(x_ik)` and the full pair-kernel sum `sum_i sum_j K(x_i, x_j)`.
pub(crate) fn cd2_from_sums(n: usize, d: usize, point_sum: f64, pair_sum: f64) -> f64 {
    let nf = n as f64;
    (13.0f64 / 12.0).powi(d as i32) - 2.0 / nf * point_sum + pair_sum / (nf * nf)
}

/// Points per block of the quality computation: blocks of points are
/// computed (or copied) once per pair of blocks, so memory holds two blocks
/// whatever the number of points.
const QUALITY_BLOCK: usize = 2048;

impl Design {
    /// The design's [`Quality`] ([`quality_of`]).
    pub fn quality(&self) -> Quality {
        quality_of(self)
    }
}

/// Points of one block, coordinate-major: `x[k * len + j]` is point `j`'s
/// coordinate `k` and `h[k * len + j]` its `0.5 |x - 0.5|`, the half of the
/// centred-L2 kernel that depends on one point. The pair loops run over a
/// block's points innermost, independent of one another, so they vectorise
/// instead of waiting on one product's chain of multiplications.
struct Block {
    len: usize,
    d: usize,
    x: Vec<f64>,
    h: Vec<f64>,
}

/// Points the pair loops take at a time.
const LANES: usize = 4;

impl Block {
    fn new(src: &dyn PointSource, b: usize) -> Self {
        let (n, d) = (src.n(), src.d());
        let lo = b * QUALITY_BLOCK;
        let len = (lo + QUALITY_BLOCK).min(n) - lo;
        let mut p = vec![0.0; d];
        let (mut x, mut h) = (vec![0.0; len * d], vec![0.0; len * d]);
        for j in 0..len {
            src.point_into(lo + j, &mut p);
            for (k, &v) in p.iter().enumerate() {
                x[k * len + j] = v;
                h[k * len + j] = 0.5 * (v - 0.5).abs();
            }
        }
        Block { len, d, x, h }
    }

    /// Point `j` of the block.
    fn point(&self, j: usize) -> Vec<f64> {
        (0..self.d).map(|k| self.x[k * self.len + j]).collect()
    }

    /// Point `a` against the block's points `from..`: lowers `min_d2` to the
    /// smallest squared distance and adds the pair kernels
    /// ([`cd_pair_factor`] multiplied over the coordinates in order) to
    /// `ksum` in a fixed order (each lane's points, then the lanes in turn).
    /// `base` is `1 + 0.5 |a_k - 0.5|` per coordinate.
    fn against(&self, a: &[f64], base: &[f64], from: usize, min_d2: &mut f64, ksum: &mut f64) {
        let len = self.len;
        // LANES points at a time, their sums held in registers over the
        // coordinates; the smallest distance and the kernel sum are kept
        // per lane and joined at the end, in a fixed order.
        let (mut lane_min, mut lane_sum) = ([f64::INFINITY; LANES], [0.0; LANES]);
        let mut j = from;
        while j + LANES <= len {
            let (mut s, mut q) = ([0.0; LANES], [1.0; LANES]);
            for (k, (&u, &c)) in a.iter().zip(base).enumerate() {
                let xs = &self.x[k * len + j..k * len + j + LANES];
                let hs = &self.h[k * len + j..k * len + j + LANES];
                for l in 0..LANES {
                    let e = u - xs[l];
                    s[l] += e * e;
                    // `cd_pair_factor(u, v)`, its terms in the same order.
                    q[l] *= c + hs[l] - 0.5 * e.abs();
                }
            }
            for l in 0..LANES {
                lane_min[l] = if s[l] < lane_min[l] {
                    s[l]
                } else {
                    lane_min[l]
                };
                lane_sum[l] += q[l];
            }
            j += LANES;
        }
        // The last points one at a time, from the definitions.
        for (l, j) in (j..len).enumerate() {
            let (mut s, mut q) = (0.0, 1.0);
            for (k, &u) in a.iter().enumerate() {
                let v = self.x[k * len + j];
                s += (u - v) * (u - v);
                q *= cd_pair_factor(u, v);
            }
            lane_min[l] = lane_min[l].min(s);
            lane_sum[l] += q;
        }
        for l in 0..LANES {
            *min_d2 = min_d2.min(lane_min[l]);
            *ksum += lane_sum[l];
        }
    }
}

/// The [`Quality`] of the points of `src`. Costs `O(n^2 d)` (parallel over
/// blocks of points; the result does not depend on the number of threads)
/// in memory that does not grow with `n`.
///
/// Meant for designs in the unit cube; on other designs the distance is
/// still Euclidean but the discrepancy is meaningless.
pub fn quality_of(src: &dyn PointSource) -> Quality {
    let (n, d) = (src.n(), src.d());
    let blocks = n.div_ceil(QUALITY_BLOCK);
    // Per block I: (min squared distance of its points to later ones,
    // sum over its points of K_ii + 2 sum_{j>i} K_ij, sum of h_i); the
    // sums run in an order fixed by the points alone, so the result is the
    // same on any number of threads.
    let per_block: Vec<(f64, f64, f64)> = (0..blocks)
        .into_par_iter()
        .map(|bi| {
            let bi_pts = Block::new(src, bi);
            let rows_i: Vec<Vec<f64>> = (0..bi_pts.len).map(|p| bi_pts.point(p)).collect();
            let mut min_d2 = vec![f64::INFINITY; rows_i.len()];
            let mut ksum = vec![0.0; rows_i.len()];
            let bases: Vec<Vec<f64>> = rows_i
                .iter()
                .map(|a| a.iter().map(|&u| 1.0 + 0.5 * (u - 0.5).abs()).collect())
                .collect();
            for (p, a) in rows_i.iter().enumerate() {
                bi_pts.against(a, &bases[p], p + 1, &mut min_d2[p], &mut ksum[p]);
            }
            for bj in bi + 1..blocks {
                let bj_pts = Block::new(src, bj);
                for (p, a) in rows_i.iter().enumerate() {
                    bj_pts.against(a, &bases[p], 0, &mut min_d2[p], &mut ksum[p]);
                }
            }
            let mut out = (f64::INFINITY, 0.0, 0.0);
            for (p, a) in rows_i.iter().enumerate() {
                let kii: f64 = a.iter().map(|&u| cd_pair_factor(u, u)).product();
                let hi: f64 = a.iter().map(|&u| cd_point_factor(u)).product();
                out.0 = out.0.min(min_d2[p]);
                out.1 += kii + 2.0 * ksum[p];
                out.2 += hi;
            }
            out
        })
        .collect();
    let min_d2 = per_block.iter().fold(f64::INFINITY, |m, r| m.min(r.0));
    let pair_sum: f64 = per_block.iter().map(|r| r.1).sum();
    let point_sum: f64 = per_block.iter().map(|r| r.2).sum();
    Quality {
        min_distance: min_d2.sqrt(),
        cd2: cd2_from_sums(n, d, point_sum, pair_sum),
        max_abs_correlation: max_abs_correlation(src),
    }
}

/// Two passes over the points: the means, then the centred co-moments.
fn max_abs_correlation(src: &dyn PointSource) -> f64 {
    let (n, d) = (src.n(), src.d());
    let mut p = vec![0.0; d];
    let mut mean = vec![0.0; d];
    for i in 0..n {
        src.point_into(i, &mut p);
        mean.iter_mut().zip(&p).for_each(|(m, v)| *m += v);
    }
    mean.iter_mut().for_each(|m| *m /= n as f64);
    let mut co = vec![0.0; d * d];
    for i in 0..n {
        src.point_into(i, &mut p);
        p.iter_mut().zip(&mean).for_each(|(v, m)| *v -= m);
        for a in 0..d {
            for b in a..d {
                co[a * d + b] += p[a] * p[b];
            }
        }
    }
    let mut worst: f64 = 0.0;
    for a in 0..d {
        for b in a + 1..d {
            let den = (co[a * d + a] * co[b * d + b]).sqrt();
            if den > 0.0 {
                worst = worst.max((co[a * d + b] / den).abs());
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    /// scipy.stats.qmc.discrepancy's documented example.
    fn scipy_example() -> Design {
        let pts = [[1., 3.], [2., 6.], [3., 2.], [4., 5.], [5., 1.], [6., 4.]];
        let rows: Vec<Vec<f64>> = pts
            .iter()
            .map(|p| p.iter().map(|v| (v - 0.5) / 6.0).collect())
            .collect();
        Design::from_rows(&rows).unwrap()
    }

    #[test]
    fn matches_scipy_discrepancy_example() {
        let q = scipy_example().quality();
        let cd_ref = 0.008142039609053464;
        let dist_ref = 0.3726779962499649;
        assert!(
            (q.cd2 - cd_ref).abs() < 1e-15,
            "CD^2 {:.17}, scipy gives {cd_ref:.17}",
            q.cd2
        );
        assert!(
            (q.min_distance - dist_ref).abs() < 1e-15,
            "min distance {:.17}, expected {dist_ref:.17}",
            q.min_distance
        );
    }

    #[test]
    fn correlation_of_a_diagonal_and_an_antidiagonal() {
        let d = Design::from_rows(&[[0.1, 0.9, 0.5], [0.5, 0.5, 0.1], [0.9, 0.1, 0.9]]).unwrap();
        let q = d.quality();
        assert!(
            (q.max_abs_correlation - 1.0).abs() < 1e-12,
            "max |r| {}, columns 0 and 1 are perfectly anti-correlated",
            q.max_abs_correlation
        );
    }

    #[test]
    fn single_point_has_infinite_min_distance() {
        let q = Design::new(1, 3, vec![0.5; 3]).unwrap().quality();
        assert_eq!(q.min_distance, f64::INFINITY);
        // One centred point: (13/12)^3 - 2 + 1.
        let expected = (13.0f64 / 12.0).powi(3) - 1.0;
        assert!((q.cd2 - expected).abs() < 1e-14, "cd2 {}", q.cd2);
        assert_eq!(q.max_abs_correlation, 0.0);
    }

    /// The blocked, lane-wise computation against the definitions summed
    /// pair by pair, on a design of three blocks whose last block is not a
    /// multiple of the lanes.
    #[test]
    fn blocked_quality_equals_the_pairwise_definitions() {
        let (n, d) = (2 * QUALITY_BLOCK + 4 * LANES + 3, 5);
        let design = crate::design::random_design(n, d, 7).unwrap();
        let q = design.quality();
        // The pair sum compensated (Kahan), so that it is the accurate one.
        let (mut min_d2, mut pair_sum, mut carry, mut point_sum) = (f64::INFINITY, 0.0, 0.0, 0.0);
        for i in 0..n {
            let a = design.row(i);
            point_sum += a.iter().map(|&u| cd_point_factor(u)).product::<f64>();
            for j in 0..n {
                let b = design.row(j);
                let k = a.iter().zip(b).map(|(&u, &v)| cd_pair_factor(u, v));
                let y = k.product::<f64>() - carry;
                let t = pair_sum + y;
                carry = (t - pair_sum) - y;
                pair_sum = t;
                if j != i {
                    let d2: f64 = a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum();
                    min_d2 = min_d2.min(d2);
                }
            }
        }
        assert_eq!(q.min_distance, min_d2.sqrt());
        let cd2 = cd2_from_sums(n, d, point_sum, pair_sum);
        // CD^2 is a difference of terms near (13/12)^d = 1.49: rounding
        // shows against that scale, not against CD^2's own.
        assert!(
            (q.cd2 - cd2).abs() < 1e-13,
            "CD^2 {:.17e} blocked, {cd2:.17e} pair by pair",
            q.cd2
        );
    }
}
