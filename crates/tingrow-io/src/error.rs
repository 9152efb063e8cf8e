//! The one error type of the crate: what went wrong, in which file, and where in it.

use std::fmt;
use std::path::{Path, PathBuf};

/// The category of an [`IoError`], with a stable kebab-case name ([`IoErrorKind::name`]) that
/// the command-line tool prints and the Python package maps to exception classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum IoErrorKind {
    /// The file does not exist.
    NotFound,
    /// The operating system refused an operation (permissions, disk full, a directory where a
    /// file was expected, ...).
    Io,
    /// The format cannot be told from the file name and was not given.
    UnknownFormat,
    /// A text file has a value that is not a number, a missing value, or a malformed line.
    Parse,
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// A binary file is inconsistent (bad magic, impossible header, points outside the header's
    /// bounding box, a decoder failure).
    Corrupt,
    /// The file ends before the data its header announces.
    Truncated,
    /// A valid file that uses a feature this crate does not read.
    Unsupported,
    /// The output path cannot be written: its folder is missing or is not a folder.
    OutputPath,
    /// An option does not fit the input (an unknown column name, a class filter on a file
    /// without classes, ...).
    InvalidOption,
    /// The caller's [`tingrow::Control`] asked to stop.
    Cancelled,
    /// Several inputs that do not go together: different CRSs, some with z and some
    /// without, or point files mixed with mesh files.
    MixedInputs,
}

impl IoErrorKind {
    /// Stable machine-readable name: `not-found`, `io`, `unknown-format`, `parse`, `non-finite`,
    /// `corrupt`, `truncated`, `unsupported`, `output-path`, `invalid-option`, `cancelled`,
    /// `mixed-inputs`.
    pub fn name(self) -> &'static str {
        match self {
            IoErrorKind::NotFound => "not-found",
            IoErrorKind::Io => "io",
            IoErrorKind::UnknownFormat => "unknown-format",
            IoErrorKind::Parse => "parse",
            IoErrorKind::NonFinite => "non-finite",
            IoErrorKind::Corrupt => "corrupt",
            IoErrorKind::Truncated => "truncated",
            IoErrorKind::Unsupported => "unsupported",
            IoErrorKind::OutputPath => "output-path",
            IoErrorKind::InvalidOption => "invalid-option",
            IoErrorKind::Cancelled => "cancelled",
            IoErrorKind::MixedInputs => "mixed-inputs",
        }
    }
}

impl fmt::Display for IoErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where in a file a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Location {
    /// A 1-based line number of a text file.
    Line(u64),
    /// A 0-based point (record) number of a binary file.
    Point(u64),
    /// A byte offset.
    Byte(u64),
    /// A 0-based face (triangle or polygon) number of a mesh file.
    Face(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(n) => write!(f, "line {n}"),
            Location::Point(n) => write!(f, "point {n}"),
            Location::Byte(n) => write!(f, "byte {n}"),
            Location::Face(n) => write!(f, "face {n}"),
        }
    }
}

/// A reading or writing error. Its [`Display`](fmt::Display) is one line:
/// `FILE: [line N: ]what is wrong`.
///
/// ```
/// use tingrow_io::{read_points, IoErrorKind, ReadOptions};
/// let err = read_points("no/such/file.laz".as_ref(), &ReadOptions::default()).unwrap_err();
/// assert_eq!(err.kind(), IoErrorKind::NotFound);
/// assert_eq!(err.kind().name(), "not-found");
/// assert_eq!(err.to_string(), "no/such/file.laz: no such file");
/// ```
#[derive(Debug)]
pub struct IoError {
    kind: IoErrorKind,
    path: PathBuf,
    location: Option<Location>,
    message: String,
    source: Option<std::io::Error>,
}

impl IoError {
    /// A new error about `path`.
    pub fn new(kind: IoErrorKind, path: &Path, message: impl Into<String>) -> IoError {
        IoError {
            kind,
            path: path.to_path_buf(),
            location: None,
            message: one_line(message.into()),
            source: None,
        }
    }

    /// The same error, at `location` in the file.
    pub fn at(mut self, location: Location) -> IoError {
        self.location = Some(location);
        self
    }

    /// Converts an operating-system error about `path` (a missing file becomes
    /// [`IoErrorKind::NotFound`], an early end of file [`IoErrorKind::Truncated`]).
    pub fn from_io(path: &Path, err: std::io::Error) -> IoError {
        let (kind, message) = match err.kind() {
            std::io::ErrorKind::NotFound => (IoErrorKind::NotFound, "no such file".to_string()),
            std::io::ErrorKind::UnexpectedEof => {
                (IoErrorKind::Truncated, "the file ends early".to_string())
            }
            std::io::ErrorKind::IsADirectory => {
                (IoErrorKind::Io, "is a folder, not a file".to_string())
            }
            _ => (IoErrorKind::Io, strip_os_code(&err.to_string())),
        };
        IoError {
            kind,
            path: path.to_path_buf(),
            location: None,
            message,
            source: Some(err),
        }
    }

    /// The category.
    pub fn kind(&self) -> IoErrorKind {
        self.kind
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where in the file, when known.
    pub fn location(&self) -> Option<Location> {
        self.location
    }

    /// What is wrong, without the file name and location.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.path.display())?;
        if let Some(loc) = self.location {
            write!(f, "{loc}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_ref().map(|e| e as _)
    }
}

/// Messages are one line by contract: decoder messages sometimes are not.
fn one_line(message: String) -> String {
    if message.contains(['\n', '\r']) {
        message.split_whitespace().collect::<Vec<_>>().join(" ")
    } else {
        message
    }
}

/// "No such file or directory (os error 2)" -> "No such file or directory".
fn strip_os_code(s: &str) -> String {
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s.to_string(),
    }
}

/// The most characters of a value an error message quotes.
pub const QUOTE_LIMIT: usize = 64;

/// `s` as error messages quote it: at most [`QUOTE_LIMIT`] characters, then `...` and the
/// length, so a bad 20 MB field never fills a terminal.
///
/// ```
/// let long = "9".repeat(1000);
/// assert_eq!(tingrow_io::shorten(&long).chars().count(), 64 + " ... (1000 characters)".len());
/// assert_eq!(tingrow_io::shorten("1.5x"), "1.5x");
/// ```
pub fn shorten(s: &str) -> String {
    let n = s.chars().count();
    if n > QUOTE_LIMIT {
        format!(
            "{} ... ({n} characters)",
            s.chars().take(QUOTE_LIMIT).collect::<String>()
        )
    } else {
        s.to_string()
    }
}
