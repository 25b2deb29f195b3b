//! A Parquet table written a column of a row group at a time
//! ([`write_columns`]): memory holds one column of one row group and its
//! encoded pages, never a row group.

use super::{Kind, Table, Values};
use crate::{FrameError, WriteOptions, with_tmp};
use polars::prelude::*;
use std::path::Path;

/// Rows per row group of the tables written a column at a time
/// ([`write_columns`], [`write_merged`]): fixed, so that a file's bytes
/// depend on its rows only. The size trades what one row group costs while
/// it is assembled and encoded against what polars' writer keeps of every
/// row group until it writes the footer (about 3 KB per column chunk, 63
/// bytes a run for the 85-column runs table at this size). Measured on the
/// merge and analysis of tz1-variations (zone pairs, -j 2, `/usr/bin/time
/// -v` of a resume): at 32,768 rows a group cost about 3 KB a row while
/// its text columns were written (51 MB at 10,000 runs, 128 MB for a whole
/// 100,000-run study); at 4,096 rows 40.0 MB at 10,000 runs and 48.0 MB at
/// 100,000, the rest of that growth the footer.
pub const MERGE_GROUP_ROWS: usize = 4096;

/// Produces column `c` of rows `rows` of a table written by
/// [`write_columns`].
pub trait ColumnSource: Send + Sync + 'static {
    /// Column `c`'s values in rows `rows`.
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> Result<Values, FrameError>;
}

/// A [`ColumnSource`] as polars columns.
pub(super) trait RawSource: Send + Sync + 'static {
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> PolarsResult<Column>;
}

/// A [`ColumnSource`] as a [`RawSource`], keeping its first error.
struct FromValues {
    source: std::sync::Arc<dyn ColumnSource>,
    error: std::sync::Mutex<Option<FrameError>>,
}

impl RawSource for FromValues {
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> PolarsResult<Column> {
        let v = self.source.column(c, rows).map_err(|e| {
            let message = e.to_string();
            self.error.lock().expect("not poisoned").get_or_insert(e);
            polars_err!(ComputeError: "{message}")
        })?;
        let mut t = Table::new();
        t.push("", v);
        let df = t.to_frame().map_err(|e| polars_err!(ComputeError: "{e}"))?;
        Ok(df.columns()[0].clone())
    }
}

/// Writes a table of `n_rows` rows with the named, typed `columns` to
/// `path`, atomically (with `opts`), in row groups of `group_rows` rows
/// (the last may be shorter), asking `source` for one column of one row
/// group at a time: memory holds that column and its encoded pages, never
/// a row group, so a table of any length is written in the same memory.
/// The bytes depend on the values only.
pub fn write_columns(
    path: &Path,
    columns: &[(String, Kind)],
    n_rows: u64,
    group_rows: usize,
    source: std::sync::Arc<dyn ColumnSource>,
    opts: WriteOptions,
) -> Result<(), FrameError> {
    let mut schema = Schema::default();
    for (name, kind) in columns {
        let dtype = match kind {
            Kind::F64 => DataType::Float64,
            Kind::U64 => DataType::UInt64,
            Kind::U32 => DataType::UInt32,
            Kind::Bool => DataType::Boolean,
            Kind::Str => DataType::String,
        };
        schema.insert(name.as_str().into(), dtype);
    }
    let source = std::sync::Arc::new(FromValues {
        source,
        error: std::sync::Mutex::new(None),
    });
    let written = write_raw(path, &schema, n_rows, group_rows, source.clone(), opts);
    match source.error.lock().expect("not poisoned").take() {
        Some(e) if written.is_err() => Err(e),
        _ => written,
    }
}

pub(super) fn write_raw(
    path: &Path,
    schema: &Schema,
    n_rows: u64,
    group_rows: usize,
    source: std::sync::Arc<dyn RawSource>,
    opts: WriteOptions,
) -> Result<(), FrameError> {
    let group_rows = group_rows.max(1) as u64;
    with_tmp(path, opts, |file| {
        let mut writer = ParquetWriter::new(file)
            .with_compression(ParquetCompression::Zstd(None))
            .batched(schema)?;
        if n_rows == 0 {
            writer.write_batch(&DataFrame::empty_with_schema(schema))?;
        }
        let names: std::sync::Arc<Vec<String>> =
            std::sync::Arc::new(schema.iter_names().map(|n| n.to_string()).collect());
        let mut a = 0;
        while a < n_rows {
            let b = (a + group_rows).min(n_rows);
            let columns = GroupColumns {
                source: source.clone(),
                names: names.clone(),
                dtypes: schema.iter_values().cloned().collect(),
                rows: a..b,
                next: 0,
            };
            let rg = polars::io::parquet::write::RowGroupIterColumns::new(columns);
            writer.write_row_groups(vec![rg])?;
            a = b;
        }
        writer.finish()?;
        Ok(())
    })
}

/// The columns of one row group, each produced and encoded when the writer
/// asks for it.
struct GroupColumns {
    source: std::sync::Arc<dyn RawSource>,
    names: std::sync::Arc<Vec<String>>,
    dtypes: Vec<DataType>,
    rows: std::ops::Range<u64>,
    next: usize,
}

/// One column's compressed pages, as the writer takes them.
type EncodedColumn =
    <polars::io::parquet::write::RowGroupIterColumns<'static, PolarsError> as Iterator>::Item;

impl GroupColumns {
    fn encode(&self, c: usize) -> EncodedColumn {
        let name = &self.names[c];
        let col = self.source.column(c, self.rows.clone())?.rechunk();
        let h = (self.rows.end - self.rows.start) as usize;
        if col.len() != h || col.dtype() != &self.dtypes[c] {
            polars_bail!(ComputeError: "column {name}: {} values of type {}, expected {h} of type {}", col.len(), col.dtype(), self.dtypes[c]);
        }
        let df = DataFrame::new(h, vec![col.with_name(name.as_str().into())])?;
        // A writer for this one column, with the options of the file's, to
        // encode and compress its pages; they are written into the file.
        let one = ParquetWriter::new(std::io::sink())
            .with_compression(ParquetCompression::Zstd(None))
            .batched(df.schema())?;
        let mut groups = one.encode_and_compress(&df);
        let mut columns = groups
            .next()
            .ok_or_else(|| polars_err!(ComputeError: "no pages for column {name}"))??;
        columns
            .next()
            .unwrap_or_else(|| Err(polars_err!(ComputeError: "no pages for column {name}")))
    }
}

impl Iterator for GroupColumns {
    type Item = EncodedColumn;
    fn next(&mut self) -> Option<Self::Item> {
        if self.next == self.names.len() {
            return None;
        }
        let c = self.next;
        self.next += 1;
        Some(self.encode(c))
    }
}
