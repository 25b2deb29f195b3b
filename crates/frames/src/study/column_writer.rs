//! A Parquet table written a column of a row group at a time
//! ([`write_columns`]): memory holds one column of one row group and its
//! encoded pages, never a row group.

use super::{Kind, Table, Values};
use crate::{FrameError, WriteOptions, with_tmp};
use polars::prelude::*;
use std::path::Path;

/// The fewest rows per row group of the tables written a column at a time
/// ([`write_columns`], [`write_merged`](super::write_merged)); a long table gets larger groups
/// ([`rows_per_group`]). What one row group costs while its columns are
/// assembled and encoded grows with its rows; what polars' writer keeps of
/// every row group until it writes the footer (its column chunks' and
/// pages' metadata, about 2 KB a column chunk, copied once more as the
/// footer is written) grows with the number of groups.
pub const MERGE_GROUP_ROWS: usize = 4096;

/// Rows per row group of a table of `n_rows` rows written with at least
/// `min_rows` a group: `min_rows` times the integer square root of
/// `n_rows / min_rows` (at least once), so that both the rows of a group
/// and the number of groups grow as the square root of the rows, and with
/// them both what a group costs while it is written and the footer polars
/// holds. A function of the row count only, so the same rows give the same
/// bytes (a sharded merge, a resume, any thread count).
pub fn rows_per_group(n_rows: u64, min_rows: usize) -> usize {
    let min_rows = min_rows.max(1);
    let k = (n_rows / min_rows as u64).isqrt().max(1);
    min_rows.saturating_mul(k as usize)
}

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
/// `path`, atomically (with `opts`), in row groups of
/// [`rows_per_group`]`(n_rows, group_rows)` rows (the last may be
/// shorter), asking `source` for one column of one row group at a time:
/// memory holds that column and its encoded pages, never a row group, and
/// polars' metadata of the groups written, so it grows as the square root
/// of the rows. The bytes depend on the values only.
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
    let group_rows = rows_per_group(n_rows, group_rows) as u64;
    with_tmp(path, opts, |file| {
        let mut writer = writer(file).batched(schema)?;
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

/// A Parquet writer as the tables written a column at a time use it:
/// zstd, and no statistics (nothing reads them, and they are a part of
/// the metadata the writer holds for every column chunk and page until
/// the footer).
fn writer<W: std::io::Write>(w: W) -> ParquetWriter<W> {
    ParquetWriter::new(w)
        .with_compression(ParquetCompression::Zstd(None))
        .with_statistics(StatisticsOptions::empty())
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
        let one = writer(std::io::sink()).batched(df.schema())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_grow_as_the_square_root_of_the_rows() {
        assert_eq!(rows_per_group(0, 4096), 4096);
        assert_eq!(rows_per_group(1000, 4096), 4096);
        assert_eq!(rows_per_group(16_383, 4096), 4096);
        assert_eq!(rows_per_group(16_384, 4096), 8192);
        assert_eq!(rows_per_group(100_000, 4096), 4 * 4096);
        assert_eq!(rows_per_group(1_000_000, 4096), 15 * 4096);
        assert_eq!(rows_per_group(10, 0), 3);
        // Rows a group and groups grow alike: within a factor of two of
        // the square root of rows times the fewest rows a group.
        for n in [50_000u64, 100_000, 1_000_000, 10_000_000] {
            let g = rows_per_group(n, 4096) as f64;
            let groups = (n as f64 / g).ceil();
            let root = (n as f64 * 4096.0).sqrt();
            assert!(g <= root && 2.0 * g > root, "n {n}: {g} rows a group");
            assert!(
                groups * 4096.0 >= root / 2.0 && groups * 4096.0 <= 2.0 * root,
                "n {n}: {groups} groups"
            );
        }
    }
}
