//! The ranking of the layouts: best first (constraints met, then the
//! objective, the cost, the id), sorted out of core, and its tables
//! `ranking.parquet` and `ranking.csv`.

use std::path::Path;

use broadside_frames::study::{
    ColumnSource, CsvAppender, Kind, MERGE_GROUP_ROWS, Table, Values, write_columns,
};
use broadside_frames::{FrameError, StudyFolder, WriteOptions};

use super::{AnalysisRuns, RunRow};
use crate::file::{ColumnRole, RankBy};
use crate::runner::io;
use crate::stream::{ExternalSort, Record, RecordFile};
use crate::{RunError, Study};

/// One ranked layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranked {
    /// The layout ([`Study::layout_id`] of its samples).
    pub layout_id: u64,
    /// The objective output over its runs, worst or mean (NaN if a run failed).
    pub objective: f64,
    /// Whether all its runs met the constraints.
    pub constraints_met: bool,
    /// Its cost ([`Study::cost`] of its design values).
    pub cost: f64,
    /// First sample of the layout.
    pub sample: usize,
}

impl Record for Ranked {
    const SIZE: usize = 33;
    fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.layout_id.to_le_bytes());
        out.extend_from_slice(&self.objective.to_le_bytes());
        out.push(u8::from(self.constraints_met));
        out.extend_from_slice(&self.cost.to_le_bytes());
        out.extend_from_slice(&(self.sample as u64).to_le_bytes());
    }
    fn get(b: &[u8]) -> Self {
        let u = |i: usize| u64::from_le_bytes(b[i..i + 8].try_into().expect("8 bytes"));
        Ranked {
            layout_id: u(0),
            objective: f64::from_bits(u(8)),
            constraints_met: b[16] == 1,
            cost: f64::from_bits(u(17)),
            sample: u(25) as usize,
        }
    }
}

type RankCmp = fn(&Ranked, &Ranked) -> std::cmp::Ordering;

/// Best first: constraints met, then smallest objective (NaN last), then
/// smallest cost, then layout id.
fn rank_order(a: &Ranked, b: &Ranked) -> std::cmp::Ordering {
    b.constraints_met
        .cmp(&a.constraints_met)
        .then(a.objective.is_nan().cmp(&b.objective.is_nan()))
        .then(a.objective.total_cmp(&b.objective))
        .then(a.cost.total_cmp(&b.cost))
        .then(a.layout_id.cmp(&b.layout_id))
}

/// The layouts, best first, in a scratch file of `dir`.
pub struct Ranking {
    file: RecordFile<Ranked>,
}

impl Ranking {
    /// Number of layouts.
    pub fn len(&self) -> usize {
        self.file.len()
    }

    /// Whether there are no layouts.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Layouts `start..start + count` of the ranking (fewer at the end).
    pub fn get(&self, start: usize, count: usize) -> std::io::Result<Vec<Ranked>> {
        self.file.read(start, count)
    }
}

/// Layouts best first (constraints met, then the objective, the cost, the
/// id), sorted out of core into a scratch file of `dir`: a layout's
/// objective is its run's (the worst or mean over its crossed levels), its
/// constraints those of all its runs.
pub fn rank(study: &Study, runs: &AnalysisRuns, dir: &Path) -> Result<Ranking, RunError> {
    let n = runs.len();
    let e = io(dir);
    let obj = runs.output(&study.file.objective.output);
    let intr = runs.output("peak_station_intrusion_m");
    let force = runs.output("peak_contact_force_n");
    let c = &study.file.constraints;
    let mean = study
        .file
        .cross
        .as_ref()
        .is_some_and(|c| c.rank_by == RankBy::Mean);
    let pick = |row: &RunRow, k: Option<usize>| k.map_or(f64::NAN, |k| row.values[k]);
    let mut sort: ExternalSort<Ranked, RankCmp> = ExternalSort::new(dir, ".ranking", rank_order);
    let mut reader = runs.reader().map_err(&e)?;
    let mut row = RunRow::default();
    // The layout being read: id, first sample, its runs' objectives, constraints met.
    let mut layout: Option<(u64, usize, Vec<f64>, bool)> = None;
    let mut values_row = Vec::new();
    let mut flush = |(id, sample, values, met): (u64, usize, Vec<f64>, bool),
                     sort: &mut ExternalSort<Ranked, RankCmp>|
     -> Result<(), RunError> {
        let objective = if values.iter().any(|v| v.is_nan()) {
            f64::NAN
        } else if mean {
            values.iter().sum::<f64>() / values.len() as f64
        } else {
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        };
        study.row_into(sample, &mut values_row);
        sort.push(Ranked {
            layout_id: id,
            objective,
            constraints_met: met,
            cost: study.cost(&values_row),
            sample,
        })
        .map_err(io(dir))
    };
    for r in 0..n {
        reader.next_into(&mut row).map_err(&e)?;
        let i = runs.id(r);
        let l = study.layout_id(i);
        if layout.as_ref().is_some_and(|x| x.0 != l) {
            flush(layout.take().expect("checked"), &mut sort)?;
        }
        let cur = layout.get_or_insert_with(|| (l, i, Vec::new(), true));
        if !row.ok {
            cur.2.push(f64::NAN);
            cur.3 = false;
            continue;
        }
        let o = pick(&row, obj);
        cur.2.push(if o.is_finite() {
            o
        } else {
            study.file.objective.missing_value
        });
        let over = |v: f64, m: f64| v.is_nan() || v > m;
        if c.max_peak_station_intrusion_m
            .is_some_and(|m| over(pick(&row, intr), m))
            || c.max_peak_contact_force_n
                .is_some_and(|m| over(pick(&row, force), m))
            || (c.forbid_depth_reached && row.depth_reached)
        {
            cur.3 = false;
        }
    }
    if let Some(l) = layout.take() {
        flush(l, &mut sort)?;
    }
    let pid = std::process::id();
    let mut file = RecordFile::create(dir.join(format!(".ranking.tmp{pid}"))).map_err(&e)?;
    let mut sorted = sort.sorted().map_err(&e)?;
    while let Some(r) = sorted.next_record().map_err(&e)? {
        file.push(r).map_err(&e)?;
    }
    file.finish().map_err(&e)?;
    Ok(Ranking { file })
}

/// The layout's factor columns (the crossed key is not a layout factor).
pub(super) fn layout_columns(study: &Study) -> Vec<usize> {
    (0..study.columns.len())
        .filter(|&c| study.columns[c].role != ColumnRole::Cross)
        .collect()
}

/// The columns of `ranking.parquet` / `ranking.csv`.
fn ranking_schema(study: &Study) -> Vec<(String, Kind)> {
    let mut v = vec![
        ("rank".to_string(), Kind::U64),
        ("layout_id".to_string(), Kind::U64),
        ("objective_mps".to_string(), Kind::F64),
        ("constraints_met".to_string(), Kind::Bool),
        ("cost".to_string(), Kind::F64),
    ];
    for c in layout_columns(study) {
        v.push((study.columns[c].key.clone(), Kind::F64));
    }
    v
}

/// Rows of `ranking.parquet` / `ranking.csv` for the layouts `ranked`,
/// ranked from `first_rank` on.
pub fn ranking_table(study: &Study, ranked: &[Ranked], first_rank: u64) -> Table {
    let mut t = Table::new();
    t.push(
        "rank",
        Values::U64(
            (0..ranked.len() as u64)
                .map(|k| Some(first_rank + k))
                .collect(),
        ),
    );
    t.push(
        "layout_id",
        Values::U64(ranked.iter().map(|r| Some(r.layout_id)).collect()),
    );
    t.push(
        "objective_mps",
        Values::F64(
            ranked
                .iter()
                .map(|r| r.objective.is_finite().then_some(r.objective))
                .collect(),
        ),
    );
    t.push(
        "constraints_met",
        Values::Bool(ranked.iter().map(|r| Some(r.constraints_met)).collect()),
    );
    t.push(
        "cost",
        Values::F64(ranked.iter().map(|r| Some(r.cost)).collect()),
    );
    let cols = layout_columns(study);
    let mut vals: Vec<Vec<Option<f64>>> = vec![Vec::with_capacity(ranked.len()); cols.len()];
    let mut row = Vec::new();
    for r in ranked {
        study.row_into(r.sample, &mut row);
        vals.iter_mut()
            .zip(&cols)
            .for_each(|(v, &c)| v.push(Some(row[c])));
    }
    for (&c, v) in cols.iter().zip(vals) {
        t.push(study.columns[c].key.clone(), Values::F64(v));
    }
    t
}

/// Layouts per block of the ranking's tables.
const RANKING_BLOCK: usize = 1024;

/// The columns of `ranking.parquet`, a block of layouts at a time.
struct RankingColumns {
    study: std::sync::Arc<Study>,
    ranking: std::sync::Arc<Ranking>,
}

impl ColumnSource for RankingColumns {
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> Result<Values, FrameError> {
        let mut out: Option<Values> = None;
        let mut at = rows.start as usize;
        while at < rows.end as usize {
            let count = RANKING_BLOCK.min(rows.end as usize - at);
            let ranked = self
                .ranking
                .get(at, count)
                .map_err(|source| FrameError::Io {
                    file: self.ranking.file.path().to_path_buf(),
                    source,
                })?;
            let t = ranking_table(&self.study, &ranked, at as u64 + 1);
            let v = t
                .columns
                .into_iter()
                .nth(c)
                .ok_or_else(|| FrameError::Column {
                    file: self.ranking.file.path().to_path_buf(),
                    column: format!("#{c}"),
                    message: "not in the ranking".into(),
                })?;
            match &mut out {
                None => out = Some(v),
                Some(o) => {
                    o.append(&v);
                }
            }
            at += count;
        }
        out.ok_or_else(|| FrameError::EmptyRowGroup {
            table: self.ranking.file.path().display().to_string(),
        })
    }
}

/// `ranking.parquet` and `ranking.csv`, written a block of layouts at a time.
pub(super) fn write_ranking(study: &Study, ranking: Ranking, out: &Path) -> Result<(), RunError> {
    let ranking = std::sync::Arc::new(ranking);
    let schema = ranking_schema(study);
    write_columns(
        &out.join(StudyFolder::RANKING),
        &schema,
        ranking.len() as u64,
        MERGE_GROUP_ROWS,
        std::sync::Arc::new(RankingColumns {
            study: std::sync::Arc::new(study.clone()),
            ranking: ranking.clone(),
        }),
        WriteOptions::CHECKED,
    )?;
    let e = io(out);
    let mut csv =
        CsvAppender::create_with(&out.join(StudyFolder::RANKING_CSV), WriteOptions::CHECKED)?;
    let mut at = 0;
    loop {
        let ranked = ranking.get(at, RANKING_BLOCK).map_err(&e)?;
        if ranked.is_empty() && at > 0 {
            break;
        }
        csv.write(&ranking_table(study, &ranked, at as u64 + 1))?;
        at += ranked.len();
        if ranked.is_empty() {
            break;
        }
    }
    csv.finish()?;
    Ok(())
}
