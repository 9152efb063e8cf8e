//! Delimited text point files (CSV, TXT, XYZ, PTS): delimiter and header detection, column
//! choice, and a line-numbered error for every bad value. Also the text writers (points and
//! triangle indices). This module never guesses a value: a field that is not a finite number
//! is an error naming the line and column.
//!
//! Delimited files are read as RFC 4180 CSV by the `csv` crate (quoted fields may hold the
//! delimiter, doubled quotes and line breaks); whitespace-separated files are split at runs
//! of blanks. Comments start with `#`, `%` or `//`, except that a first `//` line with names
//! (CloudCompare's `//X,Y,Z,Intensity,Classification`) is the header.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use tingrow::Control;

use crate::error::{IoError, IoErrorKind, Location};
use crate::output::{write_err, PendingFile};
use crate::points::{cancelled, Column, PointCloud, ReadOptions};

/// How fields are separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Delimiter {
    Byte(u8),
    Whitespace,
}

const X_NAMES: &[&str] = &["x", "easting", "east", "e", "lon", "long", "longitude"];
const Y_NAMES: &[&str] = &["y", "northing", "north", "n", "lat", "latitude"];
const Z_NAMES: &[&str] = &["z", "elevation", "elev", "height", "h", "alt", "altitude"];
const CLASS_NAMES: &[&str] = &["classification", "class"];
const INTENSITY_NAMES: &[&str] = &["intensity"];

fn split(line: &str, delim: Delimiter) -> Vec<&str> {
    let fields: Vec<&str> = match delim {
        Delimiter::Whitespace => line.split_ascii_whitespace().collect(),
        Delimiter::Byte(b) => line.split(b as char).collect(),
    };
    fields.into_iter().map(clean_field).collect()
}

fn clean_field(f: &str) -> &str {
    let f = f.trim();
    if f.len() >= 2 && f.starts_with('"') && f.ends_with('"') {
        f[1..f.len() - 1].trim()
    } else {
        f
    }
}

fn detect_delimiter(line: &str) -> Delimiter {
    for b in [b'\t', b';', b',', b'|'] {
        if line.as_bytes().contains(&b) {
            return Delimiter::Byte(b);
        }
    }
    Delimiter::Whitespace
}

fn is_comment(line: &str) -> bool {
    line.starts_with('#') || line.starts_with("//") || line.starts_with('%')
}

/// The columns to read, resolved against the header.
struct Layout {
    x: usize,
    y: usize,
    z: Option<usize>,
    class: Option<usize>,
    intensity: Option<usize>,
    names: Vec<String>,
}

impl Layout {
    fn needed(&self) -> usize {
        [
            Some(self.x),
            Some(self.y),
            self.z,
            self.class,
            self.intensity,
        ]
        .into_iter()
        .flatten()
        .max()
        .unwrap_or(0)
            + 1
    }
    fn name(&self, col: usize) -> String {
        match self.names.get(col) {
            Some(n) if !n.is_empty() => format!("column {} ({})", col + 1, n),
            _ => format!("column {}", col + 1),
        }
    }
}

fn find_named(names: &[String], wanted: &[&str]) -> Option<usize> {
    wanted
        .iter()
        .find_map(|w| names.iter().position(|n| n.eq_ignore_ascii_case(w)))
}

fn resolve(
    path: &Path,
    spec: &Option<Column>,
    names: &[String],
    defaults: &[&str],
    fallback: Option<usize>,
    what: &str,
) -> Result<Option<usize>, IoError> {
    match spec {
        Some(Column::Index(i)) => Ok(Some(*i)),
        Some(Column::Name(n)) => match names.iter().position(|h| h.eq_ignore_ascii_case(n)) {
            Some(i) => Ok(Some(i)),
            None if names.is_empty() => Err(IoError::new(
                IoErrorKind::InvalidOption,
                path,
                format!(
                    "the {what} column '{n}' was asked for by name but the file has no header line"
                ),
            )),
            None => Err(IoError::new(
                IoErrorKind::InvalidOption,
                path,
                format!(
                    "no column named '{n}' for {what} (the header has: {})",
                    names.join(", ")
                ),
            )),
        },
        None if names.is_empty() => Ok(fallback),
        None => Ok(
            find_named(names, defaults).or(if find_named(names, X_NAMES).is_none() {
                fallback
            } else {
                None
            }),
        ),
    }
}

/// Where the next record's fields come from: lines split at runs of blanks, or an RFC 4180
/// CSV reader (quoted fields may hold the delimiter, doubled quotes and line breaks).
enum Records<R: std::io::Read> {
    Whitespace {
        reader: R,
        buf: Vec<u8>,
        line: u64,
        bytes: u64,
    },
    Csv {
        reader: csv::Reader<R>,
        record: csv::StringRecord,
        /// Lines before the CSV reader's first line.
        offset: u64,
    },
}

impl<R: BufRead> Records<R> {
    /// The next record's fields (trimmed, outer quotes removed) and its 1-based line, or
    /// `None` at the end. Blank lines and `#`, `%` and `//` comments are skipped (counted in
    /// `skipped`).
    fn next(
        &mut self,
        path: &Path,
        skipped: &mut u64,
    ) -> Result<Option<(u64, Vec<String>)>, IoError> {
        loop {
            match self {
                Records::Whitespace {
                    reader,
                    buf,
                    line,
                    bytes,
                } => {
                    buf.clear();
                    let n = reader
                        .read_until(b'\n', buf)
                        .map_err(|e| IoError::from_io(path, e).at(Location::Line(*line + 1)))?;
                    if n == 0 {
                        return Ok(None);
                    }
                    *line += 1;
                    *bytes += n as u64;
                    let text = std::str::from_utf8(buf).map_err(|_| not_utf8(path, *line))?;
                    let text = text.trim();
                    if text.is_empty() || is_comment(text) {
                        *skipped += 1;
                        continue;
                    }
                    return Ok(Some((
                        *line,
                        split(text, Delimiter::Whitespace)
                            .into_iter()
                            .map(str::to_string)
                            .collect(),
                    )));
                }
                Records::Csv {
                    reader,
                    record,
                    offset,
                } => {
                    let more = reader
                        .read_record(record)
                        .map_err(|e| csv_error(path, &e, *offset))?;
                    if !more {
                        return Ok(None);
                    }
                    let line = *offset + record.position().map_or(0, |p| p.line());
                    let first = record.get(0).unwrap_or("").trim();
                    if (record.len() <= 1 && first.is_empty()) || is_comment(first) {
                        *skipped += 1;
                        continue;
                    }
                    return Ok(Some((
                        line,
                        record.iter().map(|f| clean_field(f).to_string()).collect(),
                    )));
                }
            }
        }
    }

    fn bytes_done(&self) -> u64 {
        match self {
            Records::Whitespace { bytes, .. } => *bytes,
            Records::Csv { reader, .. } => reader.position().byte(),
        }
    }
}

fn not_utf8(path: &Path, line: u64) -> IoError {
    IoError::new(
        IoErrorKind::Parse,
        path,
        "not UTF-8 text (is this a binary file?)",
    )
    .at(Location::Line(line))
}

fn csv_error(path: &Path, e: &csv::Error, offset: u64) -> IoError {
    let line = e.position().map(|p| offset + p.line());
    let err = match e.kind() {
        csv::ErrorKind::Utf8 { .. } => IoError::new(
            IoErrorKind::Parse,
            path,
            "not UTF-8 text (is this a binary file?)",
        ),
        csv::ErrorKind::Io(io) => {
            IoError::from_io(path, std::io::Error::new(io.kind(), io.to_string()))
        }
        _ => IoError::new(IoErrorKind::Parse, path, format!("bad CSV: {e}")),
    };
    match line {
        Some(l) => err.at(Location::Line(l)),
        None => err,
    }
}

/// The fields of one line as the CSV reader would split it (for the header and detection).
fn csv_fields(line: &str, delimiter: u8) -> Vec<String> {
    let mut r = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        .from_reader(line.as_bytes());
    let mut rec = csv::StringRecord::new();
    match r.read_record(&mut rec) {
        Ok(true) => rec.iter().map(|f| clean_field(f).to_string()).collect(),
        _ => split(line, Delimiter::Byte(delimiter))
            .into_iter()
            .map(str::to_string)
            .collect(),
    }
}

/// The fields of a line with the delimiter `d`.
fn fields_of(line: &str, d: Delimiter) -> Vec<String> {
    match d {
        Delimiter::Whitespace => split(line, d).into_iter().map(str::to_string).collect(),
        Delimiter::Byte(b) => csv_fields(line, b),
    }
}

pub(crate) fn read(
    path: &Path,
    options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let total = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut buf: Vec<u8> = Vec::with_capacity(256);
    let mut line_no: u64 = 0;
    let mut skipped: u64 = 0;
    let mut delim = options.delimiter.map(|b| {
        if b == b' ' {
            Delimiter::Whitespace
        } else {
            Delimiter::Byte(b)
        }
    });
    // The first line that is not blank or a comment decides the delimiter and whether there
    // is a header. A `//` line whose fields are not all numbers is a header too (CloudCompare
    // writes `//X,Y,Z,Intensity,Classification`).
    let (first_line, first) = loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| IoError::from_io(path, e).at(Location::Line(line_no + 1)))?;
        if n == 0 {
            break (line_no, None);
        }
        line_no += 1;
        let line = std::str::from_utf8(&buf).map_err(|_| not_utf8(path, line_no))?;
        let line = line.trim_start_matches('\u{feff}').trim();
        if line.is_empty() {
            skipped += 1;
            continue;
        }
        if let Some(rest) = line.strip_prefix("//") {
            let d = delim.unwrap_or_else(|| detect_delimiter(rest));
            let fields = fields_of(rest.trim(), d);
            let named = fields.iter().any(|f| f.parse::<f64>().is_err());
            if named && options.header != Some(false) && fields.len() >= 2 {
                delim = Some(d);
                break (line_no, Some((fields, true)));
            }
            skipped += 1;
            continue;
        }
        if is_comment(line) {
            skipped += 1;
            continue;
        }
        let d = *delim.get_or_insert_with(|| detect_delimiter(line));
        let fields = fields_of(line, d);
        let all_numeric = fields.iter().all(|f| f.parse::<f64>().is_ok());
        let is_header = options.header.unwrap_or(!all_numeric);
        break (line_no, Some((fields, is_header)));
    };
    let mut cloud = PointCloud {
        has_z: false,
        ..PointCloud::default()
    };
    let Some((fields, is_header)) = first else {
        cloud.source.skipped_lines = skipped;
        return Ok(cloud);
    };
    let d = delim.expect("set with the first line");
    let names: Vec<String> = if is_header {
        fields.clone()
    } else {
        Vec::new()
    };
    let width = fields.len();
    let x = resolve(path, &options.x_column, &names, X_NAMES, Some(0), "x")?;
    let y = resolve(path, &options.y_column, &names, Y_NAMES, Some(1), "y")?;
    let z_fallback = if width >= 3 && options.x_column.is_none() {
        Some(2)
    } else {
        None
    };
    let z = resolve(path, &options.z_column, &names, Z_NAMES, z_fallback, "z")?;
    let (Some(x), Some(y)) = (x, y) else {
        return Err(IoError::new(
            IoErrorKind::InvalidOption,
            path,
            format!(
                "cannot tell the x and y columns from the header ({}); choose them by option",
                shorten(&names.join(", "))
            ),
        )
        .at(Location::Line(first_line)));
    };
    let layout = Layout {
        x,
        y,
        z,
        class: find_named(&names, CLASS_NAMES),
        intensity: find_named(&names, INTENSITY_NAMES),
        names,
    };
    if !is_header && width < 2 {
        return Err(IoError::new(
            IoErrorKind::Parse,
            path,
            format!(
                "found {width} column, need at least x and y (delimiter detected: {})",
                delimiter_name(d)
            ),
        )
        .at(Location::Line(first_line)));
    }
    cloud.has_z = layout.z.is_some();
    let mut class: Vec<u8> = Vec::new();
    let mut intensity: Vec<u16> = Vec::new();
    let mut add = |line: u64, fields: &[String]| -> Result<(), IoError> {
        if fields.len() < layout.needed() {
            let missing = [
                Some(layout.x),
                Some(layout.y),
                layout.z,
                layout.class,
                layout.intensity,
            ]
            .into_iter()
            .flatten()
            .find(|&c| c >= fields.len())
            .unwrap_or(fields.len());
            return Err(IoError::new(
                IoErrorKind::Parse,
                path,
                format!(
                    "missing value for {} (found {} fields, delimiter {})",
                    layout.name(missing),
                    fields.len(),
                    delimiter_name(d)
                ),
            )
            .at(Location::Line(line)));
        }
        let x = number(path, line, &layout, fields, layout.x)?;
        let y = number(path, line, &layout, fields, layout.y)?;
        let z = match layout.z {
            Some(c) => number(path, line, &layout, fields, c)?,
            None => 0.0,
        };
        cloud.xy.push([x, y]);
        cloud.z.push(z);
        if let Some(c) = layout.class {
            class.push(integer(path, line, &layout, fields, c, 255)? as u8);
        }
        if let Some(c) = layout.intensity {
            intensity.push(integer(path, line, &layout, fields, c, 65535)? as u16);
        }
        Ok(())
    };
    if is_header {
        skipped += 1;
    } else {
        add(first_line, &fields)?;
    }
    let mut records = match d {
        Delimiter::Whitespace => Records::Whitespace {
            reader,
            buf,
            line: first_line,
            bytes: 0,
        },
        Delimiter::Byte(b) => Records::Csv {
            reader: csv::ReaderBuilder::new()
                .delimiter(b)
                .has_headers(false)
                .flexible(true)
                .from_reader(reader),
            record: csv::StringRecord::new(),
            offset: first_line,
        },
    };
    let mut count: u64 = 0;
    while let Some((line, fields)) = records.next(path, &mut skipped)? {
        add(line, &fields)?;
        count += 1;
        if count % 65536 == 0 && !control.keep_going(records.bytes_done(), total) {
            return Err(cancelled(path));
        }
    }
    if layout.class.is_some() {
        cloud.classification = Some(class);
    }
    if layout.intensity.is_some() {
        cloud.intensity = Some(intensity);
    }
    cloud.source.points_in_file = cloud.xy.len() as u64;
    cloud.source.skipped_lines = skipped;
    Ok(cloud)
}

fn delimiter_name(d: Delimiter) -> &'static str {
    match d {
        Delimiter::Whitespace => "spaces",
        Delimiter::Byte(b'\t') => "tab",
        Delimiter::Byte(b',') => "','",
        Delimiter::Byte(b';') => "';'",
        Delimiter::Byte(b'|') => "'|'",
        Delimiter::Byte(_) => "custom",
    }
}

fn number(
    path: &Path,
    line: u64,
    layout: &Layout,
    fields: &[String],
    col: usize,
) -> Result<f64, IoError> {
    let f = fields[col].as_str();
    if f.is_empty() {
        return Err(IoError::new(
            IoErrorKind::Parse,
            path,
            format!("missing value in {}", layout.name(col)),
        )
        .at(Location::Line(line)));
    }
    match f.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(IoError::new(
            IoErrorKind::NonFinite,
            path,
            format!(
                "'{}' in {} is not a finite number",
                shorten(f),
                layout.name(col)
            ),
        )
        .at(Location::Line(line))),
        Err(_) => Err(IoError::new(
            IoErrorKind::Parse,
            path,
            format!("'{}' in {} is not a number", shorten(f), layout.name(col)),
        )
        .at(Location::Line(line))),
    }
}

fn integer(
    path: &Path,
    line: u64,
    layout: &Layout,
    fields: &[String],
    col: usize,
    max: u32,
) -> Result<u32, IoError> {
    let v = number(path, line, layout, fields, col)?;
    if v < 0.0 || v > max as f64 || v.fract() != 0.0 {
        return Err(IoError::new(
            IoErrorKind::Parse,
            path,
            format!(
                "'{}' in {} is not an integer from 0 to {max}",
                shorten(&fields[col]),
                layout.name(col)
            ),
        )
        .at(Location::Line(line)));
    }
    Ok(v as u32)
}

pub(crate) use crate::error::shorten;

/// Writes points as CSV `x,y,z` (plus `classification`, `intensity` when present), every
/// value the shortest decimal that reads back to the same `f64`.
pub(crate) fn write_points(path: &Path, cloud: &PointCloud) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    let mut w = pending.writer()?;
    let err = write_err(path);
    let mut header = String::from("x,y");
    if cloud.has_z {
        header.push_str(",z");
    }
    if cloud.classification.is_some() {
        header.push_str(",classification");
    }
    if cloud.intensity.is_some() {
        header.push_str(",intensity");
    }
    writeln!(w, "{header}").map_err(&err)?;
    for i in 0..cloud.len() {
        let [x, y] = cloud.xy[i];
        write!(w, "{x},{y}").map_err(&err)?;
        if cloud.has_z {
            write!(w, ",{}", cloud.z[i]).map_err(&err)?;
        }
        if let Some(c) = &cloud.classification {
            write!(w, ",{}", c[i]).map_err(&err)?;
        }
        if let Some(c) = &cloud.intensity {
            write!(w, ",{}", c[i]).map_err(&err)?;
        }
        w.write_all(b"\n").map_err(&err)?;
    }
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

/// Reads a text file line by line with 1-based line numbers, calling `f(line_no, line)` on
/// every line with its end of line removed. Shared by the text mesh readers.
pub(crate) fn for_each_line(
    path: &Path,
    mut f: impl FnMut(u64, &str) -> Result<bool, IoError>,
) -> Result<(), IoError> {
    let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut buf = Vec::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| IoError::from_io(path, e))?;
        if n == 0 {
            return Ok(());
        }
        line_no += 1;
        let line = std::str::from_utf8(&buf).map_err(|_| {
            IoError::new(IoErrorKind::Parse, path, "not UTF-8 text").at(Location::Line(line_no))
        })?;
        if !f(line_no, line.trim_start_matches('\u{feff}').trim())? {
            return Ok(());
        }
    }
}

/// Parses a finite number, or says which line has a bad `what`.
pub(crate) fn parse_f64(
    path: &Path,
    line: u64,
    token: Option<&str>,
    what: &str,
) -> Result<f64, IoError> {
    let Some(t) = token else {
        return Err(
            IoError::new(IoErrorKind::Parse, path, format!("missing {what}"))
                .at(Location::Line(line)),
        );
    };
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(IoError::new(
            IoErrorKind::NonFinite,
            path,
            format!("{what} '{}' is not finite", shorten(t)),
        )
        .at(Location::Line(line))),
        Err(_) => Err(IoError::new(
            IoErrorKind::Parse,
            path,
            format!("{what} '{}' is not a number", shorten(t)),
        )
        .at(Location::Line(line))),
    }
}

/// Parses a non-negative integer index, or says which line has a bad `what`.
pub(crate) fn parse_index(
    path: &Path,
    line: u64,
    token: Option<&str>,
    what: &str,
) -> Result<i64, IoError> {
    let Some(t) = token else {
        return Err(
            IoError::new(IoErrorKind::Parse, path, format!("missing {what}"))
                .at(Location::Line(line)),
        );
    };
    t.parse::<i64>().map_err(|_| {
        IoError::new(
            IoErrorKind::Parse,
            path,
            format!("{what} '{}' is not an integer", shorten(t)),
        )
        .at(Location::Line(line))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delimiters() {
        assert_eq!(detect_delimiter("1,2,3"), Delimiter::Byte(b','));
        assert_eq!(detect_delimiter("1;2;3"), Delimiter::Byte(b';'));
        assert_eq!(detect_delimiter("1\t2"), Delimiter::Byte(b'\t'));
        assert_eq!(detect_delimiter("1  2 3"), Delimiter::Whitespace);
        assert_eq!(
            split("1  2   3", Delimiter::Whitespace),
            vec!["1", "2", "3"]
        );
        assert_eq!(split("\"x\", \"y\"", Delimiter::Byte(b',')), vec!["x", "y"]);
    }
}
