//! GeoJSON: a FeatureCollection with one Polygon Feature per triangle. Rings are closed and
//! counter-clockwise (RFC 7946 §3.1.6 asks exterior rings to be counter-clockwise), and
//! coordinates are written as the shortest decimals that read back to the same `f64`. A
//! MultiPolygon would be invalid here, because its triangles share edges. The CRS goes into
//! the `crs` member of the 2008 GeoJSON specification, which GDAL and QGIS read.

use std::collections::HashMap;
use std::io::{BufReader, Write};
use std::path::Path;

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind};
use crate::mesh::{Mesh, MeshRef};
use crate::output::{write_err, PendingFile};

pub(crate) fn write(
    path: &Path,
    mesh: &MeshRef<'_>,
    control: &dyn tingrow::Control,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    // About 235 bytes a triangle.
    let mut w = pending.writer_with(control, mesh.triangles.len() as u64 / 3 * 235)?;
    let err = write_err(path);
    w.write_all(b"{\"type\":\"FeatureCollection\",")
        .map_err(&err)?;
    if let Some(code) = mesh.crs.and_then(|c| c.epsg) {
        write!(w, "\"crs\":{{\"type\":\"name\",\"properties\":{{\"name\":\"urn:ogc:def:crs:EPSG::{code}\"}}}},").map_err(&err)?;
    }
    w.write_all(b"\"features\":[").map_err(&err)?;
    for (t, tri) in mesh.triangles.chunks_exact(3).enumerate() {
        if t > 0 {
            w.write_all(b",").map_err(&err)?;
        }
        write!(w, "\n{{\"type\":\"Feature\",\"id\":{t},\"properties\":{{\"triangle\":{t}}},\"geometry\":{{\"type\":\"Polygon\",\"coordinates\":[[")
            .map_err(&err)?;
        for (k, &v) in [tri[0], tri[1], tri[2], tri[0]].iter().enumerate() {
            let [x, y] = mesh.xy[v as usize];
            if k > 0 {
                w.write_all(b",").map_err(&err)?;
            }
            match mesh.z {
                Some(z) => write!(w, "[{x},{y},{}]", z[v as usize]).map_err(&err)?,
                None => write!(w, "[{x},{y}]").map_err(&err)?,
            }
        }
        w.write_all(b"]]}}").map_err(&err)?;
    }
    w.write_all(b"\n]}\n").map_err(&err)?;
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

/// Writes contour lines as a FeatureCollection of LineStrings with the property `elevation`
/// (a closed line repeats its first position, as RFC 7946 §3.1.4 draws a ring).
pub(crate) fn write_lines(
    path: &Path,
    lines: &[tingrow::ContourLine],
    crs: Option<&Crs>,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    let mut w = pending.writer()?;
    let err = write_err(path);
    w.write_all(b"{\"type\":\"FeatureCollection\",")
        .map_err(&err)?;
    if let Some(code) = crs.and_then(|c| c.epsg) {
        write!(w, "\"crs\":{{\"type\":\"name\",\"properties\":{{\"name\":\"urn:ogc:def:crs:EPSG::{code}\"}}}},").map_err(&err)?;
    }
    w.write_all(b"\"features\":[").map_err(&err)?;
    for (i, line) in lines.iter().enumerate() {
        if i > 0 {
            w.write_all(b",").map_err(&err)?;
        }
        write!(w, "\n{{\"type\":\"Feature\",\"id\":{i},\"properties\":{{\"elevation\":{}}},\"geometry\":{{\"type\":\"LineString\",\"coordinates\":[", line.level)
            .map_err(&err)?;
        for (k, [x, y]) in line.points_closed().into_iter().enumerate() {
            if k > 0 {
                w.write_all(b",").map_err(&err)?;
            }
            write!(w, "[{x},{y}]").map_err(&err)?;
        }
        w.write_all(b"]}}").map_err(&err)?;
    }
    w.write_all(b"\n]}\n").map_err(&err)?;
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

fn bad(path: &Path, msg: impl Into<String>) -> IoError {
    IoError::new(IoErrorKind::Corrupt, path, msg)
}

/// Reads Polygon (or MultiPolygon) features; vertices shared by several rings are merged by
/// exact coordinate, so the triangles index one vertex list.
pub(crate) fn read(path: &Path) -> Result<Mesh, IoError> {
    let file = std::fs::File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let value: serde_json::Value = serde_json::from_reader(BufReader::new(file)).map_err(|e| {
        let kind = if e.is_eof() {
            IoErrorKind::Truncated
        } else {
            IoErrorKind::Parse
        };
        IoError::new(kind, path, format!("invalid JSON: {e}"))
            .at(crate::Location::Line(e.line() as u64))
    })?;
    let features = match value.get("type").and_then(|t| t.as_str()) {
        Some("FeatureCollection") => value
            .get("features")
            .and_then(|f| f.as_array())
            .ok_or_else(|| bad(path, "no features array"))?
            .clone(),
        Some("Feature") => vec![value.clone()],
        _ => return Err(bad(path, "not a GeoJSON FeatureCollection")),
    };
    let mut mesh = Mesh::default();
    let mut z = Vec::new();
    let mut index: HashMap<(u64, u64), u32> = HashMap::new();
    let mut has_z = true;
    for (i, f) in features.iter().enumerate() {
        let geom = f
            .get("geometry")
            .ok_or_else(|| bad(path, format!("feature {i} has no geometry")))?;
        let coords = geom
            .get("coordinates")
            .ok_or_else(|| bad(path, format!("feature {i} has no coordinates")))?;
        let polygons: Vec<&serde_json::Value> = match geom.get("type").and_then(|t| t.as_str()) {
            Some("Polygon") => vec![coords],
            Some("MultiPolygon") => coords
                .as_array()
                .map(|a| a.iter().collect())
                .unwrap_or_default(),
            other => {
                return Err(bad(
                    path,
                    format!(
                        "feature {i} is a {} geometry, not a Polygon",
                        other.unwrap_or("unknown")
                    ),
                ))
            }
        };
        for poly in polygons {
            let ring = poly
                .get(0)
                .and_then(|r| r.as_array())
                .ok_or_else(|| bad(path, format!("feature {i} has no ring")))?;
            let mut ids = Vec::with_capacity(ring.len());
            for p in ring {
                let a = p
                    .as_array()
                    .ok_or_else(|| bad(path, format!("feature {i}: a position is not an array")))?;
                let num = |k: usize| a.get(k).and_then(|v| v.as_f64());
                let (Some(x), Some(y)) = (num(0), num(1)) else {
                    return Err(bad(path, format!("feature {i}: a position has no x and y")));
                };
                let zv = num(2);
                has_z &= zv.is_some();
                let id = *index.entry((x.to_bits(), y.to_bits())).or_insert_with(|| {
                    mesh.xy.push([x, y]);
                    z.push(zv.unwrap_or(0.0));
                    (mesh.xy.len() - 1) as u32
                });
                ids.push(id);
            }
            if ids.len() > 1 && ids.first() == ids.last() {
                ids.pop();
            }
            if ids.len() < 3 {
                return Err(bad(
                    path,
                    format!("feature {i}: a ring needs 3 distinct positions"),
                ));
            }
            for k in 1..ids.len() - 1 {
                mesh.triangles
                    .extend_from_slice(&[ids[0], ids[k], ids[k + 1]]);
            }
        }
    }
    if has_z {
        mesh.z = Some(z);
    }
    if let Some(name) = value
        .pointer("/crs/properties/name")
        .and_then(|n| n.as_str())
    {
        if let Some(code) = name.rsplit(':').next().and_then(|c| c.parse().ok()) {
            mesh.crs = Some(Crs::from_epsg(code));
        }
    }
    Ok(mesh)
}
