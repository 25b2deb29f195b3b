//! A measured force-deformation curve as a two-column CSV (`broadside fit`).
//!
//! The CSV has a header and two columns: either `p_m2,force_n` (deformation
//! area \[m^2\], force \[N\]) or `c_m,force_n` (intrusion depth \[m\], force
//! \[N\]). It is read by the crate's one CSV reader (`csv_table`: blank
//! lines and lines starting with `#` skipped, a byte-order mark ignored,
//! errors as `file:line: ...` naming the column and value).

use std::path::{Path, PathBuf};

use crate::NhtsaError;
use crate::csv_table::{CsvText, csv_error};

/// Which deformation the curve's first column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Abscissa {
    /// Deformation area p \[m^2\] (`p_m2`).
    Area,
    /// Intrusion depth c \[m\] (`c_m`).
    Depth,
}

impl Abscissa {
    /// The column's name in the header.
    pub fn column(self) -> &'static str {
        match self {
            Abscissa::Area => "p_m2",
            Abscissa::Depth => "c_m",
        }
    }
}

/// A measured curve: its abscissa and the (deformation, force \[N\]) points.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredCurve {
    /// The file it was read from.
    pub file: PathBuf,
    /// What the first column holds.
    pub abscissa: Abscissa,
    /// (area \[m^2\] or depth \[m\], force \[N\]), in file order.
    pub points: Vec<(f64, f64)>,
}

impl MeasuredCurve {
    /// Reads the CSV at `path`.
    pub fn read(path: &Path) -> Result<MeasuredCurve, NhtsaError> {
        let text = std::fs::read_to_string(path).map_err(|e| NhtsaError::io(path, e))?;
        MeasuredCurve::parse(path, &text)
    }

    /// Parses the CSV text of the file `path` (read by the crate's CSV
    /// reader, which names the file, line, column and value of an error);
    /// the header must be one of the two above and no deformation negative.
    pub fn parse(path: &Path, text: &str) -> Result<MeasuredCurve, NhtsaError> {
        let csv = CsvText::split(path, text, "p_m2,force_n or c_m,force_n")?;
        let abscissa = match csv.names.as_slice() {
            [x, f] if x == "p_m2" && f == "force_n" => Abscissa::Area,
            [x, f] if x == "c_m" && f == "force_n" => Abscissa::Depth,
            names => {
                return Err(csv.error(
                    None,
                    format!(
                        "header {:?}, expected p_m2,force_n or c_m,force_n",
                        names.join(",")
                    ),
                ));
            }
        };
        let column = abscissa.column();
        let points = csv
            .rows()?
            .into_iter()
            .map(|row| {
                let (x, f) = (row.values[0], row.values[1]);
                if x < 0.0 {
                    return Err(csv_error(
                        path,
                        Some(row.line),
                        Some(column),
                        format!("{column} = {x} is negative"),
                    ));
                }
                Ok((x, f))
            })
            .collect::<Result<_, _>>()?;
        Ok(MeasuredCurve {
            file: path.to_path_buf(),
            abscissa,
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MeasuredCurve, NhtsaError> {
        MeasuredCurve::parse(Path::new("c.csv"), text)
    }

    #[test]
    fn both_headers_are_read_and_comments_skipped() {
        let c = parse("\u{feff}# measured\nc_m,force_n\n0.1, 2000\n\n0.2,5000\n").unwrap();
        assert_eq!(c.abscissa, Abscissa::Depth);
        assert_eq!(c.points, vec![(0.1, 2000.0), (0.2, 5000.0)]);
        let c = parse("\"p_m2\",\"force_n\"\n0.05,100\n").unwrap();
        assert_eq!(c.abscissa, Abscissa::Area);
    }

    #[test]
    fn a_bad_row_is_named_by_file_and_line() {
        for (text, phrase) in [
            ("", "c.csv: empty"),
            ("x,y\n1,2\n", "c.csv:1: header \"x,y\""),
            ("c_m,force_n\n0.1\n", "c.csv:2: \"0.1\" has 1 fields"),
            (
                "c_m,force_n\n0.1,abc\n",
                "c.csv:2: force_n \"abc\" is not a number",
            ),
            (
                "c_m,force_n\n0.1,inf\n",
                "c.csv:2: force_n \"inf\" is not finite",
            ),
            ("c_m,force_n\n-0.1,1\n", "c.csv:2: c_m = -0.1 is negative"),
            ("c_m,force_n\n# none\n", "c.csv: no data rows"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.starts_with(phrase), "{text:?}: {e}");
        }
    }
}
