//! [`Table`]: named, typed, nullable columns kept as plain vectors, so a
//! study can append rows, reorder them by sample id and convert to and
//! from a polars [`DataFrame`] without depending on polars' own row
//! operations. A frame built from a table is always one chunk, so the same
//! rows give the same Parquet bytes.

use super::Kind;
use crate::{FrameError, WriteOptions};
use polars::prelude::*;
use std::path::Path;

/// The values of one column.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Unsigned 64-bit integers (ids, counts).
    U64(Vec<Option<u64>>),
    /// Unsigned 32-bit integers.
    U32(Vec<Option<u32>>),
    /// Floats.
    F64(Vec<Option<f64>>),
    /// Flags.
    Bool(Vec<Option<bool>>),
    /// Text (no nulls: an empty string).
    Str(Vec<String>),
}

impl Values {
    /// An empty column of type `kind`.
    pub fn empty_of(kind: Kind) -> Values {
        match kind {
            Kind::F64 => Values::F64(Vec::new()),
            Kind::U64 => Values::U64(Vec::new()),
            Kind::U32 => Values::U32(Vec::new()),
            Kind::Bool => Values::Bool(Vec::new()),
            Kind::Str => Values::Str(Vec::new()),
        }
    }

    /// Appends a null (an empty string to a text column).
    pub fn push_null(&mut self) {
        match self {
            Values::U64(v) => v.push(None),
            Values::U32(v) => v.push(None),
            Values::F64(v) => v.push(None),
            Values::Bool(v) => v.push(None),
            Values::Str(v) => v.push(String::new()),
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::U64(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }
    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn reserve(&mut self, additional: usize) {
        match self {
            Values::U64(v) => v.reserve_exact(additional),
            Values::U32(v) => v.reserve_exact(additional),
            Values::F64(v) => v.reserve_exact(additional),
            Values::Bool(v) => v.reserve_exact(additional),
            Values::Str(v) => v.reserve_exact(additional),
        }
    }
    fn empty_like(&self) -> Values {
        match self {
            Values::U64(_) => Values::U64(Vec::new()),
            Values::U32(_) => Values::U32(Vec::new()),
            Values::F64(_) => Values::F64(Vec::new()),
            Values::Bool(_) => Values::Bool(Vec::new()),
            Values::Str(_) => Values::Str(Vec::new()),
        }
    }
    fn take(&self, idx: &[usize]) -> Values {
        match self {
            Values::U64(v) => Values::U64(idx.iter().map(|&i| v[i]).collect()),
            Values::U32(v) => Values::U32(idx.iter().map(|&i| v[i]).collect()),
            Values::F64(v) => Values::F64(idx.iter().map(|&i| v[i]).collect()),
            Values::Bool(v) => Values::Bool(idx.iter().map(|&i| v[i]).collect()),
            Values::Str(v) => Values::Str(idx.iter().map(|&i| v[i].clone()).collect()),
        }
    }
    /// Appends `other`'s values; false (nothing appended) for another type.
    pub fn append(&mut self, other: &Values) -> bool {
        match (self, other) {
            (Values::U64(a), Values::U64(b)) => a.extend_from_slice(b),
            (Values::U32(a), Values::U32(b)) => a.extend_from_slice(b),
            (Values::F64(a), Values::F64(b)) => a.extend_from_slice(b),
            (Values::Bool(a), Values::Bool(b)) => a.extend_from_slice(b),
            (Values::Str(a), Values::Str(b)) => a.extend_from_slice(b),
            _ => return false,
        }
        true
    }
}

/// Named, typed columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub names: Vec<String>,
    /// Column values, one per name.
    pub columns: Vec<Values>,
}

impl Table {
    /// No columns.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a column (all columns must end up the same length).
    pub fn push(&mut self, name: impl Into<String>, values: Values) {
        self.names.push(name.into());
        self.columns.push(values);
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.columns.first().map_or(0, Values::len)
    }

    /// The column `name`.
    pub fn get(&self, name: &str) -> Option<&Values> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| &self.columns[i])
    }

    /// A float column (nulls as NaN; integer columns converted).
    pub fn f64s(&self, name: &str) -> Option<Vec<f64>> {
        Some(match self.get(name)? {
            Values::F64(v) => v.iter().map(|x| x.unwrap_or(f64::NAN)).collect(),
            Values::U64(v) => v.iter().map(|x| x.map_or(f64::NAN, |x| x as f64)).collect(),
            Values::U32(v) => v.iter().map(|x| x.map_or(f64::NAN, f64::from)).collect(),
            _ => return None,
        })
    }

    /// A `u64` column (nulls as `u64::MAX`).
    pub fn u64s(&self, name: &str) -> Option<Vec<u64>> {
        match self.get(name)? {
            Values::U64(v) => Some(v.iter().map(|x| x.unwrap_or(u64::MAX)).collect()),
            _ => None,
        }
    }

    /// Only the columns named in `names` that the table has, in its order.
    pub fn select(&self, names: &[String]) -> Table {
        let mut t = Table::new();
        for (n, c) in self.names.iter().zip(&self.columns) {
            if names.contains(n) {
                t.push(n.clone(), c.clone());
            }
        }
        t
    }

    /// The rows `idx`, in that order.
    pub fn take(&self, idx: &[usize]) -> Table {
        Table {
            names: self.names.clone(),
            columns: self.columns.iter().map(|c| c.take(idx)).collect(),
        }
    }

    /// Room for `additional` more rows in every column (no reallocation
    /// while they are appended).
    pub fn reserve(&mut self, additional: usize) {
        self.columns.iter_mut().for_each(|c| c.reserve(additional));
    }

    /// An empty table with the same columns.
    pub fn empty_like(&self) -> Table {
        Table {
            names: self.names.clone(),
            columns: self.columns.iter().map(Values::empty_like).collect(),
        }
    }

    /// Append the rows of `other`, which must have the same columns.
    pub fn append(&mut self, other: &Table) -> Result<(), FrameError> {
        if self.names.is_empty() && self.columns.is_empty() {
            *self = other.clone();
            return Ok(());
        }
        if self.names != other.names {
            return Err(FrameError::AppendColumns {
                found: other.names.clone(),
                expected: self.names.clone(),
            });
        }
        for ((a, b), name) in self.columns.iter_mut().zip(&other.columns).zip(&self.names) {
            if !a.append(b) {
                return Err(FrameError::AppendType {
                    column: name.clone(),
                });
            }
        }
        Ok(())
    }

    /// As a single-chunk polars frame.
    pub fn to_frame(&self) -> Result<DataFrame, FrameError> {
        let h = self.height();
        let mut cols = Vec::with_capacity(self.names.len());
        for (n, v) in self.names.iter().zip(&self.columns) {
            if v.len() != h {
                return Err(FrameError::Length {
                    what: format!("column {n}"),
                    found: v.len(),
                    expected: h,
                });
            }
            let name: PlSmallStr = n.as_str().into();
            cols.push(match v {
                Values::U64(v) => Column::new(name, v),
                Values::U32(v) => Column::new(name, v),
                Values::F64(v) => Column::new(name, v),
                Values::Bool(v) => Column::new(name, v),
                Values::Str(v) => Column::new(name, v),
            });
        }
        DataFrame::new(h, cols).map_err(|source| FrameError::Assemble {
            table: "study",
            source,
        })
    }

    /// From a polars frame (u64, u32, f64, bool and string columns).
    pub fn from_frame(df: &DataFrame, file: &Path) -> Result<Table, FrameError> {
        let mut t = Table::new();
        for c in df.columns() {
            let name = c.name().to_string();
            let err = |message: String| FrameError::Column {
                file: file.to_path_buf(),
                column: name.clone(),
                message,
            };
            let s = c.as_materialized_series();
            let v = match s.dtype() {
                DataType::UInt64 => {
                    Values::U64(s.u64().map_err(|e| err(e.to_string()))?.iter().collect())
                }
                DataType::UInt32 => {
                    Values::U32(s.u32().map_err(|e| err(e.to_string()))?.iter().collect())
                }
                DataType::Float64 => {
                    Values::F64(s.f64().map_err(|e| err(e.to_string()))?.iter().collect())
                }
                DataType::Boolean => {
                    Values::Bool(s.bool().map_err(|e| err(e.to_string()))?.iter().collect())
                }
                DataType::String => Values::Str(
                    s.str()
                        .map_err(|e| err(e.to_string()))?
                        .iter()
                        .map(|x| x.unwrap_or("").to_string())
                        .collect(),
                ),
                other => return Err(err(format!("unexpected type {other}"))),
            };
            t.push(name, v);
        }
        Ok(t)
    }

    /// Write as Parquet, atomically.
    pub fn write_parquet(&self, path: &Path) -> Result<(), FrameError> {
        crate::write_parquet(&mut self.to_frame()?, path)
    }

    /// Write as Parquet with `opts` (e.g. a checksum sidecar).
    pub fn write_parquet_with(&self, path: &Path, opts: WriteOptions) -> Result<(), FrameError> {
        crate::write_parquet_with(&mut self.to_frame()?, path, opts)
    }

    /// Write as CSV, atomically.
    pub fn write_csv(&self, path: &Path) -> Result<(), FrameError> {
        crate::write_csv(&mut self.to_frame()?, path)
    }

    /// Read a Parquet file written by [`Table::write_parquet`].
    pub fn read_parquet(path: &Path) -> Result<Table, FrameError> {
        Table::from_frame(&crate::read_parquet(path)?, path)
    }

    /// Read only the columns `names` of a Parquet file (those it has, in
    /// its order): the other columns are not decoded.
    pub fn read_parquet_columns(path: &Path, names: &[String]) -> Result<Table, FrameError> {
        Table::from_frame(&crate::read_parquet_columns(path, names)?, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_round_trips_through_parquet_and_sorts() {
        let mut t = Table::new();
        t.push("sample_id", Values::U64(vec![Some(2), Some(0), Some(1)]));
        t.push("x", Values::F64(vec![Some(0.5), None, Some(1.5)]));
        t.push(
            "status",
            Values::Str(vec!["ok".into(), "failed".into(), "ok".into()]),
        );
        t.push("flag", Values::Bool(vec![Some(true), None, Some(false)]));
        t.push("n", Values::U32(vec![Some(1), None, Some(3)]));
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-study-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.parquet");
        t.write_parquet(&p).unwrap();
        let back = Table::read_parquet(&p).unwrap();
        assert_eq!(back, t);
        let sorted = t.take(&[1, 2, 0]);
        assert_eq!(sorted.u64s("sample_id").unwrap(), vec![0, 1, 2]);
        let mut both = t.clone();
        both.append(&sorted).unwrap();
        assert_eq!(both.height(), 6);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_projection_reads_only_the_named_columns() {
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-dense-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 1234;
        let y: Vec<Option<f64>> = (0..n).map(|i| (i % 7 != 0).then_some(i as f64)).collect();
        let mut t = Table::new();
        t.push("id", Values::U64((0..n as u64).map(Some).collect()));
        t.push(
            "x",
            Values::F64((0..n).map(|i| Some(i as f64 * 0.37)).collect()),
        );
        t.push("y", Values::F64(y));
        t.push(
            "flag",
            Values::Bool((0..n).map(|i| Some(i % 3 == 0)).collect()),
        );
        t.write_parquet(&dir.join("table.parquet")).unwrap();
        assert_eq!(Table::read_parquet(&dir.join("table.parquet")).unwrap(), t);
        let some = Table::read_parquet_columns(
            &dir.join("table.parquet"),
            &["flag".to_string(), "id".to_string(), "nope".to_string()],
        )
        .unwrap();
        assert_eq!(some, t.select(&["id".to_string(), "flag".to_string()]));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
