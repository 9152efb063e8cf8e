//! Command-line options for reading a point file, shared by the commands that read one, and
//! the loading step with its progress bar.

use std::path::Path;
use std::time::Instant;

use clap::Args;
use tingrow_io::{Column, PointCloud, PointFormat, ReadOptions};

use crate::context::Context;
use crate::error::CliError;

/// How to read the point file.
#[derive(Args, Clone, Debug, Default)]
pub struct PointOptions {
    /// Keep only points of these classes (LAS classification codes, comma-separated: 2 = ground, 6 = building).
    #[arg(long = "class", value_name = "CODES", value_delimiter = ',')]
    pub classes: Vec<u8>,

    /// Point file format instead of the one its extension says: las, laz, csv, ply.
    #[arg(long, value_name = "FORMAT")]
    pub input_format: Option<String>,

    /// Text input: field delimiter (',', ';', '|', 'tab' or 'space'); detected by default.
    #[arg(long, value_name = "DELIM")]
    pub delimiter: Option<String>,

    /// Text input: whether the first line is a header: auto, yes, no.
    #[arg(long, value_name = "WHEN", default_value = "auto")]
    pub text_header: String,

    /// Text input: the x, y (and z) columns, by header name or 1-based number, e.g. `--columns 2,3,4` or `--columns E,N,H`.
    #[arg(long, value_name = "X,Y[,Z]", value_delimiter = ',', num_args = 1)]
    pub columns: Vec<String>,

    /// LAS/LAZ input: do not check the points against the header's count and bounding box.
    #[arg(long)]
    pub no_header_check: bool,
}

impl PointOptions {
    pub fn read_options(&self) -> Result<ReadOptions, CliError> {
        let mut o = ReadOptions::default().check_header(!self.no_header_check);
        if !self.classes.is_empty() {
            o = o.classes(self.classes.clone());
        }
        if let Some(f) = &self.input_format {
            let format = PointFormat::from_name(f).ok_or_else(|| {
                CliError::new(format!(
                    "--input-format: unknown format '{f}' (expected las, laz, csv or ply)"
                ))
            })?;
            o = o.format(format);
        }
        if let Some(d) = &self.delimiter {
            let b = match d.as_str() {
                "tab" | "\\t" => b'\t',
                "space" | " " => b' ',
                s if s.len() == 1 => s.as_bytes()[0],
                s => {
                    return Err(CliError::new(format!(
                        "--delimiter: '{s}' is not one character (or 'tab', 'space')"
                    )))
                }
            };
            o = o.delimiter(b);
        }
        match self.text_header.as_str() {
            "auto" => {}
            "yes" => o = o.header(true),
            "no" => o = o.header(false),
            s => {
                return Err(CliError::new(format!(
                    "--text-header: '{s}' (expected auto, yes or no)"
                )))
            }
        }
        match self.columns.len() {
            0 => {}
            2 | 3 => {
                let col = |s: &String| s.parse::<Column>().expect("infallible");
                o = o.columns(
                    col(&self.columns[0]),
                    col(&self.columns[1]),
                    self.columns.get(2).map(col),
                );
            }
            n => {
                return Err(CliError::new(format!(
                    "--columns: give 2 or 3 columns (x,y[,z]), got {n}"
                )))
            }
        }
        Ok(o)
    }
}

/// Reads a point file with a progress bar; returns the cloud and the seconds it took.
pub fn load(
    ctx: &Context,
    path: &Path,
    options: &PointOptions,
) -> Result<(PointCloud, f64), CliError> {
    let read_options = options.read_options()?;
    let t = Instant::now();
    let progress = ctx.progress("reading");
    let cloud = tingrow_io::read_points_with(path, &read_options, &progress)?;
    progress.finish();
    if cloud.is_empty() && !options.classes.is_empty() {
        return Err(CliError::new(format!(
            "{}: no point has class {} ({} points in the file)",
            path.display(),
            options
                .classes
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(" or "),
            cloud.source.points_in_file
        )));
    }
    Ok((cloud, t.elapsed().as_secs_f64()))
}
