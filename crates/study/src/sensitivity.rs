//! Sensitivity of a scalar output to the factors: partial rank correlation
//! (PRCC) and standardised regression coefficients (SRC) from any design,
//! Sobol first-order and total indices from a Saltelli design, each with a
//! percentile bootstrap confidence interval.
//!
//! Failed runs are marked by a non-finite output (NaN). PRCC and SRC drop
//! such rows (rowwise: a row is used only if its output and all its factor
//! values are finite). The Sobol estimators work on tuples
//! `(A_j, B_j, A_B^(i)_j)`; a tuple is dropped for factor `i` only (pairwise)
//! if one of its three outputs is not finite, and that factor's variance is
//! taken over the same retained tuples.

use std::fmt;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::rng::Rng;
use crate::{Design, StudyError};

/// Settings of the bootstrap behind every confidence interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bootstrap {
    /// Number of resamples `B` (each draws the samples with replacement).
    pub resamples: usize,
    /// Coverage of the percentile interval, in (0, 1) (0.95 for 2.5 % to
    /// 97.5 %).
    pub confidence: f64,
    /// Seed of the resampling; the same seed gives the same intervals on
    /// any number of threads.
    pub seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self {
            resamples: 1000,
            confidence: 0.95,
            seed: 0,
        }
    }
}

impl Bootstrap {
    fn validate(&self) -> Result<(), StudyError> {
        if self.resamples == 0 {
            return Err(StudyError::InvalidOption {
                name: "resamples",
                value: "0".into(),
                expected: "at least 1 bootstrap resample",
            });
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(StudyError::InvalidOption {
                name: "confidence",
                value: self.confidence.to_string(),
                expected: "a coverage strictly between 0 and 1",
            });
        }
        Ok(())
    }

    /// Percentile interval of the finite replicates; NaN bounds when fewer
    /// than half of the replicates are finite.
    fn interval(&self, value: f64, mut replicates: Vec<f64>) -> Estimate {
        let total = replicates.len();
        replicates.retain(|v| v.is_finite());
        let (low, high) = if replicates.is_empty() || 2 * replicates.len() < total {
            (f64::NAN, f64::NAN)
        } else {
            replicates.sort_by(f64::total_cmp);
            let alpha = 1.0 - self.confidence;
            (
                quantile_sorted(&replicates, alpha / 2.0),
                quantile_sorted(&replicates, 1.0 - alpha / 2.0),
            )
        };
        Estimate::new(value, low, high)
    }
}

/// Linear-interpolation quantile (type 7) of sorted finite values.
fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// A point estimate with its bootstrap percentile interval (dimensionless,
/// like every index here).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The estimate from all usable samples.
    pub value: f64,
    /// Lower end of the confidence interval (NaN if the bootstrap failed).
    pub low: f64,
    /// Upper end of the confidence interval (NaN if the bootstrap failed).
    pub high: f64,
    /// `low <= 0 <= high`, or the interval is unknown: the index cannot be
    /// told apart from zero, and a negative `value` is noise, not an effect.
    /// Print such an index as "not distinguishable from 0".
    pub interval_contains_zero: bool,
}

impl Estimate {
    fn new(value: f64, low: f64, high: f64) -> Self {
        let known = low.is_finite() && high.is_finite();
        Self {
            value,
            low,
            high,
            interval_contains_zero: !known || (low <= 0.0 && high >= 0.0),
        }
    }

    /// Whether `v` lies in the interval `[low, high]`.
    pub fn interval_contains(&self, v: f64) -> bool {
        self.low <= v && v <= self.high
    }

    /// Width of the interval, `high - low`.
    pub fn interval_width(&self) -> f64 {
        self.high - self.low
    }
}

impl fmt::Display for Estimate {
    /// `0.314 [0.291, 0.338]`, with ` (interval contains 0)` appended when
    /// the index is not distinguishable from zero.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = f.precision().unwrap_or(3);
        write!(
            f,
            "{:.p$} [{:.p$}, {:.p$}]",
            self.value, self.low, self.high
        )?;
        if self.interval_contains_zero {
            write!(f, " (interval contains 0)")?;
        }
        Ok(())
    }
}

/// PRCC and SRC of the output with respect to one factor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FactorCorrelation {
    /// Index of the factor (column of the design).
    pub factor: usize,
    /// Partial rank correlation coefficient, in [-1, 1]: the correlation of
    /// the ranks of factor and output once the ranks of every other factor
    /// are regressed out. Measures monotone influence.
    pub prcc: Estimate,
    /// Standardised regression coefficient: the coefficient of the factor in
    /// the least-squares fit of the standardised output on the standardised
    /// factors (output standard deviations per factor standard deviation).
    /// Meaningful when [`CorrelationReport::r_squared`] is near 1.
    pub src: Estimate,
}

/// Result of [`correlation_sensitivity`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CorrelationReport {
    /// Rows used (finite output and factors).
    pub samples_used: usize,
    /// Rows dropped for a non-finite output or factor value.
    pub samples_dropped: usize,
    /// Coefficient of determination of the linear fit behind the SRC (the
    /// share of the output variance a linear model of the factors explains).
    pub r_squared: f64,
    /// The same for the rank-transformed fit behind the PRCC.
    pub rank_r_squared: f64,
    /// One entry per factor, in factor order.
    pub factors: Vec<FactorCorrelation>,
}

/// PRCC and SRC of output `y` (one value per row of `x`, NaN for a failed
/// run) with respect to each factor of `x` (factor values in any units), with
/// bootstrap intervals: the Poisson bootstrap (Hanley & MacGibbon 2006;
/// Chamandy et al. 2012), in which each replicate weighs the rows by
/// independent Poisson(1) counts, the streaming form of resampling them with
/// replacement, and fits the weighted correlation matrices of the values
/// and of the full sample's ranks. The study's analysis runs the same
/// estimator over rows read from scratch files, in memory that does not
/// grow with the rows.
///
/// Failed runs: a row is used only if its output and all its factor values
/// are finite (rowwise deletion); [`CorrelationReport::samples_dropped`]
/// counts the others.
///
/// Errors when `y` does not have one value per row, fewer than `d + 3` rows
/// are usable, a factor or the output is constant, or the factors are
/// linearly dependent (e.g. every width of a composition: drop one).
pub fn correlation_sensitivity(
    x: &Design,
    y: &[f64],
    bootstrap: &Bootstrap,
) -> Result<CorrelationReport, StudyError> {
    bootstrap.validate()?;
    if y.len() != x.n {
        return Err(StudyError::ShapeMismatch {
            what: "outputs (one per design row)",
            expected: x.n,
            found: y.len(),
        });
    }
    let d = x.d;
    let rows: Vec<usize> = (0..x.n)
        .filter(|&i| y[i].is_finite() && x.row(i).iter().all(|v| v.is_finite()))
        .collect();
    // Columns: factors 0..d, then the output.
    let cols: Vec<Vec<f64>> = (0..=d)
        .map(|j| {
            rows.iter()
                .map(|&i| if j < d { x.get(i, j) } else { y[i] })
                .collect()
        })
        .collect();
    correlation_sensitivity_columns(cols, x.n, bootstrap)
}

/// [`correlation_sensitivity`] of the usable rows already gathered by
/// column: `cols` holds the `d` factor columns, then the output, all finite
/// and of one length; `n` is the number of rows before the unusable ones
/// were dropped.
pub(crate) fn correlation_sensitivity_columns(
    cols: Vec<Vec<f64>>,
    n: usize,
    bootstrap: &Bootstrap,
) -> Result<CorrelationReport, StudyError> {
    let all: Vec<u32> = (0..cols[0].len() as u32).collect();
    let ranked: Vec<Vec<u32>> = cols.iter().map(|c| ranks2(c, &all)).collect();
    drop(all);
    let used = cols[0].len();
    let m = cols.len();
    let data = move |r: usize, values: &mut [f64], ranks: &mut [f64]| -> Result<(), StudyError> {
        for (j, c) in cols.iter().enumerate() {
            values[j] = c[r];
            ranks[j] = half(ranked[j][r]);
        }
        Ok(())
    };
    correlation_streamed(m, used, n, &data, bootstrap)
}

/// Rows per block of [`correlation_streamed`]'s bootstrap pass.
const CORRELATION_BLOCK: usize = 1024;

/// One pass's sums for a weighted correlation matrix of `m` columns: the
/// total weight, the weighted sums and the weighted cross-products (upper
/// triangle, row-major), of values centred on fixed shifts.
#[derive(Clone, Debug)]
struct Moments {
    m: usize,
    w: f64,
    sum: Vec<f64>,
    cross: Vec<f64>,
}

impl Moments {
    fn new(m: usize) -> Self {
        Moments {
            m,
            w: 0.0,
            sum: vec![0.0; m],
            cross: vec![0.0; m * (m + 1) / 2],
        }
    }

    fn add(&mut self, w: f64, z: &[f64]) {
        self.w += w;
        let mut k = 0;
        for a in 0..self.m {
            let wa = w * z[a];
            self.sum[a] += wa;
            for &zb in &z[a..self.m] {
                self.cross[k] += wa * zb;
                k += 1;
            }
        }
    }

    /// The correlation matrix (`m x m`, row-major); an error names a
    /// column without spread.
    fn correlation(&self) -> Result<Vec<f64>, StudyError> {
        let m = self.m;
        let mut cov = vec![0.0; m * m];
        let mut k = 0;
        for a in 0..m {
            for b in a..m {
                let c = self.cross[k] - self.sum[a] * self.sum[b] / self.w;
                cov[a * m + b] = c;
                cov[b * m + a] = c;
                k += 1;
            }
        }
        let sd: Vec<f64> = (0..m).map(|a| cov[a * m + a].max(0.0).sqrt()).collect();
        for (j, &s) in sd.iter().enumerate() {
            if s.is_nan() || s <= 0.0 {
                return Err(if j + 1 < m {
                    StudyError::ConstantFactor { factor: j }
                } else {
                    StudyError::ConstantOutput
                });
            }
        }
        for a in 0..m {
            for b in 0..m {
                cov[a * m + b] = if a == b {
                    1.0
                } else {
                    cov[a * m + b] / (sd[a] * sd[b])
                };
            }
        }
        Ok(cov)
    }
}

/// A Poisson(1) count from a uniform `u` in [0, 1) (inverse of the
/// distribution function).
fn poisson1(u: f64) -> u32 {
    let mut k = 0;
    let mut p = (-1.0f64).exp();
    let mut cdf = p;
    while u >= cdf && k < 30 {
        k += 1;
        p /= f64::from(k);
        cdf += p;
    }
    k
}

/// Row `r` of a correlation analysis into `values` and `ranks` (`m` each).
pub(crate) type RowSource<'a> =
    dyn Fn(usize, &mut [f64], &mut [f64]) -> Result<(), StudyError> + Sync + 'a;

/// PRCC and SRC of the last of `m = d + 1` columns on the others, from
/// `used` usable rows that `row(r, values, ranks)` gives one at a time
/// (the values, and their ranks among the usable rows), in passes over the
/// rows in order: memory does not grow with the rows.
///
/// The bootstrap is the Poisson bootstrap (Hanley & MacGibbon 2006; Chamandy
/// et al. 2012): replicate `b` weighs row `r` by an independent Poisson(1)
/// count drawn from `(seed, b, r)`, the streaming equivalent of resampling
/// the rows with replacement, and fits the weighted correlation matrices of
/// the values and of the full-sample ranks. Each replicate sums its rows in
/// order, so the intervals do not depend on the number of threads.
pub(crate) fn correlation_streamed(
    m: usize,
    used: usize,
    n: usize,
    row: &RowSource<'_>,
    bootstrap: &Bootstrap,
) -> Result<CorrelationReport, StudyError> {
    bootstrap.validate()?;
    let d = m - 1;
    if used < d + 3 {
        return Err(StudyError::TooFewSamples {
            usable: used,
            needed: d + 3,
        });
    }
    let (mut v, mut q) = (vec![0.0; m], vec![0.0; m]);
    // The shifts: the first row (a constant column is found by its zero
    // variance after the pass).
    row(0, &mut v, &mut q)?;
    let (v0, q0) = (v.clone(), q.clone());
    // One pass: the full sample's moments and every replicate's, a block of
    // rows at a time (the replicates in parallel over each block).
    let resamples = bootstrap.resamples;
    let keys: Vec<u64> = (0..resamples)
        .map(|b| Rng::stream(bootstrap.seed, b as u64).next_u64())
        .collect();
    let mut full = (Moments::new(m), Moments::new(m));
    let mut reps = vec![(Moments::new(m), Moments::new(m)); resamples];
    let mut block: Vec<f64> = Vec::with_capacity(2 * m * CORRELATION_BLOCK);
    let mut start = 0;
    while start < used {
        let end = (start + CORRELATION_BLOCK).min(used);
        block.clear();
        for r in start..end {
            row(r, &mut v, &mut q)?;
            v.iter_mut().zip(&v0).for_each(|(a, b)| *a -= b);
            q.iter_mut().zip(&q0).for_each(|(a, b)| *a -= b);
            full.0.add(1.0, &v);
            full.1.add(1.0, &q);
            block.extend_from_slice(&v);
            block.extend_from_slice(&q);
        }
        reps.par_iter_mut()
            .zip(keys.par_iter())
            .for_each(|((vals, ranks), &key)| {
                for (k, z) in block.chunks_exact(2 * m).enumerate() {
                    let mut h = key ^ ((start + k) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                    let u =
                        (crate::rng::splitmix64(&mut h) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                    let w = poisson1(u);
                    if w > 0 {
                        vals.add(f64::from(w), &z[..m]);
                        ranks.add(f64::from(w), &z[m..]);
                    }
                }
            });
        start = end;
    }
    let linear = regression_from_corr(m, &full.0.correlation()?)?;
    let rank = regression_from_corr(m, &full.1.correlation()?)?;
    let fit = |mo: &Moments, partial: bool| -> Vec<f64> {
        mo.correlation()
            .and_then(|c| regression_from_corr(m, &c))
            .map_or(
                vec![f64::NAN; d],
                |r| if partial { r.partial } else { r.src },
            )
    };
    let replicates: Vec<(Vec<f64>, Vec<f64>)> = reps
        .par_iter()
        .map(|(vals, ranks)| (fit(ranks, true), fit(vals, false)))
        .collect();
    let factors = (0..d)
        .map(|j| FactorCorrelation {
            factor: j,
            prcc: bootstrap.interval(rank.partial[j], replicates.iter().map(|r| r.0[j]).collect()),
            src: bootstrap.interval(linear.src[j], replicates.iter().map(|r| r.1[j]).collect()),
        })
        .collect();
    Ok(CorrelationReport {
        samples_used: used,
        samples_dropped: n - used,
        r_squared: linear.r_squared,
        rank_r_squared: rank.r_squared,
        factors,
    })
}

/// Standardised regression of the last column on the others.
struct Regression {
    /// Standardised coefficients, one per factor.
    src: Vec<f64>,
    /// Partial correlations of the output with each factor.
    partial: Vec<f64>,
    r_squared: f64,
}

/// [`regression_of`] of columns held as vectors.
#[cfg(test)]
fn regression(cols: &[Vec<f64>]) -> Result<Regression, StudyError> {
    regression_of(cols.len(), cols[0].len(), |j, k| cols[j][k])
}

/// Least squares of the standardised last column on the standardised other
/// columns (held as `at(j, k)`, column `j`, row `k`), through the correlation matrix: `C_xx beta = c_xy`,
/// `R^2 = beta . c_xy`, and the partial correlation of factor `i` is
/// `beta_i / sqrt(beta_i^2 + (1 - R^2) [C_xx^-1]_ii)` (the precision-matrix
/// formula, written so that it stays finite as `R^2 -> 1`). There are `m`
/// columns of `len` values, value `k` of column `j` being `at(j, k)`; every
/// sum runs over `k` in order.
#[cfg(test)]
fn regression_of(
    m: usize,
    len: usize,
    at: impl Fn(usize, usize) -> f64,
) -> Result<Regression, StudyError> {
    let mut mo = Moments::new(m);
    let mut z = vec![0.0; m];
    for k in 0..len {
        z.iter_mut().enumerate().for_each(|(j, v)| *v = at(j, k));
        mo.add(1.0, &z);
    }
    regression_from_corr(m, &mo.correlation()?)
}

/// [`Regression`] from the correlation matrix of the `m` columns
/// (`m x m`, row-major; the output last).
fn regression_from_corr(m: usize, corr: &[f64]) -> Result<Regression, StudyError> {
    let d = m - 1;
    let mut cxx = vec![0.0; d * d];
    for a in 0..d {
        for b in 0..d {
            cxx[a * d + b] = corr[a * m + b];
        }
    }
    let cxy: Vec<f64> = (0..d).map(|a| corr[a * m + d]).collect();
    let l = cholesky(&cxx, d)?;
    let beta = cholesky_solve(&l, d, &cxy);
    let r_squared = beta.iter().zip(&cxy).map(|(b, c)| b * c).sum::<f64>();
    let mut partial = Vec::with_capacity(d);
    let mut e = vec![0.0; d];
    for i in 0..d {
        e.fill(0.0);
        e[i] = 1.0;
        let inv_ii = cholesky_solve(&l, d, &e)[i];
        let resid = (1.0 - r_squared).max(0.0);
        let den = (beta[i] * beta[i] + resid * inv_ii).sqrt();
        partial.push(if den > 0.0 { beta[i] / den } else { 0.0 });
    }
    Ok(Regression {
        src: beta,
        partial,
        r_squared,
    })
}

/// Lower Cholesky factor of a symmetric `d x d` matrix with unit diagonal;
/// a pivot below 1e-10 means linearly dependent columns.
fn cholesky(a: &[f64], d: usize) -> Result<Vec<f64>, StudyError> {
    let mut l = vec![0.0; d * d];
    for j in 0..d {
        let mut s = a[j * d + j];
        for k in 0..j {
            s -= l[j * d + k] * l[j * d + k];
        }
        if s.is_nan() || s <= 1e-10 {
            return Err(StudyError::CollinearFactors {
                factor: j,
                pivot: s,
            });
        }
        let ljj = s.sqrt();
        l[j * d + j] = ljj;
        for i in j + 1..d {
            let mut s = a[i * d + j];
            for k in 0..j {
                s -= l[i * d + k] * l[j * d + k];
            }
            l[i * d + j] = s / ljj;
        }
    }
    Ok(l)
}

/// Solves `L L^T x = b`.
fn cholesky_solve(l: &[f64], d: usize, b: &[f64]) -> Vec<f64> {
    let mut y = b.to_vec();
    for i in 0..d {
        for k in 0..i {
            y[i] -= l[i * d + k] * y[k];
        }
        y[i] /= l[i * d + i];
    }
    for i in (0..d).rev() {
        for k in i + 1..d {
            y[i] -= l[k * d + i] * y[k];
        }
        y[i] /= l[i * d + i];
    }
    y
}

/// Ranks 1..n, ties sharing their average rank.
#[cfg(test)]
fn ranks(v: &[f64]) -> Vec<f64> {
    let all: Vec<u32> = (0..v.len() as u32).collect();
    ranks2(v, &all).into_iter().map(half).collect()
}

/// Twice the ranks (1..n, ties sharing their average) of the values
/// `v[pick[k]]`, `k = 0..pick.len()`: twice an average rank is a whole
/// number, so 4 bytes hold it exactly.
fn ranks2(v: &[f64], pick: &[u32]) -> Vec<u32> {
    let at = |k: u32| v[pick[k as usize] as usize];
    let mut order: Vec<u32> = (0..pick.len() as u32).collect();
    // Tied values share their rank, so their order among themselves does not matter.
    order.sort_unstable_by(|&a, &b| at(a).total_cmp(&at(b)));
    let mut r = vec![0; pick.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && at(order[end]) == at(order[start]) {
            end += 1;
        }
        // Positions start..end (0-based) share ranks start+1..=end.
        let twice = (start + end + 1) as u32;
        for &k in &order[start..end] {
            r[k as usize] = twice;
        }
        start = end;
    }
    r
}

/// A rank from [`ranks2`]'s twice the rank (exactly the average rank).
fn half(twice: u32) -> f64 {
    f64::from(twice) / 2.0
}

/// First-order and total Sobol indices of one factor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SobolIndex {
    /// Index of the factor.
    pub factor: usize,
    /// First-order index `S_i = V[E(Y | X_i)] / V(Y)`: the share of the
    /// output variance due to the factor alone (Saltelli et al. 2010
    /// estimator).
    pub first_order: Estimate,
    /// Total index `S_Ti = E[V(Y | X_~i)] / V(Y)`: the share including all
    /// interactions of the factor (Jansen 1999 estimator).
    pub total: Estimate,
    /// Base samples `j` whose tuple `(A_j, B_j, A_B^(i)_j)` was all finite.
    pub samples_used: usize,
}

/// Result of [`sobol_indices`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SobolReport {
    /// Points per base matrix (`N`).
    pub n_base: usize,
    /// Variance of the finite outputs of `A` and `B` together (population
    /// variance, in squared output units).
    pub variance: f64,
    /// One entry per factor, in factor order.
    pub factors: Vec<SobolIndex>,
}

/// Sobol first-order and total indices from the outputs `y` of a
/// [`SaltelliDesign`](crate::SaltelliDesign) with `n_base` points per base
/// matrix and `d` factors: `y` has `n_base * (d + 2)` values in the design's
/// row order (block `A`, block `B`, then `A_B^(0)`, ..., `A_B^(d-1)`), NaN
/// for a failed run.
///
/// With `f_A`, `f_B`, `f_ABi` the outputs of matching rows and `V` the
/// variance of `f_A` and `f_B` pooled:
/// `S_i = mean((f_B - m) (f_ABi - f_A)) / V` (Saltelli et al. 2010, table 2
/// b, with `f_B` centred on the mean output `m`, which keeps the estimator
/// unbiased and makes it insensitive to the output's offset) and
/// `S_Ti = mean((f_A - f_ABi)^2) / (2 V)` (Jansen). Intervals resample the
/// base index `j` with replacement.
///
/// Failed runs: the estimators work on tuples `(A_j, B_j, A_B^(i)_j)`; a
/// tuple is dropped for factor `i` only (pairwise deletion) when one of its
/// three outputs is not finite, and that factor's estimate, variance
/// included, uses the retained tuples ([`SobolIndex::samples_used`]).
///
/// Errors when `y` has the wrong length, a factor has fewer than 2 usable
/// tuples, or the output is constant.
pub fn sobol_indices(
    n_base: usize,
    d: usize,
    y: &[f64],
    bootstrap: &Bootstrap,
) -> Result<SobolReport, StudyError> {
    bootstrap.validate()?;
    if n_base == 0 {
        return Err(StudyError::ZeroSamples);
    }
    if d == 0 {
        return Err(StudyError::ZeroDimensions);
    }
    let expected = n_base * (d + 2);
    if y.len() != expected {
        return Err(StudyError::ShapeMismatch {
            what: "Saltelli outputs (n_base * (d + 2))",
            expected,
            found: y.len(),
        });
    }
    let fa = &y[..n_base];
    let fb = &y[n_base..2 * n_base];
    let fab = |i: usize| &y[(2 + i) * n_base..(3 + i) * n_base];

    let all: Vec<usize> = (0..n_base).collect();
    let mut variance_values: Vec<f64> = fa.iter().chain(fb).copied().collect();
    variance_values.retain(|v| v.is_finite());
    let variance = population_variance(&variance_values);
    let mut point = Vec::with_capacity(d);
    for i in 0..d {
        let (s1, st, used) = sobol_estimate(fa, fb, fab(i), &all);
        if used < 2 {
            return Err(StudyError::TooFewSamples {
                usable: used,
                needed: 2,
            });
        }
        if !(s1.is_finite() && st.is_finite()) {
            return Err(StudyError::ConstantOutput);
        }
        point.push((s1, st, used));
    }

    let replicates: Vec<Vec<(f64, f64)>> = (0..bootstrap.resamples)
        .into_par_iter()
        .map(|b| {
            let mut rng = Rng::stream(bootstrap.seed, b as u64);
            let pick: Vec<usize> = (0..n_base).map(|_| rng.below(n_base)).collect();
            (0..d)
                .map(|i| {
                    let (s1, st, _) = sobol_estimate(fa, fb, fab(i), &pick);
                    (s1, st)
                })
                .collect()
        })
        .collect();
    let factors = (0..d)
        .map(|i| SobolIndex {
            factor: i,
            first_order: bootstrap
                .interval(point[i].0, replicates.iter().map(|r| r[i].0).collect()),
            total: bootstrap.interval(point[i].1, replicates.iter().map(|r| r[i].1).collect()),
            samples_used: point[i].2,
        })
        .collect();
    Ok(SobolReport {
        n_base,
        variance,
        factors,
    })
}

fn population_variance(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n
}

/// `(S_i, S_Ti, tuples used)` over base indices `pick` (with repeats),
/// dropping tuples with a non-finite output. NaN indices when the variance
/// vanishes. `f_B` enters the first-order sum centred on the mean output,
/// which leaves its expectation unchanged (`E[f_ABi - f_A] = 0`) and cuts
/// its variance when the output has a large mean.
fn sobol_estimate(fa: &[f64], fb: &[f64], fab: &[f64], pick: &[usize]) -> (f64, f64, usize) {
    let usable = |j: usize| fa[j].is_finite() && fb[j].is_finite() && fab[j].is_finite();
    let (mut n, mut sum) = (0usize, 0.0);
    for &j in pick {
        if usable(j) {
            n += 1;
            sum += fa[j] + fb[j];
        }
    }
    if n == 0 {
        return (f64::NAN, f64::NAN, 0);
    }
    let mean = sum / (2 * n) as f64;
    let (mut sq, mut first, mut total) = (0.0, 0.0, 0.0);
    for &j in pick {
        if !usable(j) {
            continue;
        }
        let (a, b, ab) = (fa[j] - mean, fb[j] - mean, fab[j] - mean);
        sq += a * a + b * b;
        first += b * (ab - a);
        total += (a - ab) * (a - ab);
    }
    let var = sq / (2 * n) as f64;
    if var.is_nan() || var <= 0.0 {
        return (f64::NAN, f64::NAN, n);
    }
    let nf = n as f64;
    (first / nf / var, total / (2.0 * nf) / var, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 2.0, 1.0]), vec![4.0, 1.5, 3.0, 1.5]);
    }

    #[test]
    fn quantile_interpolates() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&v, 0.5), 2.0);
        assert_eq!(quantile_sorted(&v, 0.125), 0.5);
        assert_eq!(quantile_sorted(&v, 1.0), 4.0);
    }

    #[test]
    fn estimate_flags_zero_and_displays_it() {
        let e = Estimate::new(-0.01, -0.03, 0.02);
        assert!(e.interval_contains_zero);
        assert_eq!(
            format!("{e}"),
            "-0.010 [-0.030, 0.020] (interval contains 0)"
        );
        let e = Estimate::new(0.5, 0.4, 0.6);
        assert!(!e.interval_contains_zero);
        assert_eq!(format!("{e:.2}"), "0.50 [0.40, 0.60]");
        assert!(Estimate::new(0.5, f64::NAN, f64::NAN).interval_contains_zero);
    }

    #[test]
    fn regression_recovers_exact_coefficients() {
        // y = 2 a - b on a small design: R^2 = 1 and partial correlations +-1.
        let a = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let b = vec![1.0, 0.0, 3.0, 2.0, 5.0, 4.0];
        let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| 2.0 * a - b).collect();
        let r = regression(&[a.clone(), b.clone(), y.clone()]).unwrap();
        assert!((r.r_squared - 1.0).abs() < 1e-12, "R^2 {}", r.r_squared);
        assert!((r.partial[0] - 1.0).abs() < 1e-9, "partial {:?}", r.partial);
        assert!((r.partial[1] + 1.0).abs() < 1e-9, "partial {:?}", r.partial);
        let sd = |v: &[f64]| population_variance(v).sqrt();
        let expected = 2.0 * sd(&a) / sd(&y);
        assert!((r.src[0] - expected).abs() < 1e-12, "src {:?}", r.src);
    }

    #[test]
    fn collinear_factors_are_an_error() {
        let a = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b: Vec<f64> = a.iter().map(|v| 10.0 - v).collect();
        let y = vec![1.0, 3.0, 2.0, 5.0, 4.0, 7.0, 6.0];
        assert!(matches!(
            regression(&[a, b, y]),
            Err(StudyError::CollinearFactors { factor: 1, .. })
        ));
    }
}
