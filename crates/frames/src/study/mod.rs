//! The study tables: `design.parquet`, `runs.parquet` (the design
//! columns, then the metrics of [`metric_columns`], defined in
//! [`crate::metrics`]), `ranking.parquet` and `sensitivity.parquet`.
//!
//! A [`Table`] is a list of named, typed, nullable columns kept as plain
//! vectors, so a study can append rows, reorder them by sample id and
//! convert to and from a polars [`DataFrame`](polars::prelude::DataFrame) without depending on polars'
//! own row operations. A frame built from a table is always one chunk, so
//! the same rows give the same Parquet bytes.
//!
//! One idea a file: [`Table`] and its [`Values`] (`table.rs`); a table
//! written a column of a row group at a time ([`write_columns`],
//! `column_writer.rs`); the merge of a runs table's parts
//! ([`write_merged`], `merge.rs`); a CSV file written a block of rows at a
//! time ([`CsvAppender`], `csv.rs`); the column lists and types
//! ([`Kind`], `schema.rs`).

mod column_writer;
mod csv;
mod merge;
mod schema;
mod table;

pub use crate::metrics::{CONTOUR_TIMES, MetricColumns, metric_columns};
pub use column_writer::{ColumnSource, MERGE_GROUP_ROWS, rows_per_group, write_columns};
pub use csv::CsvAppender;
pub use merge::{ColumnTap, Merge, RowCheck, write_merged};
pub use schema::{Kind, RANKING_COLUMNS, SENSITIVITY_COLUMNS};
pub use table::{Table, Values};
