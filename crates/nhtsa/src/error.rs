//! The crate's one error type.

use std::path::PathBuf;
use std::sync::Arc;

/// Everything that can go wrong while reading or analysing an NHTSA test.
///
/// Parse errors always name the file and the 1-based line, so that
/// `{err}` reads like a compiler diagnostic: `v10146.017:1204: ...`.
/// The type is `Clone` (the I/O source sits behind an [`Arc`]) so that the
/// per-channel errors can live inside a cloneable [`crate::TestRecord`].
#[derive(Debug, Clone, thiserror::Error)]
pub enum NhtsaError {
    /// A file or folder could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file or folder that failed.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: Arc<std::io::Error>,
    },

    /// A zip archive (or one of its entries) could not be read.
    #[error("cannot read zip archive {}{}", path.display(), entry.as_ref().map_or(String::new(), |e| format!(", entry {e}")))]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The entry being read, if the archive itself opened.
        entry: Option<String>,
        /// The zip reader's reason.
        #[source]
        source: Arc<zip::result::ZipError>,
    },

    /// A line of a header or channel file is malformed.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// File name (not the whole path) as given to the parser.
        file: String,
        /// 1-based line number; 0 when the problem concerns the whole file
        /// (for example an empty file).
        line: usize,
        /// What was found and what was expected.
        message: String,
    },

    /// A channel file disagrees with its INSTRUMENTATION row (sample count,
    /// start time or sample interval), for example because it is truncated.
    #[error("{file}:{line}: {message}")]
    HeaderMismatch {
        /// Channel file name.
        file: String,
        /// 1-based line of the channel file where the disagreement shows.
        line: usize,
        /// What the header promised and what the file holds.
        message: String,
    },

    /// A file the header lists does not exist.
    #[error("{}: file not found ({reason})", path.display())]
    MissingFile {
        /// The path that was looked for.
        path: PathBuf,
        /// Why it was expected.
        reason: String,
    },

    /// Nothing readable was found at the given path (a folder or zip archive).
    #[error("{}: no NHTSA EV5 header (*.EV5) and no channel files (*.NNN) found", path.display())]
    NoTestData {
        /// The folder or file that was given.
        path: PathBuf,
    },

    /// A parts file is not valid TOML or has unknown or missing keys.
    #[error("parts file {}", path.display())]
    PartsFile {
        /// The parts file.
        path: PathBuf,
        /// The TOML reader's reason (with line and column).
        #[source]
        source: Arc<toml::de::Error>,
    },

    /// A parts file's value is out of range.
    #[error("parts file {}: {key} = {value}: expected {expected}", path.display())]
    BadPart {
        /// The parts file.
        path: PathBuf,
        /// The key, e.g. `part[0].mass_kg`.
        key: String,
        /// The value found.
        value: String,
        /// What would be valid.
        expected: String,
    },

    /// Eq. 7 could not be fitted to a zone's force-deformation curve.
    #[error("zone {zone}")]
    Fit {
        /// The zone.
        zone: String,
        /// Why the fit failed.
        #[source]
        source: broadside_zones::FitError,
    },

    /// A derived characteristic does not build (not monotone or not passive).
    #[error("zone {zone}: the derived characteristic is refused")]
    Characteristic {
        /// The zone.
        zone: String,
        /// The zones crate's check that failed.
        #[source]
        source: broadside_zones::ZoneError,
    },

    /// An analysis needs metadata the record does not have.
    #[error("test metadata missing: {what}")]
    MissingMetadata {
        /// The missing item and where it would come from.
        what: String,
    },

    /// An analysis needs channels the record does not have.
    #[error("no suitable channel: {what}")]
    MissingChannel {
        /// Which channels were looked for.
        what: String,
    },

    /// A channel of a validation could not be rated.
    #[error("channel {channel}")]
    Rating {
        /// The channel.
        channel: String,
        /// The rating's reason.
        #[source]
        source: broadside_rating::RatingError,
    },

    /// A file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: Arc<std::io::Error>,
    },

    /// A CSV file (a measured force-deformation curve, a curve file) that
    /// cannot be read: the crate's one CSV reader's error, `file:line: ...`.
    #[error("{}{}: {message}", file.display(), line.map_or(String::new(), |l| format!(":{l}")))]
    Csv {
        /// The CSV file.
        file: PathBuf,
        /// The 1-based line, `None` for the file as a whole.
        line: Option<usize>,
        /// The column (as the header names it), if the error concerns one.
        column: Option<String>,
        /// What was found (the value) and what was expected.
        message: String,
    },

    /// A curve file (`crate::read_curve_file`) that does not serve its
    /// mapping: a column missing, in another unit or not increasing.
    #[error("{}: column {column}, line {line}: {message}", file.display())]
    CurveFile {
        /// The curve file.
        file: PathBuf,
        /// The column (as the header names it, or as it was asked for).
        column: String,
        /// 1-based line of the file (the header is line 1).
        line: usize,
        /// What was found and what was expected.
        message: String,
    },

    /// A curve whose depths or areas do not go with the width given.
    #[error("{}: {message}", file.display())]
    CurveWidth {
        /// The CSV file.
        file: PathBuf,
        /// What is needed instead.
        message: &'static str,
    },

    /// Eq. 7 could not be fitted to a measured curve.
    #[error("fitting eq. 7 to {}{}", file.display(), width_m.map_or(String::new(), |w| format!(" with width {w} m")))]
    CurveFit {
        /// The CSV file.
        file: PathBuf,
        /// The width the depths were multiplied by \[m\].
        width_m: Option<f64>,
        /// Why the fit failed.
        #[source]
        source: broadside_zones::FitError,
    },

    /// A fit that does not make a valid characteristic, not written.
    #[error("not writing the fit into zone {zone} of {}", path.display())]
    FitNotWritten {
        /// The zone.
        zone: String,
        /// The zone file.
        path: PathBuf,
        /// The zones crate's check that failed (boxed: it is large).
        #[source]
        source: Box<broadside_zones::ZoneError>,
    },

    /// A zone file that is not valid TOML.
    #[error("parsing zone file {}", path.display())]
    ZoneFileSyntax {
        /// The zone file.
        path: PathBuf,
        /// The TOML parser's reason (with line and column).
        #[source]
        source: Arc<toml_edit::TomlError>,
    },

    /// A zone file without the zone (or value) an edit needs.
    #[error("{}: {message}", path.display())]
    ZoneFile {
        /// The zone file.
        path: PathBuf,
        /// What is missing or ambiguous.
        message: String,
    },

    /// A curve mapping file is not valid TOML, has unknown keys or a value
    /// that does not resolve.
    #[error("mapping {}: {key}: {message}", file.display())]
    Mapping {
        /// The mapping file.
        file: PathBuf,
        /// The key (e.g. `curve[1].column`).
        key: String,
        /// What was found and what was expected.
        message: String,
    },

    /// A parameter is out of its valid range.
    #[error("invalid {name} = {value}: expected {expected}")]
    InvalidArgument {
        /// Parameter name.
        name: &'static str,
        /// The value that was given, formatted.
        value: String,
        /// What would have been valid.
        expected: String,
    },
}

impl NhtsaError {
    pub(crate) fn parse(file: &str, line: usize, message: impl Into<String>) -> Self {
        Self::Parse {
            file: file.to_owned(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source: Arc::new(source),
        }
    }

    pub(crate) fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self::InvalidArgument {
            name,
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// The file and 1-based line a parse or header-mismatch error points at.
    pub fn location(&self) -> Option<(&str, usize)> {
        match self {
            Self::Parse { file, line, .. } | Self::HeaderMismatch { file, line, .. } => {
                Some((file.as_str(), *line))
            }
            _ => None,
        }
    }
}
