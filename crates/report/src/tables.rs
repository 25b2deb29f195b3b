//! Reading the stored tables: each reader turns a failure into a
//! [`ChartError`] that names the file, so the report can say what it could
//! not draw and why.

use crate::ChartError;
use broadside_frames::DataFrame;
use polars::prelude::DataType;
use std::path::Path;

/// A Parquet table, or why it could not be read.
pub fn parquet(path: &Path) -> Result<DataFrame, ChartError> {
    let file = || path.to_path_buf();
    if !path.exists() {
        return Err(ChartError::Missing { file: file() });
    }
    broadside_frames::read_parquet(path).map_err(|e| ChartError::UnreadableParquet {
        file: file(),
        source: crate::error::WithoutFile::of(&e, path),
    })
}

/// A JSON document, or why it could not be read.
pub fn json(path: &Path) -> Result<serde_json::Value, ChartError> {
    let file = || path.to_path_buf();
    let text = std::fs::read_to_string(path).map_err(|source| {
        if path.exists() {
            ChartError::UnreadableJson {
                file: file(),
                source,
            }
        } else {
            ChartError::Missing { file: file() }
        }
    })?;
    serde_json::from_str(&text).map_err(|source| ChartError::NotJson {
        file: file(),
        source,
    })
}

/// A numeric column as f64 (nulls as NaN), None if absent or not numeric.
pub fn f64s(df: &DataFrame, name: &str) -> Option<Vec<f64>> {
    let c = df.column(name).ok()?;
    if !(c.dtype().is_primitive_numeric() || c.dtype() == &DataType::Boolean) {
        return None;
    }
    broadside_frames::column_f64(df, name, Path::new("")).ok()
}

/// A string column (nulls as empty), None if absent.
pub fn strs(df: &DataFrame, name: &str) -> Option<Vec<String>> {
    let c = df.column(name).ok()?;
    let s = c.cast(&DataType::String).ok()?;
    let ca = s.str().ok()?.clone();
    Some(ca.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

/// A boolean column (nulls as false), None if absent.
pub fn bools(df: &DataFrame, name: &str) -> Option<Vec<bool>> {
    let c = df.column(name).ok()?;
    let ca = c.bool().ok()?.clone();
    Some(ca.iter().map(|v| v.unwrap_or(false)).collect())
}

/// The column names of a frame.
pub fn names(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// Median of the finite values (NaN if none).
pub fn median(v: &mut [f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Pearson's correlation coefficient of the pairs where both are finite.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let p: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x, *y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let n = p.len() as f64;
    if p.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (
        p.iter().map(|v| v.0).sum::<f64>() / n,
        p.iter().map(|v| v.1).sum::<f64>() / n,
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in p {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// The values of `v` at the rows where `rows` is true.
pub fn pick(v: &[f64], rows: &[bool]) -> Vec<f64> {
    v.iter()
        .zip(rows)
        .filter(|(_, k)| **k)
        .map(|(x, _)| *x)
        .collect()
}
