//! The mesh writing and reading API: [`write_mesh`] and [`read_mesh`], the formats, and the
//! vertex compaction every vertex-list format shares (only points used by a triangle are
//! written, in input order). This module dispatches; each format lives in its own module.

use std::path::{Path, PathBuf};

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind};
use crate::output::is_stdout;
use crate::points::unknown_extension;
use crate::{geojson, gpkg, index_csv, node_ele, obj, off, ply};

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MeshFormat {
    /// Binary little-endian PLY, x/y/z as `double` (`.ply`).
    Ply,
    /// Wavefront OBJ (`.obj`), with a `.prj` beside it for the CRS.
    Obj,
    /// Object File Format (`.off`).
    Off,
    /// GeoJSON FeatureCollection of triangle Polygons, counter-clockwise rings (`.geojson`).
    GeoJson,
    /// Triangle's `.node` and `.ele` pair (1-based; z as the node attribute).
    Triangle,
    /// CSV of 0-based triangle indices into the input points (`.csv`, header `a,b,c`).
    IndexCsv,
    /// OGC GeoPackage (`.gpkg`): layer `tin` of PolygonZ features with an R-tree index.
    GeoPackage,
}

impl MeshFormat {
    /// All formats.
    pub const ALL: [MeshFormat; 7] = [
        MeshFormat::Ply,
        MeshFormat::Obj,
        MeshFormat::Off,
        MeshFormat::GeoJson,
        MeshFormat::Triangle,
        MeshFormat::IndexCsv,
        MeshFormat::GeoPackage,
    ];

    /// The name used on the command line: `ply`, `obj`, `off`, `geojson`, `triangle`, `csv`,
    /// `gpkg`.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Ply => "ply",
            MeshFormat::Obj => "obj",
            MeshFormat::Off => "off",
            MeshFormat::GeoJson => "geojson",
            MeshFormat::Triangle => "triangle",
            MeshFormat::IndexCsv => "csv",
            MeshFormat::GeoPackage => "gpkg",
        }
    }

    /// Parses a name (also accepts `json`, `node`, `ele`).
    pub fn from_name(name: &str) -> Option<MeshFormat> {
        Some(match name.to_ascii_lowercase().as_str() {
            "ply" => MeshFormat::Ply,
            "obj" => MeshFormat::Obj,
            "off" => MeshFormat::Off,
            "geojson" | "json" => MeshFormat::GeoJson,
            "triangle" | "node" | "ele" => MeshFormat::Triangle,
            "csv" => MeshFormat::IndexCsv,
            "gpkg" | "geopackage" => MeshFormat::GeoPackage,
            _ => return None,
        })
    }

    /// The format a file name's extension stands for.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(MeshFormat::from_name)
    }

    /// True if the format stores vertex coordinates (all but [`MeshFormat::IndexCsv`]).
    pub fn has_vertices(self) -> bool {
        self != MeshFormat::IndexCsv
    }

    /// True if the format can be written to standard output (`-o -`): one stream of bytes.
    /// GeoPackage (a database) and Triangle's `.node`/`.ele` pair cannot.
    pub fn streams(self) -> bool {
        !matches!(self, MeshFormat::GeoPackage | MeshFormat::Triangle)
    }
}

/// A triangulated point set to write, borrowed from the caller.
#[derive(Clone, Copy, Debug)]
pub struct MeshRef<'a> {
    /// All points the triangle indices refer to.
    pub xy: &'a [[f64; 2]],
    /// z per point (written as 0 when `None`).
    pub z: Option<&'a [f64]>,
    /// Flat triangle list, 3 indices into `xy` per triangle, counter-clockwise.
    pub triangles: &'a [u32],
    /// Classification per point (PLY vertex property).
    pub classification: Option<&'a [u8]>,
    /// Intensity per point (PLY vertex property).
    pub intensity: Option<&'a [u16]>,
    /// The CRS, written where the format can hold it.
    pub crs: Option<&'a Crs>,
}

/// A mesh read back from a file.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct Mesh {
    /// Vertex coordinates (empty when [`Mesh::indices_only`]).
    pub xy: Vec<[f64; 2]>,
    /// Vertex z, when the file has it.
    pub z: Option<Vec<f64>>,
    /// Flat triangle list, 0-based indices into `xy` (or into an external point file when
    /// [`Mesh::indices_only`]).
    pub triangles: Vec<u32>,
    /// The CRS, when the file names one.
    pub crs: Option<Crs>,
    /// The file holds triangle indices only (the index CSV); they refer to a point file.
    pub indices_only: bool,
}

impl Mesh {
    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len() / 3
    }
}

/// The files [`write_mesh`] made (more than one for Triangle's pair and OBJ with a `.prj`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WrittenFiles {
    /// Paths written, main file first.
    pub paths: Vec<PathBuf>,
    /// Vertices written (0 for the index CSV).
    pub vertices: usize,
    /// Triangles written.
    pub triangles: usize,
}

/// The used vertices in input order (`order`) and each input index's new index (`remap`,
/// `u32::MAX` for unused points).
pub(crate) fn compact(n: usize, triangles: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let mut remap = vec![u32::MAX; n];
    for &v in triangles {
        remap[v as usize] = 0;
    }
    let mut order = Vec::new();
    for (i, r) in remap.iter_mut().enumerate() {
        if *r == 0 {
            *r = order.len() as u32;
            order.push(i as u32);
        }
    }
    (order, remap)
}

/// Writes a mesh. The format comes from `format` or the extension of `path`. Vertex-list
/// formats store the used points only, in input order; the index CSV stores the input indices.
/// Every file is written under a temporary name and renamed when complete.
///
/// ```
/// use tingrow_io::{read_mesh, write_mesh, MeshRef};
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let dir = tempfile::tempdir()?;
/// let xy = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
/// let mesh = MeshRef { xy: &xy, z: None, triangles: &[0, 1, 2], classification: None, intensity: None, crs: None };
/// let path = dir.path().join("tin.off");
/// write_mesh(&path, None, &mesh)?;
/// let back = read_mesh(&path, None)?;
/// assert_eq!(back.xy, xy);
/// assert_eq!(back.triangles, [0, 1, 2]);
/// # Ok(()) }
/// ```
pub fn write_mesh(
    path: &Path,
    format: Option<MeshFormat>,
    mesh: &MeshRef<'_>,
) -> Result<WrittenFiles, IoError> {
    write_mesh_with(path, format, mesh, &tingrow::NoControl)
}

/// [`write_mesh`] with progress reports and cancellation through `control` (in bytes
/// written of an estimated total, or triangles for the GeoPackage); a cancelled write leaves
/// no file.
pub fn write_mesh_with(
    path: &Path,
    format: Option<MeshFormat>,
    mesh: &MeshRef<'_>,
    control: &dyn tingrow::Control,
) -> Result<WrittenFiles, IoError> {
    write_mesh_with_edges(path, format, mesh, &[], control)
}

/// [`write_mesh_with`], marking the constrained edges `edges` (pairs of point indices) where
/// the format can: PLY gets an `edge` element (`property int vertex1`, `property int
/// vertex2`, indices into its vertices; edges with an endpoint no triangle uses are left
/// out), GeoPackage a `constrained_edges` attribute per triangle (bit k, value 1, 2 or 4, set
/// when the ring's edge from vertex k to vertex k + 1 is constrained). The other formats have
/// no place for them and are written as by [`write_mesh_with`].
pub fn write_mesh_with_edges(
    path: &Path,
    format: Option<MeshFormat>,
    mesh: &MeshRef<'_>,
    edges: &[[u32; 2]],
    control: &dyn tingrow::Control,
) -> Result<WrittenFiles, IoError> {
    let format = format
        .or_else(|| MeshFormat::from_path(path))
        .ok_or_else(|| unknown_extension(path, "ply, obj, off, geojson, node/ele, csv, gpkg"))?;
    if is_stdout(path) && !format.streams() {
        return Err(IoError::new(
            IoErrorKind::Unsupported,
            path,
            format!(
                "{} cannot be written to standard output; give a file name",
                match format {
                    MeshFormat::GeoPackage => "a GeoPackage (a database)",
                    _ => "Triangle's .node/.ele pair (two files)",
                }
            ),
        ));
    }
    let n = mesh.xy.len();
    if let Some(bad) = mesh.triangles.iter().find(|&&v| v as usize >= n) {
        return Err(IoError::new(
            IoErrorKind::InvalidOption,
            path,
            format!("triangle index {bad} is out of range ({n} points)"),
        ));
    }
    let triangles = mesh.triangles.len() / 3;
    if format == MeshFormat::IndexCsv {
        index_csv::write(path, mesh.triangles, control)?;
        return Ok(WrittenFiles {
            paths: vec![path.to_path_buf()],
            vertices: 0,
            triangles,
        });
    }
    let (order, remap) = compact(n, mesh.triangles);
    let paths = match format {
        MeshFormat::Ply => {
            ply::write(path, mesh, &order, &remap, edges, control)?;
            vec![path.to_path_buf()]
        }
        MeshFormat::Obj => obj::write(path, mesh, &order, &remap, control)?,
        MeshFormat::Off => {
            off::write(path, mesh, &order, &remap, control)?;
            vec![path.to_path_buf()]
        }
        MeshFormat::GeoJson => {
            geojson::write(path, mesh, control)?;
            vec![path.to_path_buf()]
        }
        MeshFormat::Triangle => node_ele::write(path, mesh, &order, &remap, control)?,
        MeshFormat::GeoPackage => {
            gpkg::write_tin(path, mesh, edges, control)?;
            vec![path.to_path_buf()]
        }
        MeshFormat::IndexCsv => unreachable!("handled above"),
    };
    Ok(WrittenFiles {
        paths,
        vertices: order.len(),
        triangles,
    })
}

/// Reads a mesh file written by [`write_mesh`] or by another tool (PLY ASCII/binary with
/// triangle or polygon faces, OBJ, OFF, GeoJSON Polygons, Triangle's `.node`/`.ele`, index
/// CSV, the GeoPackage layer `tin`). Polygons with more than three vertices are split into fans.
pub fn read_mesh(path: &Path, format: Option<MeshFormat>) -> Result<Mesh, IoError> {
    let format = format
        .or_else(|| MeshFormat::from_path(path))
        .ok_or_else(|| unknown_extension(path, "ply, obj, off, geojson, node/ele, csv, gpkg"))?;
    if format != MeshFormat::Triangle {
        let meta = std::fs::metadata(path).map_err(|e| IoError::from_io(path, e))?;
        if meta.is_dir() {
            return Err(IoError::new(
                IoErrorKind::Io,
                path,
                "is a folder, not a mesh file",
            ));
        }
    }
    let mesh = match format {
        MeshFormat::Ply => ply::read_mesh(path)?,
        MeshFormat::Obj => obj::read(path)?,
        MeshFormat::Off => off::read(path)?,
        MeshFormat::GeoJson => geojson::read(path)?,
        MeshFormat::Triangle => node_ele::read(path)?,
        MeshFormat::IndexCsv => index_csv::read(path)?,
        MeshFormat::GeoPackage => gpkg::read_tin(path)?,
    };
    if !mesh.indices_only {
        let n = mesh.xy.len();
        if let Some(bad) = mesh.triangles.iter().find(|&&v| v as usize >= n) {
            return Err(IoError::new(
                IoErrorKind::Corrupt,
                path,
                format!("a face refers to vertex {bad}, but there are only {n}"),
            ));
        }
    }
    Ok(mesh)
}

/// True if `path` is a mesh to be used as it is rather than points to triangulate: an OBJ,
/// OFF, GeoJSON, Triangle `.node`/`.ele` or GeoPackage file, or a PLY file with faces (a PLY
/// without faces is a point file). Reads at most a PLY header.
pub fn is_mesh_file(path: &Path) -> Result<bool, IoError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("ply") => Ok(ply::face_count(path)? > 0),
        Some(e) => Ok(matches!(
            MeshFormat::from_name(e),
            Some(
                MeshFormat::Obj
                    | MeshFormat::Off
                    | MeshFormat::GeoJson
                    | MeshFormat::Triangle
                    | MeshFormat::GeoPackage
            )
        )),
        None => Ok(false),
    }
}
