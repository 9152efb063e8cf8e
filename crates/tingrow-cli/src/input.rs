//! Command-line options for reading point files, shared by the commands that read them, and
//! the one loading step ([`load_inputs`]) with its progress bar: one or more INPUTs read in
//! the order given, points concatenated in that order; an INPUT that is a mesh file gives its
//! triangles as they are (a trimmed TIN).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use tingrow_io::{Column, PointCloud, PointFormat, ReadOptions};

use crate::context::Context;
use crate::error::CliError;

/// How to read the point file.
#[derive(Args, Clone, Debug, Default)]
pub struct PointOptions {
    /// Keep only points of these classes: ASPRS LAS 1.4 names or codes, comma-separated (ground or 2, low-vegetation, building, water, road-surface, ...).
    #[arg(long = "class", value_name = "CLASSES", value_delimiter = ',')]
    pub classes: Vec<String>,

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

/// A `--class` value: a LAS 1.4 class name in kebab case or a code 0–255.
fn parse_class(s: &str) -> Result<u8, CliError> {
    tingrow_io::class_code(s).ok_or_else(|| {
        CliError::new(format!(
            "--class: unknown class '{}' (a code 0-255 or a name: {})",
            tingrow_io::shorten(s),
            tingrow_io::CLASS_NAMES
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

impl PointOptions {
    /// The `--class` codes.
    pub fn class_codes(&self) -> Result<Vec<u8>, CliError> {
        self.classes.iter().map(|c| parse_class(c)).collect()
    }

    pub fn read_options(&self) -> Result<ReadOptions, CliError> {
        let mut o = ReadOptions::default().check_header(!self.no_header_check);
        if !self.classes.is_empty() {
            o = o.classes(self.class_codes()?);
        }
        if let Some(f) = &self.input_format {
            let format = PointFormat::from_name(f).ok_or_else(|| {
                CliError::new(format!(
                    "--input-format: unknown format '{}' (expected las, laz, csv or ply)",
                    tingrow_io::shorten(f)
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
                        "--delimiter: '{}' is not one character (or 'tab', 'space')",
                        tingrow_io::shorten(s)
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
                    "--text-header: '{}' (expected auto, yes or no)",
                    tingrow_io::shorten(s)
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

/// What the INPUTs hold: the points (concatenated in the order given) and, when the INPUTs
/// are mesh files, their triangles (indices into the concatenated points).
pub struct Input {
    pub cloud: PointCloud,
    pub triangles: Option<Vec<u32>>,
    /// The INPUTs, for messages: `a.laz` or `a.laz + b.laz`.
    pub label: String,
    /// The first INPUT (errors about the points name it).
    pub first: PathBuf,
    /// Seconds spent reading.
    pub seconds: f64,
}

/// The one loading step of every command that reads points. Reads the INPUTs in the order
/// given, each with a progress bar: point files are concatenated in that order
/// ([`tingrow_io::concatenate`], the same rules as `tingrow.read_points` with a list); mesh
/// files (PLY with faces, OBJ, OFF, GeoJSON, node/ele, GeoPackage `tin`) give their vertices
/// and triangles as they are. Mixing point and mesh files, two different CRSs, or files with
/// and without z is refused; so is a `--class` filter that leaves no point. LAZ files decode
/// on `threads` threads (the command's `--threads`; 0: all cores), the same points for any count.
pub fn load_inputs(
    ctx: &Context,
    paths: &[PathBuf],
    options: &PointOptions,
    threads: usize,
) -> Result<Input, CliError> {
    load(ctx, paths, options, false, threads)
}

/// [`load_inputs`]; `as_meshes` reads every INPUT as a mesh (`info --mesh`: a PLY without
/// faces gives its vertices and no triangles).
pub fn load(
    ctx: &Context,
    paths: &[PathBuf],
    options: &PointOptions,
    as_meshes: bool,
    threads: usize,
) -> Result<Input, CliError> {
    assert!(!paths.is_empty(), "clap requires an INPUT");
    let t = Instant::now();
    let paths = &tingrow_io::expand_inputs(paths)?[..];
    let mut kinds = Vec::with_capacity(paths.len());
    for p in paths {
        kinds.push(as_meshes || tingrow_io::is_mesh_file(p)?);
    }
    let label = label_of(paths);
    if kinds.iter().any(|&m| m) && kinds.iter().any(|&m| !m) {
        let mesh = &paths[kinds.iter().position(|&m| m).expect("one")];
        let points = &paths[kinds.iter().position(|&m| !m).expect("one")];
        return Err(CliError::new(format!(
            "{} is a mesh and {} a point file: give either point files or mesh files",
            mesh.display(),
            points.display()
        )));
    }
    let meshes = kinds[0];
    let mut parts: Vec<(PathBuf, PointCloud)> = Vec::with_capacity(paths.len());
    let mut triangles: Vec<u32> = Vec::new();
    if meshes {
        if !options.classes.is_empty() {
            return Err(CliError::new(format!(
                "{}: --class filters points, but this is a mesh (its triangles are used as they are)",
                paths[0].display()
            )));
        }
        let mut offset: usize = 0;
        for p in paths {
            let mesh = tingrow_io::read_mesh(p, None)?;
            if mesh.indices_only {
                return Err(CliError::new(format!(
                    "{}: an index CSV holds no coordinates; give the point file",
                    p.display()
                )));
            }
            let n = mesh.xy.len();
            if offset + n > u32::MAX as usize {
                return Err(CliError::new(format!(
                    "{}: more than {} vertices in all",
                    p.display(),
                    u32::MAX
                )));
            }
            triangles.extend(mesh.triangles.iter().map(|&v| v + offset as u32));
            offset += n;
            let has_z = mesh.z.is_some();
            let mut cloud = PointCloud::from_xyz(mesh.xy, mesh.z);
            cloud.has_z = has_z;
            cloud.crs = mesh.crs;
            cloud.source.points_in_file = n as u64;
            parts.push((p.clone(), cloud));
        }
    } else {
        let read_options = options.read_options()?.threads(threads);
        for (i, p) in paths.iter().enumerate() {
            let label = if paths.len() == 1 {
                "reading".to_string()
            } else {
                format!("reading {}/{}", i + 1, paths.len())
            };
            let progress = ctx.progress(&label);
            let cloud = tingrow_io::read_points_with(p, &read_options, &progress)?;
            progress.finish();
            parts.push((p.clone(), cloud));
        }
    }
    let cloud = tingrow_io::concatenate(parts)?;
    if cloud.is_empty() && !options.classes.is_empty() {
        return Err(CliError::new(format!(
            "{label}: no point has class {} ({} points in the {})",
            options.classes.join(" or "),
            cloud.source.points_in_file,
            if paths.len() == 1 { "file" } else { "files" }
        )));
    }
    Ok(Input {
        cloud,
        triangles: meshes.then_some(triangles),
        label,
        first: paths[0].clone(),
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The INPUTs for messages: `a.laz`, `a.laz + b.laz`, or for more than three files
/// `a.laz + ... + z.laz (500 files)`.
pub fn label_of(paths: &[PathBuf]) -> String {
    let name = |p: &PathBuf| p.display().to_string();
    if paths.len() > 3 {
        return format!(
            "{} + ... + {} ({} files)",
            name(&paths[0]),
            name(&paths[paths.len() - 1]),
            paths.len()
        );
    }
    paths.iter().map(name).collect::<Vec<_>>().join(" + ")
}
