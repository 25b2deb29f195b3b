//! Measured curves that are not EV5: a CSV file whose header names each
//! channel with its unit as the name's last tag (`t_ms`, `ay_g`, `vy_mps`,
//! `dx_m`), as NHTSA's derived curves of side test 8560 come
//! (`data/nhtsa/v08560/`). Values are read as written; a column is asked
//! for with the unit its reader expects and comes back in SI. The file is
//! read by the crate's one CSV reader (`csv_table`); this layer adds the
//! unit tags.

use std::path::{Path, PathBuf};

use crate::csv_table::CsvText;
use crate::error::NhtsaError;
use crate::units::UnitConversion;

/// One column of a curve file.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveColumn {
    /// The header's name, e.g. `ay_g`.
    pub name: String,
    /// Its unit tag (after the last `_`), e.g. `g`.
    pub unit: String,
    /// The values as written, one per data row.
    pub values: Vec<f64>,
}

/// A CSV file of curves: one header row, then one row per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFile {
    /// Where it was read from (named in every error).
    pub path: PathBuf,
    /// The columns, in the header's order.
    pub columns: Vec<CurveColumn>,
}

/// The unit tag of a column name: what follows its last `_` (`t_ms` ->
/// `ms`); `None` if the name has no tag.
pub fn unit_tag(name: &str) -> Option<&str> {
    name.rsplit_once('_')
        .map(|(_, u)| u)
        .filter(|u| !u.is_empty())
}

/// Reads a curve file with the crate's CSV reader (`csv_table`: comments,
/// blank lines and a byte-order mark skipped; every data cell a finite
/// number, every row as long as the header). Every header name must carry
/// a unit tag known to [`UnitConversion`], once. Errors name the file, the
/// 1-based line, the column and the value.
pub fn read_curve_file(path: &Path) -> Result<CurveFile, NhtsaError> {
    let text = std::fs::read_to_string(path).map_err(|e| NhtsaError::io(path, e))?;
    let csv = CsvText::split(path, &text, "of unit-tagged names, e.g. t_ms,ay_g")?;
    let mut columns: Vec<CurveColumn> = Vec::with_capacity(csv.names.len());
    for name in &csv.names {
        let refuse = |message: String| Err(csv.error(Some(name), message));
        let Some(unit) = unit_tag(name) else {
            return refuse(format!(
                "column {name:?} names no unit: expected NAME_UNIT, e.g. t_ms or ay_g"
            ));
        };
        if !UnitConversion::for_code(unit).known {
            return refuse(format!(
                "column {name:?}: unknown unit {unit:?}: expected one of g, mps2, mps, m, mm, s, ms, n, kn"
            ));
        }
        if columns.iter().any(|c| &c.name == name) {
            return refuse(format!("column {name:?} appears twice in the header"));
        }
        columns.push(CurveColumn {
            name: name.clone(),
            unit: unit.to_string(),
            values: Vec::new(),
        });
    }
    for row in csv.rows()? {
        for (c, v) in columns.iter_mut().zip(row.values) {
            c.values.push(v);
        }
    }
    Ok(CurveFile {
        path: path.to_path_buf(),
        columns,
    })
}

impl CurveFile {
    /// The values of column `name` in SI, checked to be in `unit` (the tag
    /// as the header spells it, e.g. `g`). A missing column lists those the
    /// file has; a unit other than `unit` names the header's.
    pub fn column_si(&self, name: &str, unit: &str) -> Result<Vec<f64>, NhtsaError> {
        let c = self
            .columns
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| NhtsaError::CurveFile {
                file: self.path.clone(),
                column: name.to_string(),
                line: 1,
                message: format!(
                    "no such column; the header has {}",
                    self.columns
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        if !c.unit.eq_ignore_ascii_case(unit) {
            return Err(NhtsaError::CurveFile {
                file: self.path.clone(),
                column: name.to_string(),
                line: 1,
                message: format!(
                    "the header's unit is {:?}, the mapping expects {unit:?}",
                    c.unit
                ),
            });
        }
        let f = UnitConversion::for_code(&c.unit).factor;
        Ok(c.values.iter().map(|v| v * f).collect())
    }

    /// The time column `name` in seconds, checked to be in `unit` and
    /// strictly increasing (the first row that is not names its line).
    pub fn times_s(&self, name: &str, unit: &str) -> Result<Vec<f64>, NhtsaError> {
        let t = self.column_si(name, unit)?;
        if UnitConversion::for_code(unit).si_unit != "s" {
            return Err(NhtsaError::CurveFile {
                file: self.path.clone(),
                column: name.to_string(),
                line: 1,
                message: format!("{unit:?} is not a unit of time: expected s or ms"),
            });
        }
        if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
            return Err(NhtsaError::CurveFile {
                file: self.path.clone(),
                column: name.to_string(),
                line: k + 2,
                message: format!(
                    "times not increasing: {} after {} ({unit})",
                    self.columns
                        .iter()
                        .find(|c| c.name == name)
                        .map_or(f64::NAN, |c| c.values[k]),
                    self.columns
                        .iter()
                        .find(|c| c.name == name)
                        .map_or(f64::NAN, |c| c.values[k - 1]),
                ),
            });
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(tag: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("broadside-curves-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("{tag}.csv"));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_curve_file_is_read_in_si_with_its_units_checked() {
        let p = write("ok", "t_ms,ay_g,vy_mps\n0,1,0\n1,2,0.5\n2,0.5,1\n");
        let f = read_curve_file(&p).unwrap();
        assert_eq!(f.times_s("t_ms", "ms").unwrap(), vec![0.0, 1e-3, 2e-3]);
        assert_eq!(f.column_si("ay_g", "g").unwrap()[1], 2.0 * 9.80665);
        assert_eq!(f.column_si("vy_mps", "mps").unwrap()[2], 1.0);
    }

    #[test]
    fn bad_curve_files_name_file_column_and_line() {
        let p = write("unsorted", "t_ms,ay_g\n0,1\n1,2\n1,3\n");
        let e = read_curve_file(&p)
            .unwrap()
            .times_s("t_ms", "ms")
            .unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("unsorted.csv") && msg.contains("t_ms"),
            "{msg}"
        );
        assert!(
            msg.contains("line 4") && msg.contains("not increasing"),
            "{msg}"
        );

        let p = write("missing", "t_ms,ax_g\n0,1\n");
        let msg = read_curve_file(&p)
            .unwrap()
            .column_si("ay_g", "g")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("missing.csv") && msg.contains("ay_g"), "{msg}");
        assert!(
            msg.contains("no such column") && msg.contains("ax_g"),
            "{msg}"
        );

        let p = write("unit", "t_ms,ay_mps2\n0,1\n");
        let msg = read_curve_file(&p)
            .unwrap()
            .column_si("ay_mps2", "g")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("unit.csv") && msg.contains("ay_mps2"), "{msg}");
        assert!(msg.contains("line 1") && msg.contains("\"mps2\""), "{msg}");

        let p = write("cell", "t_ms,ay_g\n0,1\n1,x\n");
        let msg = read_curve_file(&p).unwrap_err().to_string();
        assert!(
            msg.contains("cell.csv:3:") && msg.contains("ay_g \"x\" is not a number"),
            "{msg}"
        );

        let p = write("untagged", "time,ay_g\n0,1\n");
        let msg = read_curve_file(&p).unwrap_err().to_string();
        assert!(msg.contains("time") && msg.contains("no unit"), "{msg}");
    }
}
