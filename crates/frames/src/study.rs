//! The study tables, their schema in one place: `design.parquet`,
//! `runs.parquet` (the design columns, then the metrics of
//! [`metric_columns`]), `ranking.parquet` and `sensitivity.parquet`.
//!
//! A [`Table`] is a list of named, typed, nullable columns kept as plain
//! vectors, so a study can append rows, reorder them by sample id and
//! convert to and from a polars [`DataFrame`] without depending on polars'
//! own row operations. A frame built from a table is always one chunk, so
//! the same rows give the same Parquet bytes.

use crate::FrameError;
use broadside_core::Metrics;
use polars::prelude::*;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The values of one column.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    U64(Vec<Option<u64>>),
    U32(Vec<Option<u32>>),
    F64(Vec<Option<f64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<String>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::U64(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }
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
    fn append(&mut self, other: &Values) -> bool {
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
    pub names: Vec<String>,
    pub columns: Vec<Values>,
}

impl Table {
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
            return Err(FrameError::Build(format!(
                "appending a table with columns {:?} to one with {:?}",
                other.names, self.names
            )));
        }
        for (a, b) in self.columns.iter_mut().zip(&other.columns) {
            if !a.append(b) {
                return Err(FrameError::Build(
                    "appending a column of another type".into(),
                ));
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
                return Err(FrameError::Build(format!(
                    "column {n} has {} rows, expected {h}",
                    v.len()
                )));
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
        DataFrame::new(h, cols).map_err(|e| FrameError::Build(e.to_string()))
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

/// A table built straight into polars' compact columns (8 bytes a number,
/// a bit a flag) instead of a [`Table`]'s options (16 bytes a number):
/// for the tables with a row per sample or layout, written once. The same
/// rows give the same Parquet bytes as [`Table::write_parquet`].
#[derive(Debug, Default)]
pub struct Frame {
    columns: Vec<Column>,
}

impl Frame {
    pub fn new() -> Self {
        Self::default()
    }

    /// A float column without nulls.
    pub fn f64(&mut self, name: &str, v: Vec<f64>) {
        self.columns.push(Column::new(name.into(), v));
    }

    /// A float column, `None` for a null.
    pub fn opt_f64(&mut self, name: &str, v: impl IntoIterator<Item = Option<f64>>) {
        let ca: Float64Chunked = v.into_iter().collect();
        self.columns.push(ca.with_name(name.into()).into_column());
    }

    pub fn u64(&mut self, name: &str, v: Vec<u64>) {
        self.columns.push(Column::new(name.into(), v));
    }

    pub fn bool(&mut self, name: &str, v: Vec<bool>) {
        self.columns.push(Column::new(name.into(), v));
    }

    /// The polars frame (one chunk); the columns must have equal lengths.
    pub fn finish(self) -> Result<DataFrame, FrameError> {
        let h = self.columns.first().map_or(0, |c| c.len());
        if let Some(c) = self.columns.iter().find(|c| c.len() != h) {
            return Err(FrameError::Build(format!(
                "column {} has {} rows, expected {h}",
                c.name(),
                c.len()
            )));
        }
        DataFrame::new(h, self.columns).map_err(|e| FrameError::Build(e.to_string()))
    }

    /// Write as Parquet, atomically.
    pub fn write_parquet(self, path: &Path) -> Result<(), FrameError> {
        crate::write_parquet(&mut self.finish()?, path)
    }
}

/// Rows per row group of a [`TableWriter`]: fixed, so that a file's bytes
/// depend on its rows only, not on how they were handed over. The size
/// trades the row group in memory (about 0.7 KB a row for the 85 columns
/// of a TZ1 runs table) against what polars' writer keeps of every row
/// group until the footer (about 3 KB a column: each column chunk's page
/// specs sit in a vector of room for four): at 500 rows that was 0.5 KB a
/// run, at 2,000 it is 0.13 KB.
pub const ROW_GROUP_ROWS: usize = 2000;

/// Writes a table to Parquet a batch at a time, so that a table larger than
/// memory can be written: rows are buffered and written in row groups of
/// [`ROW_GROUP_ROWS`]; the file appears (atomically, by rename) at
/// [`TableWriter::finish`].
pub struct TableWriter {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<polars::io::parquet::write::BatchedWriter<File>>,
    /// Rows not yet written, as polars columns (8 bytes a value, not a
    /// table's 16): less than a row group plus the last batch.
    buf: Option<DataFrame>,
    rows: usize,
}

impl TableWriter {
    /// Starts `path` (nothing is there until `finish`).
    pub fn create(path: &Path) -> Self {
        TableWriter {
            path: path.to_path_buf(),
            tmp: crate::tmp_path(path),
            writer: None,
            buf: None,
            rows: 0,
        }
    }

    fn polars_err(&self, e: PolarsError) -> FrameError {
        FrameError::Polars {
            file: self.path.clone(),
            message: e.to_string(),
        }
    }

    /// Writes `df` (one chunk) as one row group.
    fn emit(&mut self, df: &DataFrame) -> Result<(), FrameError> {
        if self.writer.is_none() {
            let file = File::create(&self.tmp).map_err(|source| FrameError::Io {
                file: self.tmp.clone(),
                source,
            })?;
            let w = ParquetWriter::new(file)
                .with_compression(ParquetCompression::Zstd(None))
                .batched(df.schema())
                .map_err(|e| self.polars_err(e))?;
            self.writer = Some(w);
        }
        let w = self.writer.as_mut().expect("opened above");
        w.write_batch(df).map_err(|e| FrameError::Polars {
            file: self.path.clone(),
            message: e.to_string(),
        })?;
        self.rows += df.height();
        Ok(())
    }

    /// Adds rows (the columns of every call must agree).
    pub fn write(&mut self, t: &Table) -> Result<(), FrameError> {
        let df = t.to_frame()?;
        match &mut self.buf {
            None => self.buf = Some(df),
            Some(b) => {
                b.vstack_mut_owned(df).map_err(|e| FrameError::Polars {
                    file: self.path.clone(),
                    message: e.to_string(),
                })?;
            }
        }
        while let Some(b) = self.buf.take_if(|b| b.height() >= ROW_GROUP_ROWS) {
            let mut head = b.slice(0, ROW_GROUP_ROWS);
            let rest = b.slice(ROW_GROUP_ROWS as i64, b.height() - ROW_GROUP_ROWS);
            drop(b);
            // One chunk, so that the row group's bytes depend on its rows only.
            head.rechunk_mut();
            self.emit(&head)?;
            drop(head);
            self.buf = Some(rest);
        }
        Ok(())
    }

    /// Writes what is buffered and the footer, and moves the file into
    /// place; returns the number of rows. A table that received no rows is
    /// written with `empty`'s columns.
    pub fn finish(mut self, empty: &Table) -> Result<usize, FrameError> {
        let rest = self.buf.take();
        match rest {
            Some(mut df) if df.height() > 0 => {
                df.rechunk_mut();
                self.emit(&df)?;
            }
            _ if self.writer.is_none() => {
                let df = match rest {
                    Some(df) => df,
                    None => empty.to_frame()?,
                };
                self.emit(&df)?;
            }
            _ => {}
        }
        let w = self.writer.take().expect("emitted above");
        w.finish().map_err(|e| self.polars_err(e))?;
        drop(w);
        std::fs::rename(&self.tmp, &self.path).map_err(|source| FrameError::Io {
            file: self.path.clone(),
            source,
        })?;
        Ok(self.rows)
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        // An unfinished file (an error on the way) leaves no temporary behind.
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The type of a column of the runs table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64,
    U64,
    U32,
    Bool,
    Str,
}

/// Times after first contact of the contour columns [s] and their name tags.
pub const CONTOUR_TIMES: [(f64, &str); 4] = [
    (0.02, "20ms"),
    (0.04, "40ms"),
    (0.06, "60ms"),
    (0.08, "80ms"),
];

/// The metric columns of `runs.parquet` after the design columns, in order,
/// for a struck car with `b_zones` zones. Units are in the names.
pub fn metric_columns(b_zones: usize) -> Vec<(String, Kind)> {
    let mut c: Vec<(String, Kind)> =
        vec![("status".into(), Kind::Str), ("message".into(), Kind::Str)];
    for n in [
        "hip_impact_velocity_mps",
        "hip_impact_time_s",
        "time_to_200mm_s",
        "max_zone_time_to_200mm_s",
        "contact_duration_s",
        "delta_v_a_mps",
        "delta_v_b_mps",
        "peak_contact_force_n",
        "energy_absorbed_j",
        "kinetic_energy_lost_j",
        "peak_station_intrusion_m",
    ] {
        c.push((n.into(), Kind::F64));
    }
    c.push(("depth_reached".into(), Kind::Bool));
    c.push(("warnings".into(), Kind::U32));
    c.push(("rhs_evaluations".into(), Kind::U64));
    c.push(("steps".into(), Kind::U64));
    for j in 1..=b_zones {
        for n in [
            "peak_intrusion_m",
            "residual_intrusion_m",
            "energy_j",
            "intrusion_eoc_m",
        ] {
            c.push((format!("b_zone{j}_{n}"), Kind::F64));
        }
        for (_, tag) in CONTOUR_TIMES {
            c.push((format!("b_zone{j}_intrusion_{tag}_m"), Kind::F64));
        }
    }
    c
}

/// The outcome of one run: metrics, or the reason it failed.
pub type RunResult<'a> = Result<&'a Metrics, &'a str>;

/// Builds the metric columns of a runs table row by row.
#[derive(Clone, Debug)]
pub struct MetricColumns {
    b_zones: usize,
    table: Table,
}

impl MetricColumns {
    pub fn new(b_zones: usize) -> Self {
        let mut table = Table::new();
        for (n, k) in metric_columns(b_zones) {
            table.push(
                n,
                match k {
                    Kind::F64 => Values::F64(Vec::new()),
                    Kind::U64 => Values::U64(Vec::new()),
                    Kind::U32 => Values::U32(Vec::new()),
                    Kind::Bool => Values::Bool(Vec::new()),
                    Kind::Str => Values::Str(Vec::new()),
                },
            );
        }
        Self { b_zones, table }
    }

    /// Append one run. A failed run has status "failed", its reason as the
    /// message and nulls elsewhere; an ok run's message lists its warnings.
    pub fn push(&mut self, run: RunResult<'_>) {
        let nb = self.b_zones;
        let mut vals: Vec<Cell> = Vec::with_capacity(self.table.names.len());
        match run {
            Err(reason) => {
                vals.push(Cell::S("failed".into()));
                vals.push(Cell::S(reason.to_string()));
                for _ in 0..11 {
                    vals.push(Cell::F(None));
                }
                vals.extend([
                    Cell::B(None),
                    Cell::U32(None),
                    Cell::U64(None),
                    Cell::U64(None),
                ]);
                for _ in 0..nb * (4 + CONTOUR_TIMES.len()) {
                    vals.push(Cell::F(None));
                }
            }
            Ok(m) => {
                vals.push(Cell::S("ok".into()));
                vals.push(Cell::S(m.warnings.join("; ")));
                for v in [
                    m.hip_impact_velocity_mps,
                    m.hip_impact_time_s,
                    m.time_to_200mm_s,
                    m.max_zone_time_to_200mm_s,
                    m.contact_duration_s,
                    Some(m.delta_v_a_mps),
                    Some(m.delta_v_b_mps),
                    Some(m.peak_contact_force_n),
                    Some(m.energy_absorbed_j),
                    Some(m.kinetic_energy_lost_j),
                    Some(m.peak_station_intrusion_m),
                ] {
                    vals.push(Cell::F(v));
                }
                vals.push(Cell::B(Some(m.zones.iter().any(|z| z.depth_reached))));
                vals.push(Cell::U32(Some(m.warnings.len() as u32)));
                vals.push(Cell::U64(Some(m.rhs_evaluations)));
                vals.push(Cell::U64(Some(m.steps)));
                for j in 0..nb {
                    let z = m.zones.get(j);
                    vals.push(Cell::F(z.map(|z| z.peak_intrusion_m)));
                    vals.push(Cell::F(z.map(|z| z.residual_intrusion_m)));
                    vals.push(Cell::F(z.map(|z| z.energy_j)));
                    vals.push(Cell::F(m.contour_end_of_compression_m.get(j).copied()));
                    for (t, _) in CONTOUR_TIMES {
                        let k = m.contour_times_s.iter().position(|&s| (s - t).abs() < 1e-9);
                        vals.push(Cell::F(
                            k.and_then(|k| m.contours_m.get(k))
                                .and_then(|c| c.get(j).copied()),
                        ));
                    }
                }
            }
        }
        for (col, v) in self.table.columns.iter_mut().zip(vals) {
            match (col, v) {
                (Values::F64(c), Cell::F(x)) => c.push(x),
                (Values::U64(c), Cell::U64(x)) => c.push(x),
                (Values::U32(c), Cell::U32(x)) => c.push(x),
                (Values::Bool(c), Cell::B(x)) => c.push(x),
                (Values::Str(c), Cell::S(x)) => c.push(x),
                _ => unreachable!("metric cells follow metric_columns"),
            }
        }
    }

    /// The columns built so far.
    pub fn finish(self) -> Table {
        self.table
    }
}

enum Cell {
    F(Option<f64>),
    U64(Option<u64>),
    U32(Option<u32>),
    B(Option<bool>),
    S(String),
}

/// Columns of `sensitivity.parquet`.
pub const SENSITIVITY_COLUMNS: [&str; 7] = [
    "output",
    "factor",
    "measure",
    "value",
    "low",
    "high",
    "contains_zero",
];

/// Leading columns of `ranking.parquet` (the layout's factor columns follow).
pub const RANKING_COLUMNS: [&str; 5] = [
    "rank",
    "layout_id",
    "objective_mps",
    "constraints_met",
    "cost",
];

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

    fn rows(lo: u64, hi: u64) -> Table {
        let mut t = Table::new();
        t.push("sample_id", Values::U64((lo..hi).map(Some).collect()));
        t.push(
            "x_m",
            Values::F64((lo..hi).map(|i| Some(i as f64 * 0.25)).collect()),
        );
        t.push(
            "status",
            Values::Str((lo..hi).map(|i| format!("ok{i}")).collect()),
        );
        t
    }

    #[test]
    fn table_writer_bytes_depend_on_the_rows_not_the_batches() {
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-writer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 2 * ROW_GROUP_ROWS as u64 + 37;
        let write = |name: &str, cuts: &[u64]| {
            let p = dir.join(name);
            let mut w = TableWriter::create(&p);
            let mut lo = 0;
            for &hi in cuts.iter().chain([n].iter()) {
                w.write(&rows(lo, hi)).unwrap();
                lo = hi;
            }
            assert_eq!(w.finish(&rows(0, 0)).unwrap(), n as usize);
            std::fs::read(&p).unwrap()
        };
        let one = write("one.parquet", &[]);
        let many = write("many.parquet", &[1, 7, 499, 500, 501, 999, 1000, 1030]);
        assert_eq!(one, many, "same rows, other batches: same file");
        let back = Table::read_parquet(&dir.join("many.parquet")).unwrap();
        assert_eq!(back, rows(0, n));
        // No rows: the template's columns, and nothing left behind.
        let p = dir.join("empty.parquet");
        assert_eq!(TableWriter::create(&p).finish(&rows(0, 0)).unwrap(), 0);
        assert_eq!(Table::read_parquet(&p).unwrap().names, rows(0, 0).names);
        // An unfinished writer leaves no temporary file.
        let mut w = TableWriter::create(&dir.join("dropped.parquet"));
        w.write(&rows(0, n)).unwrap();
        drop(w);
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter(|f| f.starts_with("dropped"))
            .collect();
        assert!(left.is_empty(), "left behind: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_frame_writes_the_bytes_of_the_same_table() {
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-dense-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 1234;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.37).collect();
        let y: Vec<Option<f64>> = (0..n).map(|i| (i % 7 != 0).then_some(i as f64)).collect();
        let id: Vec<u64> = (0..n as u64).collect();
        let flag: Vec<bool> = (0..n).map(|i| i % 3 == 0).collect();
        let mut t = Table::new();
        t.push("id", Values::U64(id.iter().map(|&v| Some(v)).collect()));
        t.push("x", Values::F64(x.iter().map(|&v| Some(v)).collect()));
        t.push("y", Values::F64(y.clone()));
        t.push(
            "flag",
            Values::Bool(flag.iter().map(|&v| Some(v)).collect()),
        );
        t.write_parquet(&dir.join("table.parquet")).unwrap();
        let mut f = Frame::new();
        f.u64("id", id);
        f.f64("x", x);
        f.opt_f64("y", y);
        f.bool("flag", flag);
        f.write_parquet(&dir.join("frame.parquet")).unwrap();
        assert_eq!(
            std::fs::read(dir.join("table.parquet")).unwrap(),
            std::fs::read(dir.join("frame.parquet")).unwrap()
        );
        let some = Table::read_parquet_columns(
            &dir.join("frame.parquet"),
            &["flag".to_string(), "id".to_string(), "nope".to_string()],
        )
        .unwrap();
        assert_eq!(some, t.select(&["id".to_string(), "flag".to_string()]));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn metric_schema_names_the_zone_columns() {
        let c = metric_columns(7);
        let names: Vec<&str> = c.iter().map(|c| c.0.as_str()).collect();
        for n in [
            "status",
            "hip_impact_velocity_mps",
            "depth_reached",
            "b_zone7_intrusion_80ms_m",
            "b_zone1_intrusion_eoc_m",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let mut m = MetricColumns::new(7);
        m.push(Err("step size collapsed"));
        let t = m.finish();
        assert_eq!(t.height(), 1);
        assert_eq!(t.names.len(), c.len());
    }
}
