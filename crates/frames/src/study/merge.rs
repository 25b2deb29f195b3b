//! The merge of a runs table's Parquet parts into one file, ordered by
//! sample id, each row checked on the way ([`write_merged`]).

use super::column_writer::{RawSource, write_raw};
use super::{Table, Values};
use crate::metrics::{FAILURE_KIND, MESSAGE, STATUS};
use crate::{FrameError, WriteOptions};
use polars::prelude::*;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Rows a [`RowCheck`] sees at a time during a merge: its columns of this
/// many rows are what the check holds (about 2 MB for the runs table's
/// check), whatever the row group's size.
const CHECK_ROWS: u64 = 1024;

/// A Parquet part of a merge: its path and the range of its `sample_id`s.
struct Part {
    path: PathBuf,
    first: u64,
    last: u64,
}

fn polars_to_frame(path: &Path) -> impl Fn(PolarsError) -> FrameError + '_ {
    move |e| FrameError::Polars {
        file: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn ids_of(df: &DataFrame, path: &Path) -> Result<Vec<u64>, FrameError> {
    let err = |message: String| FrameError::Column {
        file: path.to_path_buf(),
        column: "sample_id".into(),
        message,
    };
    let c = df.column("sample_id").map_err(|_| err("missing".into()))?;
    let ca = c.u64().map_err(|e| err(e.to_string()))?;
    ca.iter()
        .map(|v| v.ok_or_else(|| err("a null sample id".into())))
        .collect()
}

/// Sees each column of each row group of a [`write_merged`] as it is
/// written (row groups in order; within one, the columns in order): a way
/// to extract a few columns of a large merge without reading it again.
pub trait ColumnTap: Send + Sync + 'static {
    /// Column `name` of the rows of sample ids `rows`.
    fn column(
        &self,
        name: &str,
        rows: std::ops::Range<u64>,
        values: &Values,
    ) -> Result<(), FrameError>;
    /// Whether [`ColumnTap::column`] wants column `name`.
    fn wants(&self, name: &str) -> bool;
}

/// Checks the rows of a runs table while [`write_merged`] writes it: a row
/// it finds implausible is written as a failed run (`status` `failed`,
/// `failure_kind` `implausible`, the reason before its `message`), its
/// values kept. Rows are checked a row group at a time, before the
/// group's columns are written.
pub trait RowCheck: Send + Sync + 'static {
    /// The columns the check reads, given to [`RowCheck::check`] in this order.
    fn columns(&self) -> Vec<String>;
    /// For the rows of samples `ids` (their [`RowCheck::columns`]), why
    /// each is implausible (`None`: it is not).
    fn check(&self, ids: std::ops::Range<u64>, columns: &[Values]) -> Vec<Option<String>>;
}

/// A merge of the Parquet parts of a runs table into one file
/// ([`write_merged`]).
pub struct Merge<'a> {
    /// The parts: tables with a `u64` column `sample_id` and the same
    /// columns, ordered by their first id.
    pub parts: &'a [PathBuf],
    /// The sample ids the merged table holds, each once.
    pub ids: std::ops::Range<u64>,
    /// The columns written when there are no parts.
    pub empty: &'a Table,
    /// The fewest rows per row group ([`super::rows_per_group`]).
    pub group_rows: usize,
    /// Sees the columns it wants as they are written.
    pub tap: Option<std::sync::Arc<dyn ColumnTap>>,
    /// Checks the rows before they are written.
    pub check: Option<std::sync::Arc<dyn RowCheck>>,
    /// How the file is written.
    pub write: WriteOptions,
}

/// Writes the rows of `m.parts` to `path` ordered by sample id, each id
/// once (the first part holding it wins), atomically. The ids must be
/// exactly `m.ids`: otherwise nothing is written and the error says which
/// id is missing ([`FrameError::MissingSample`]) or out of place
/// ([`FrameError::SampleOutside`]). With no parts, `m.empty`'s columns are
/// written. Returns the number of rows.
///
/// Memory grows as the square root of the rows ([`write_columns`](super::write_columns)): each
/// column of a row group of [`super::rows_per_group`] ids is read from the
/// parts that hold some of them, one part at a time. The same rows give the same
/// bytes however they were split into parts.
pub fn write_merged(m: Merge<'_>, path: &Path) -> Result<usize, FrameError> {
    let ids = m.ids.clone();
    let group_rows = m.group_rows.max(1) as u64;
    let mut info = Vec::with_capacity(m.parts.len());
    for p in m.parts {
        let got = ids_of(&crate::read_parquet_columns(p, &["sample_id".into()])?, p)?;
        let (Some(&first), Some(&last)) = (got.iter().min(), got.iter().max()) else {
            continue;
        };
        if first < ids.start || last >= ids.end {
            return Err(FrameError::SampleOutside {
                file: p.clone(),
                id: if first < ids.start { first } else { last },
                expected: ids,
            });
        }
        info.push(Part {
            path: p.clone(),
            first,
            last,
        });
    }
    let template = match info.first() {
        Some(p) => {
            let f = File::open(&p.path).map_err(|source| FrameError::Io {
                file: p.path.clone(),
                source,
            })?;
            ParquetReader::new(f)
                .with_slice(Some((0, 0)))
                .finish()
                .map_err(polars_to_frame(&p.path))?
        }
        None => m.empty.to_frame()?,
    };
    // Every id there, once: checked before anything is written.
    let mut a = ids.start;
    while a < ids.end {
        let b = (a + group_rows).min(ids.end);
        select_group(&info, a..b)?;
        a = b;
    }
    let names: Vec<String> = template
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let status = [STATUS, FAILURE_KIND, MESSAGE].map(|n| names.iter().position(|m| m == n));
    let source = std::sync::Arc::new(MergeSource {
        start: ids.start,
        parts: info,
        names,
        status,
        group: std::sync::Mutex::new(None),
        tap: m.tap,
        check: m.check,
        error: std::sync::Mutex::new(None),
    });
    let written = write_raw(
        path,
        template.schema(),
        ids.end - ids.start,
        group_rows as usize,
        source.clone(),
        m.write,
    );
    if written.is_err()
        && let Some(e) = source.error.lock().expect("not poisoned").take()
    {
        return Err(e);
    }
    written.map(|()| (ids.end - ids.start) as usize)
}

/// The columns of a merge: the row group being written and where its rows are.
struct MergeSource {
    /// Sample id of the merge's first row.
    start: u64,
    parts: Vec<Part>,
    names: Vec<String>,
    /// Positions of the `status`, `failure_kind` and `message` columns.
    status: [Option<usize>; 3],
    group: std::sync::Mutex<Option<(std::ops::Range<u64>, std::sync::Arc<Group>)>>,
    tap: Option<std::sync::Arc<dyn ColumnTap>>,
    check: Option<std::sync::Arc<dyn RowCheck>>,
    /// The first error met, kept with its type (polars carries a message).
    error: std::sync::Mutex<Option<FrameError>>,
}

impl MergeSource {
    /// The row group of `ids`: where its rows are and the check's verdicts.
    fn group(&self, ids: std::ops::Range<u64>) -> Result<std::sync::Arc<Group>, FrameError> {
        let mut g = self.group.lock().expect("not poisoned");
        if let Some((r, grp)) = &*g
            && *r == ids
        {
            return Ok(grp.clone());
        }
        let mut grp = select_group(&self.parts, ids.clone())?;
        if let Some(check) = &self.check {
            let verdicts = self.verdicts(check.as_ref(), ids.clone())?;
            if verdicts.iter().any(Option::is_some) {
                grp.verdicts = Some(verdicts);
            }
        }
        let grp = std::sync::Arc::new(grp);
        *g = Some((ids, grp.clone()));
        Ok(grp)
    }

    /// The check's verdicts on the rows of `ids`, in id order, found
    /// [`CHECK_ROWS`] ids at a time: the checked columns of a whole row
    /// group (dozens of columns) are never held at once.
    fn verdicts(
        &self,
        check: &dyn RowCheck,
        ids: std::ops::Range<u64>,
    ) -> Result<Vec<Option<String>>, FrameError> {
        let names = check.columns();
        let mut verdicts = Vec::with_capacity((ids.end - ids.start) as usize);
        let mut a = ids.start;
        while a < ids.end {
            let b = (a + CHECK_ROWS).min(ids.end);
            let block = select_group(&self.parts, a..b)?;
            let columns = self.gather(&block, &names)?;
            let height = columns.first().map_or(0, Column::len);
            let df = DataFrame::new(height, columns)
                .map_err(polars_to_frame(Path::new("the checked columns")))?;
            let cols = Table::from_frame(&df, Path::new("the checked columns"))?.columns;
            verdicts.extend(check.check(a..b, &cols));
            a = b;
        }
        Ok(verdicts)
    }

    /// Columns `names` of the rows of `group`, in id order (each part read
    /// once for all of them).
    fn gather(&self, group: &Group, names: &[String]) -> Result<Vec<Column>, FrameError> {
        let mut cols: Vec<Option<Column>> = vec![None; names.len()];
        for (k, rows) in &group.takes {
            let p = &self.parts[*k];
            let df = crate::read_parquet_columns(&p.path, names)?;
            for (name, col) in names.iter().zip(&mut cols) {
                let piece = df.column(name).map_err(|_| FrameError::Column {
                    file: p.path.clone(),
                    column: name.to_string(),
                    message: "missing".into(),
                })?;
                let piece = match rows {
                    Some(rows) => piece.take(rows).map_err(polars_to_frame(&p.path))?,
                    None => piece.clone(),
                };
                match col {
                    None => *col = Some(piece),
                    Some(c) => {
                        c.append(&piece).map_err(polars_to_frame(&p.path))?;
                    }
                }
            }
        }
        let first = &self.parts[group.takes[0].0].path;
        cols.into_iter()
            .map(|col| {
                let col = col.ok_or_else(|| FrameError::EmptyRowGroup {
                    table: first.display().to_string(),
                })?;
                Ok(match &group.order {
                    Some(order) => col.take(order).map_err(polars_to_frame(first))?,
                    None => col.rechunk(),
                })
            })
            .collect()
    }

    /// Column `c` of the rows of `ids`, as written.
    fn produce(&self, c: usize, ids: std::ops::Range<u64>) -> Result<Column, FrameError> {
        let group = self.group(ids.clone())?;
        let name = &self.names[c];
        let mut col = self
            .gather(&group, std::slice::from_ref(name))?
            .pop()
            .expect("one column asked for");
        if let Some(verdicts) = &group.verdicts
            && let Some(k) = self.status.iter().position(|&s| s == Some(c))
        {
            col = failed_where(&col, k, verdicts, name)?;
        }
        if let Some(tap) = &self.tap
            && tap.wants(name)
        {
            let df = DataFrame::new(col.len(), vec![col.clone()])
                .map_err(polars_to_frame(Path::new(name)))?;
            let t = Table::from_frame(&df, Path::new(name))?;
            tap.column(name, ids, &t.columns[0])?;
        }
        Ok(col)
    }
}

/// Text column `col` (`status`, `failure_kind` or `message`: `k` = 0, 1,
/// 2) with the rows that have a verdict marked failed.
fn failed_where(
    col: &Column,
    k: usize,
    verdicts: &[Option<String>],
    name: &str,
) -> Result<Column, FrameError> {
    let err = |e: PolarsError| FrameError::Column {
        file: PathBuf::from("runs table"),
        column: name.to_string(),
        message: e.to_string(),
    };
    let ca = col.str().map_err(err)?;
    let v: Vec<String> = ca
        .iter()
        .zip(verdicts)
        .map(|(old, verdict)| {
            let old = old.unwrap_or("");
            match (verdict, k) {
                (None, _) => old.to_string(),
                (Some(_), 0) => "failed".to_string(),
                (Some(_), 1) => crate::metrics::FailureKind::Implausible.name().to_string(),
                (Some(why), _) if old.is_empty() => why.clone(),
                (Some(why), _) => format!("{why}; {old}"),
            }
        })
        .collect();
    Ok(Column::new(col.name().clone(), v))
}

impl RawSource for MergeSource {
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> PolarsResult<Column> {
        let ids = rows.start + self.start..rows.end + self.start;
        self.produce(c, ids).map_err(|e| {
            let message = e.to_string();
            self.error.lock().expect("not poisoned").get_or_insert(e);
            polars_err!(ComputeError: "{message}")
        })
    }
}

/// Where the rows of one row group come from: for each part that holds
/// some, its index and the rows to take; then the order that sorts the
/// taken rows by sample id.
struct Group {
    /// Each part holding rows of the group, and the rows to take (`None`:
    /// all of them, in order).
    takes: Vec<(usize, Option<IdxCa>)>,
    /// `None` when the taken rows already come in id order.
    order: Option<IdxCa>,
    /// The check's verdict on each row, when it found any row implausible.
    verdicts: Option<Vec<Option<String>>>,
}

fn select_group(parts: &[Part], ids: std::ops::Range<u64>) -> Result<Group, FrameError> {
    let n = (ids.end - ids.start) as usize;
    // Position among the taken rows of each id of the group.
    let mut at: Vec<IdxSize> = vec![IdxSize::MAX; n];
    let mut taken: IdxSize = 0;
    let mut takes = Vec::new();
    for (k, p) in parts.iter().enumerate() {
        if p.last < ids.start || p.first >= ids.end {
            continue;
        }
        let got = ids_of(
            &crate::read_parquet_columns(&p.path, &["sample_id".into()])?,
            &p.path,
        )?;
        let mut rows: Vec<IdxSize> = Vec::new();
        for (r, &id) in got.iter().enumerate() {
            if ids.contains(&id) && at[(id - ids.start) as usize] == IdxSize::MAX {
                at[(id - ids.start) as usize] = taken;
                taken += 1;
                rows.push(r as IdxSize);
            }
        }
        if !rows.is_empty() {
            let all =
                rows.len() == got.len() && rows.iter().enumerate().all(|(k, &r)| r == k as IdxSize);
            takes.push((k, (!all).then(|| IdxCa::from_vec("".into(), rows))));
        }
    }
    if let Some(missing) = at.iter().position(|&a| a == IdxSize::MAX) {
        return Err(FrameError::MissingSample {
            id: ids.start + missing as u64,
            expected: ids,
        });
    }
    let sorted = at.iter().enumerate().all(|(k, &a)| a == k as IdxSize);
    Ok(Group {
        takes,
        order: (!sorted).then(|| IdxCa::from_vec("".into(), at)),
        verdicts: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{FAILURE_KIND, MESSAGE, STATUS};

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
    fn merged_bytes_depend_on_the_rows_not_the_parts() {
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-merge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let part = |name: &str, ids: &[u64]| {
            let p = dir.join(name);
            let t = rows(0, 1000);
            t.take(&ids.iter().map(|&i| i as usize).collect::<Vec<_>>())
                .write_parquet(&p)
                .unwrap();
            p
        };
        let n = 1000;
        let merge_of = |parts: &[PathBuf], ids: std::ops::Range<u64>, group: usize, p: &Path| {
            write_merged(
                Merge {
                    parts,
                    ids,
                    empty: &rows(0, 0),
                    group_rows: group,
                    tap: None,
                    check: None,
                    write: WriteOptions::CHECKED,
                },
                p,
            )
        };
        let merge = |name: &str, parts: &[PathBuf], group: usize| {
            let p = dir.join(name);
            let r = merge_of(parts, 0..n, group, &p);
            (r, std::fs::read(&p).ok())
        };
        let whole = [part("whole.parquet", &(0..n).collect::<Vec<_>>())];
        let (r, one) = merge("one.parquet", &whole, 300);
        assert_eq!(r.unwrap(), n as usize);
        crate::checksum::verify(&dir.join("one.parquet")).unwrap();
        // Consecutive blocks, one id twice; interleaved parts (another
        // block layout), in no order inside: the same bytes.
        let blocks = [
            part("a.parquet", &(0..400).collect::<Vec<_>>()),
            part("b.parquet", &(399..700).collect::<Vec<_>>()),
            part("c.parquet", &(700..n).collect::<Vec<_>>()),
        ];
        let odd: Vec<u64> = (0..n).filter(|i| i % 2 == 1).rev().collect();
        let even: Vec<u64> = (0..n).filter(|i| i % 2 == 0).collect();
        let interleaved = [part("odd.parquet", &odd), part("even.parquet", &even)];
        for (name, parts) in [
            ("blocks.parquet", &blocks[..]),
            ("mixed.parquet", &interleaved[..]),
        ] {
            let (r, bytes) = merge(name, parts, 300);
            assert_eq!(r.unwrap(), n as usize);
            assert_eq!(bytes, one, "{name}: same rows, other parts: same file");
        }
        let back = Table::read_parquet(&dir.join("mixed.parquet")).unwrap();
        assert_eq!(back, rows(0, n));
        // At least 60 rows a group: 1000 rows are 4 groups of 240 and one
        // of 40 (rows_per_group), the same bytes from any parts, the same
        // rows as in groups of 300.
        let (r, sixty) = merge("sixty.parquet", &whole, 60);
        assert_eq!(r.unwrap(), n as usize);
        for (name, parts) in [
            ("sixty-blocks.parquet", &blocks[..]),
            ("sixty-mixed.parquet", &interleaved[..]),
        ] {
            let (r, bytes) = merge(name, parts, 60);
            assert_eq!(r.unwrap(), n as usize);
            assert_eq!(bytes, sixty, "{name}: same rows, other parts: same file");
        }
        let f = File::open(dir.join("sixty.parquet")).unwrap();
        let groups: Vec<usize> = ParquetReader::new(f)
            .get_metadata()
            .unwrap()
            .row_groups
            .iter()
            .map(|g| g.num_rows())
            .collect();
        assert_eq!(groups, [240, 240, 240, 240, 40]);
        assert_eq!(
            Table::read_parquet(&dir.join("sixty.parquet")).unwrap(),
            rows(0, n)
        );
        // A missing id or one outside the range: refused, nothing written.
        let gap = [blocks[0].clone(), blocks[2].clone()];
        let (r, bytes) = merge("gap.parquet", &gap, 300);
        assert!(
            matches!(r, Err(FrameError::MissingSample { id: 400, ref expected }) if *expected == (300..600)),
            "{r:?}"
        );
        assert_eq!(bytes, None);
        let p = dir.join("short.parquet");
        let r = merge_of(&blocks, 0..900, 300, &p).unwrap_err();
        assert!(
            r.to_string()
                .contains("holds sample 999, outside samples 0..900"),
            "{r}"
        );
        assert!(!p.exists());
        // No rows: the template's columns.
        let p = dir.join("empty.parquet");
        assert_eq!(merge_of(&[], 0..0, 300, &p).unwrap(), 0);
        assert_eq!(Table::read_parquet(&p).unwrap().names, rows(0, 0).names);
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter(|f| f.contains("tmp"))
            .collect();
        assert!(left.is_empty(), "left behind: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Marks sample 5 implausible.
    struct FlagFive;

    impl RowCheck for FlagFive {
        fn columns(&self) -> Vec<String> {
            vec!["x_m".into()]
        }
        fn check(&self, ids: std::ops::Range<u64>, columns: &[Values]) -> Vec<Option<String>> {
            let Values::F64(x) = &columns[0] else {
                panic!("x_m is a float column")
            };
            ids.zip(x)
                .map(|(id, x)| (id == 5).then(|| format!("implausible: x_m = {x:?}")))
                .collect()
        }
    }

    #[test]
    fn a_checked_merge_marks_the_implausible_rows_failed() {
        let dir =
            std::env::temp_dir().join(format!("broadside-frames-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut t = rows(0, 8).select(&["sample_id".into(), "x_m".into()]);
        t.push(STATUS, Values::Str(vec!["ok".into(); 8]));
        t.push(FAILURE_KIND, Values::Str(vec![String::new(); 8]));
        t.push(MESSAGE, Values::Str(vec!["a warning".into(); 8]));
        let part = dir.join("part.parquet");
        t.write_parquet(&part).unwrap();
        let out = dir.join("runs.parquet");
        write_merged(
            Merge {
                parts: &[part],
                ids: 0..8,
                empty: &t.empty_like(),
                group_rows: 3,
                tap: None,
                check: Some(std::sync::Arc::new(FlagFive)),
                write: WriteOptions::default(),
            },
            &out,
        )
        .unwrap();
        let back = Table::read_parquet(&out).unwrap();
        let text = |c: &str| match back.get(c) {
            Some(Values::Str(v)) => v.clone(),
            _ => panic!("{c}"),
        };
        for r in 0..8 {
            let (status, kind, message) =
                (&text(STATUS)[r], &text(FAILURE_KIND)[r], &text(MESSAGE)[r]);
            if r == 5 {
                assert_eq!((status.as_str(), kind.as_str()), ("failed", "implausible"));
                assert_eq!(message, "implausible: x_m = Some(1.25); a warning");
            } else {
                assert_eq!(
                    (status.as_str(), kind.as_str(), message.as_str()),
                    ("ok", "", "a warning")
                );
            }
        }
        // The values stay: they are the evidence.
        assert_eq!(back.f64s("x_m"), t.f64s("x_m"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
