//! The point-cloud reading API: [`read_points`], its options and its result. This module
//! dispatches to the format readers and applies the options every format shares (class
//! filter); it never triangulates.

use std::path::{Path, PathBuf};

use tingrow::{Control, NoControl};

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind};
use crate::{las_format, ply, text};

/// A point file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PointFormat {
    /// ASPRS LAS 1.0–1.4, point formats 0–10 (`.las`).
    Las,
    /// LASzip-compressed LAS (`.laz`).
    Laz,
    /// Delimited text: CSV, TXT, XYZ, PTS (`.csv`, `.txt`, `.xyz`, `.pts`).
    Text,
    /// Stanford PLY, ASCII or binary (`.ply`).
    Ply,
}

impl PointFormat {
    /// All formats.
    pub const ALL: [PointFormat; 4] = [
        PointFormat::Las,
        PointFormat::Laz,
        PointFormat::Text,
        PointFormat::Ply,
    ];

    /// The name used on the command line: `las`, `laz`, `csv`, `ply`.
    pub fn name(self) -> &'static str {
        match self {
            PointFormat::Las => "las",
            PointFormat::Laz => "laz",
            PointFormat::Text => "csv",
            PointFormat::Ply => "ply",
        }
    }

    /// Parses a name (`las`, `laz`, `csv`, `txt`, `xyz`, `ply`).
    pub fn from_name(name: &str) -> Option<PointFormat> {
        match name.to_ascii_lowercase().as_str() {
            "las" => Some(PointFormat::Las),
            "laz" => Some(PointFormat::Laz),
            "csv" | "txt" | "xyz" | "pts" | "text" => Some(PointFormat::Text),
            "ply" => Some(PointFormat::Ply),
            _ => None,
        }
    }

    /// The format a file name's extension stands for.
    pub fn from_path(path: &Path) -> Option<PointFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(PointFormat::from_name)
    }
}

/// Column choice for text files: a 0-based index or a header name (case-insensitive).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Column {
    /// 0-based column index.
    Index(usize),
    /// Column name in the header line.
    Name(String),
}

impl std::str::FromStr for Column {
    type Err = std::convert::Infallible;
    /// A number is a 1-based column index as users count (`1` = first column); anything else
    /// is a header name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.parse::<usize>() {
            Ok(n) if n >= 1 => Column::Index(n - 1),
            _ => Column::Name(s.to_string()),
        })
    }
}

/// Options of [`read_points`]. Build with [`ReadOptions::default`] and the chained setters;
/// the fields are public for reading.
///
/// ```
/// use tingrow_io::ReadOptions;
/// let options = ReadOptions::default().classes(vec![2, 9]);
/// assert_eq!(options.classes.as_deref(), Some(&[2u8, 9][..]));
/// ```
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Keep only points with one of these classification codes (LAS, or PLY/CSV with a
    /// `classification` column). `None` keeps every point.
    pub classes: Option<Vec<u8>>,
    /// The format, instead of detecting it from the extension.
    pub format: Option<PointFormat>,
    /// Text: the field delimiter. `None` detects it from the first lines (comma, semicolon,
    /// tab, `|`, or runs of spaces).
    pub delimiter: Option<u8>,
    /// Text: whether the first non-comment line is a header. `None` detects it (a line with a
    /// field that is not a number is a header).
    pub header: Option<bool>,
    /// Text: the x, y and z columns. `None` means the header's `x`/`y`/`z` (or `easting`,
    /// `lon`, ...) columns, or columns 1, 2, 3 without a header. A file without a z column
    /// gets z = 0 and [`PointCloud::has_z`] false.
    pub x_column: Option<Column>,
    /// See [`ReadOptions::x_column`].
    pub y_column: Option<Column>,
    /// See [`ReadOptions::x_column`].
    pub z_column: Option<Column>,
    /// LAS/LAZ: check the points against the header's point count and bounding box (default
    /// true). A mismatch is an error of kind `truncated` or `corrupt`.
    pub check_header: bool,
    /// LAZ: threads that decompress LASzip chunks side by side (`laz`'s parallel decompressor,
    /// on a rayon pool of this size); 0 means all cores, 1 (the default) one thread. The points
    /// are the same, in the same order, for any value; files without a chunk table are
    /// decoded on one thread.
    pub threads: usize,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            classes: None,
            format: None,
            delimiter: None,
            header: None,
            x_column: None,
            y_column: None,
            z_column: None,
            check_header: true,
            threads: 1,
        }
    }
}

impl ReadOptions {
    /// Keeps only these classification codes.
    pub fn classes(mut self, classes: Vec<u8>) -> Self {
        self.classes = Some(classes);
        self
    }
    /// Sets the format instead of detecting it.
    pub fn format(mut self, format: PointFormat) -> Self {
        self.format = Some(format);
        self
    }
    /// Sets the text delimiter.
    pub fn delimiter(mut self, delimiter: u8) -> Self {
        self.delimiter = Some(delimiter);
        self
    }
    /// Says whether a text file has a header line.
    pub fn header(mut self, header: bool) -> Self {
        self.header = Some(header);
        self
    }
    /// Chooses the text columns of x, y and (optionally) z.
    pub fn columns(mut self, x: Column, y: Column, z: Option<Column>) -> Self {
        self.x_column = Some(x);
        self.y_column = Some(y);
        self.z_column = z;
        self
    }
    /// Turns the LAS header consistency check on or off.
    pub fn check_header(mut self, check: bool) -> Self {
        self.check_header = check;
        self
    }
    /// LAZ: decompresses with this many threads (0: all cores); see [`ReadOptions::threads`].
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = threads;
        self
    }
}

/// Facts about the file a [`PointCloud`] came from.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct SourceInfo {
    /// The format read (`None` only for clouds built in memory).
    pub format: Option<PointFormat>,
    /// Points in the file, before the class filter.
    pub points_in_file: u64,
    /// Points dropped by [`ReadOptions::classes`].
    pub filtered_out: u64,
    /// LAS version, e.g. `1.4`.
    pub las_version: Option<String>,
    /// LAS point format number (0–10).
    pub las_point_format: Option<u8>,
    /// Text: the 1-based line number of every kept point is not stored; this is the number of
    /// header and comment lines skipped.
    pub skipped_lines: u64,
}

/// Points read from a file: columns of equal length.
///
/// Coordinates are `f64` in the file's units (LAS: scaled and offset, as `X·scale + offset`).
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct PointCloud {
    /// x, y of every point, in file order (after the class filter).
    pub xy: Vec<[f64; 2]>,
    /// z of every point (0 when the file has none, see [`PointCloud::has_z`]).
    pub z: Vec<f64>,
    /// False when the file has no z (text with two columns, PLY without `z`).
    pub has_z: bool,
    /// LAS classification code of every point (also PLY/CSV `classification` columns).
    pub classification: Option<Vec<u8>>,
    /// LAS intensity of every point (also PLY/CSV `intensity` columns).
    pub intensity: Option<Vec<u16>>,
    /// The coordinate reference system, when the file names one.
    pub crs: Option<Crs>,
    /// Where the points came from.
    pub source: SourceInfo,
}

impl PointCloud {
    /// A cloud from coordinates in memory.
    pub fn from_xyz(xy: Vec<[f64; 2]>, z: Option<Vec<f64>>) -> PointCloud {
        let has_z = z.is_some();
        let z = z.unwrap_or_else(|| vec![0.0; xy.len()]);
        assert_eq!(xy.len(), z.len(), "one z per point");
        PointCloud {
            xy,
            z,
            has_z,
            ..PointCloud::default()
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.xy.len()
    }

    /// True if there are no points.
    pub fn is_empty(&self) -> bool {
        self.xy.is_empty()
    }

    /// Bounding box `[xmin, ymin, xmax, ymax]` (NaN-free input assumed; infinities for none).
    pub fn bbox(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in &self.xy {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].min(p[1]);
            b[2] = b[2].max(p[0]);
            b[3] = b[3].max(p[1]);
        }
        b
    }

    /// Range of z, `[min, max]`.
    pub fn z_range(&self) -> [f64; 2] {
        self.z
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |r, &z| {
                [r[0].min(z), r[1].max(z)]
            })
    }

    /// The points where `keep[i]` is true, with all their attributes (`keep` has one entry per
    /// point).
    ///
    /// ```
    /// use tingrow_io::PointCloud;
    /// let cloud = PointCloud::from_xyz(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], Some(vec![1.0, 2.0, 3.0]));
    /// let two = cloud.subset(&[true, false, true]);
    /// assert_eq!(two.z, vec![1.0, 3.0]);
    /// ```
    pub fn subset(&self, keep: &[bool]) -> PointCloud {
        assert_eq!(keep.len(), self.len(), "one flag per point");
        fn pick<T: Copy>(v: &[T], keep: &[bool]) -> Vec<T> {
            v.iter()
                .zip(keep)
                .filter(|(_, &k)| k)
                .map(|(x, _)| *x)
                .collect()
        }
        let mut out = PointCloud {
            xy: pick(&self.xy, keep),
            z: pick(&self.z, keep),
            has_z: self.has_z,
            classification: self.classification.as_deref().map(|c| pick(c, keep)),
            intensity: self.intensity.as_deref().map(|c| pick(c, keep)),
            crs: self.crs.clone(),
            source: self.source.clone(),
        };
        out.source.filtered_out += (self.len() - out.len()) as u64;
        out
    }

    /// Keeps the points whose classification is in `classes`. Errors if there is no
    /// classification column.
    pub(crate) fn retain_classes(&mut self, path: &Path, classes: &[u8]) -> Result<(), IoError> {
        let Some(class) = self.classification.as_ref() else {
            return Err(IoError::new(
                IoErrorKind::InvalidOption,
                path,
                "a class filter was given but the file has no classification",
            ));
        };
        let mut keep = [false; 256];
        for &c in classes {
            keep[c as usize] = true;
        }
        let mask: Vec<bool> = class.iter().map(|&c| keep[c as usize]).collect();
        let before = self.xy.len();
        retain_by(&mut self.xy, &mask);
        retain_by(&mut self.z, &mask);
        if let Some(v) = self.classification.as_mut() {
            retain_by(v, &mask);
        }
        if let Some(v) = self.intensity.as_mut() {
            retain_by(v, &mask);
        }
        self.source.filtered_out += (before - self.xy.len()) as u64;
        Ok(())
    }
}

fn retain_by<T>(v: &mut Vec<T>, mask: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        mask[i - 1]
    });
    v.shrink_to_fit();
}

/// Reads a point file: LAS/LAZ (1.0–1.4, point formats 0–10), delimited text (CSV, TXT, XYZ)
/// or PLY (ASCII and binary). The format comes from [`ReadOptions::format`] or the extension.
///
/// Errors are one-line [`IoError`]s naming the file and, for text, the line. A corrupt or
/// truncated LAS/LAZ file is an error, never a panic: decoder panics are contained and the
/// points are checked against the header's count and bounding box. A NaN or infinite
/// coordinate is an error of kind `non-finite`.
///
/// ```
/// use std::path::Path;
/// use tingrow_io::{read_points, ReadOptions};
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// # let path = dir.path().join("points.csv");
/// # std::fs::write(&path, "x,y,z\n0,0,1\n1,0,2\n0,1,3\n").unwrap();
/// let cloud = read_points(&path, &ReadOptions::default())?;
/// assert_eq!(cloud.xy, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
/// assert_eq!(cloud.z, vec![1.0, 2.0, 3.0]);
/// # Ok(()) }
/// ```
pub fn read_points(path: &Path, options: &ReadOptions) -> Result<PointCloud, IoError> {
    read_points_with(path, options, &NoControl)
}

/// [`read_points`] with progress reporting and cancellation: `control.keep_going(done, total)`
/// is called every few hundred thousand points (units: points for LAS/LAZ and PLY, bytes for
/// text). Returning `false` stops with an error of kind `cancelled`.
pub fn read_points_with(
    path: &Path,
    options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let format = match options.format.or_else(|| PointFormat::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(unknown_extension(path, "las, laz, csv, txt, xyz, ply"));
        }
    };
    let meta = std::fs::metadata(path).map_err(|e| IoError::from_io(path, e))?;
    if meta.is_dir() {
        return Err(IoError::new(
            IoErrorKind::Io,
            path,
            "is a folder, not a point file",
        ));
    }
    let mut cloud = match format {
        PointFormat::Las | PointFormat::Laz => las_format::read(path, options, control)?,
        PointFormat::Text => text::read(path, options, control)?,
        PointFormat::Ply => ply::read_points(path, options, control)?,
    };
    cloud.source.format = Some(format);
    if let Some(classes) = &options.classes {
        if !matches!(format, PointFormat::Las | PointFormat::Laz) {
            cloud.retain_classes(path, classes)?;
        }
    }
    Ok(cloud)
}

/// What a point file's header says about its points, read without decoding them: the point
/// count (before any class filter) and the bounding box `[xmin, ymin, xmax, ymax]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointExtent {
    /// Points the header announces.
    pub count: u64,
    /// The header's bounding box (writers round it to the coordinate scale).
    pub bbox: [f64; 4],
}

/// The header's [`PointExtent`] of a LAS/LAZ file (what the streaming engine lays its grid
/// out with before reading a point); `None` for formats without one (text, PLY) and for LAS
/// headers that leave the bounds unset.
pub fn point_extent(path: &Path, options: &ReadOptions) -> Result<Option<PointExtent>, IoError> {
    match options.format.or_else(|| PointFormat::from_path(path)) {
        Some(PointFormat::Las | PointFormat::Laz) => {
            Ok(las_format::header_extent(path)?.map(|(count, bbox)| PointExtent { count, bbox }))
        }
        _ => Ok(None),
    }
}

/// Reads several point files in the order given and concatenates their points in that order
/// ([`concatenate`]); folders and patterns are expanded first ([`crate::expand_inputs`]): what every command that reads points does with its INPUTs, and what
/// `tingrow.read_points` does with a list. `control` sees each file's progress in turn.
///
/// ```
/// use tingrow_io::{read_points_many, ReadOptions};
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
/// std::fs::write(&a, "x,y,z\n0,0,1\n1,0,2\n").unwrap();
/// std::fs::write(&b, "x,y,z\n0,1,3\n").unwrap();
/// let cloud = read_points_many(&[&a, &b], &ReadOptions::default(), &tingrow::NoControl)?;
/// assert_eq!(cloud.xy, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
/// assert_eq!(cloud.source.points_in_file, 3);
/// # Ok(()) }
/// ```
pub fn read_points_many<P: AsRef<Path>>(
    paths: &[P],
    options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let paths = crate::expand_inputs(paths)?;
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        let cloud = read_points_with(&p, options, control)?;
        parts.push((p, cloud));
    }
    concatenate(parts)
}

/// True if two CRSs name the same system: by EPSG code when both have one, else by WKT and
/// name.
fn same_crs(a: &Crs, b: &Crs) -> bool {
    match (a.epsg, b.epsg) {
        (Some(x), Some(y)) => x == y,
        _ => a.wkt == b.wkt && a.name == b.name,
    }
}

/// Concatenates the clouds of several inputs in the order given (the path is each one's file,
/// for errors). A file without a CRS takes the others'; two different CRSs, or files with and
/// without z, are refused with an error of kind [`IoErrorKind::MixedInputs`] about the later
/// file. Classification and intensity are kept only when every input has them; the
/// [`SourceInfo`] counts are summed, and its format, LAS version and point format are kept
/// where all inputs agree (else `None`).
///
/// # Panics
/// If `parts` is empty.
pub fn concatenate(parts: Vec<(PathBuf, PointCloud)>) -> Result<PointCloud, IoError> {
    let mut it = parts.into_iter();
    let (first_path, mut out) = it.next().expect("at least one input");
    let mut crs_from = first_path.clone();
    for (path, c) in it {
        match (&out.crs, &c.crs) {
            (Some(a), Some(b)) if !same_crs(a, b) => {
                return Err(IoError::new(
                    IoErrorKind::MixedInputs,
                    &path,
                    format!(
                        "mixed CRSs: this file has {b}, {} has {a}; give inputs in one CRS",
                        crs_from.display()
                    ),
                ))
            }
            (None, Some(_)) => {
                out.crs = c.crs.clone();
                crs_from = path.clone();
            }
            _ => {}
        }
        if out.has_z != c.has_z {
            let (this, first) = if c.has_z {
                ("has z", "has none")
            } else {
                ("has no z", "has z")
            };
            return Err(IoError::new(
                IoErrorKind::MixedInputs,
                &path,
                format!(
                    "this file {this} and {} {first}: give inputs that all have z or all lack it",
                    first_path.display()
                ),
            ));
        }
        out.xy.extend_from_slice(&c.xy);
        out.z.extend_from_slice(&c.z);
        out.classification = match (out.classification.take(), c.classification) {
            (Some(mut a), Some(b)) => {
                a.extend_from_slice(&b);
                Some(a)
            }
            _ => None,
        };
        out.intensity = match (out.intensity.take(), c.intensity) {
            (Some(mut a), Some(b)) => {
                a.extend_from_slice(&b);
                Some(a)
            }
            _ => None,
        };
        if out.source.format != c.source.format {
            out.source.format = None;
        }
        if out.source.las_version != c.source.las_version {
            out.source.las_version = None;
        }
        if out.source.las_point_format != c.source.las_point_format {
            out.source.las_point_format = None;
        }
        out.source.points_in_file += c.source.points_in_file;
        out.source.filtered_out += c.source.filtered_out;
        out.source.skipped_lines += c.source.skipped_lines;
    }
    Ok(out)
}

pub(crate) fn unknown_extension(path: &Path, known: &str) -> IoError {
    let what = match path.extension().and_then(|e| e.to_str()) {
        Some(ext) => format!("unknown file extension '.{ext}'"),
        None => "no file extension".to_string(),
    };
    IoError::new(
        IoErrorKind::UnknownFormat,
        path,
        format!("{what} (known: {known}; or give the format)"),
    )
}

pub(crate) fn cancelled(path: &Path) -> IoError {
    IoError::new(IoErrorKind::Cancelled, path, "cancelled")
}
