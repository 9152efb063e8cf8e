//! Breaklines: the constraint segments of a constrained TIN, read from GeoJSON, GeoPackage or
//! Shapefile LineStrings and Polygons.
//!
//! Every LineString (also the parts of a MultiLineString and of a GeometryCollection) gives a
//! segment between each two consecutive vertices; every Polygon ring (exterior and holes, also
//! of MultiPolygons) is a closed line, its last vertex joined to its first. Vertices at the
//! same (x, y) are one vertex (the first z read wins); repeated consecutive vertices give no
//! segment. z comes from the third coordinate where the file has one (NaN where not). Any
//! other geometry (Point, MultiPoint, ...) is an error, and so is a file without a single
//! segment: a breakline file that contributes nothing is a mistake, not an empty constraint.
//! Shapefiles (the `shapefile` crate): PolyLine, PolyLineM and PolyLineZ parts are lines,
//! Polygon(M/Z) rings are closed lines, z from the Z types (M is no height); null shapes are
//! skipped; the `.shx` and `.dbf` beside the `.shp` must exist (the format's three mandatory
//! parts), and any other shape type is an error.

use std::collections::HashMap;
use std::path::Path;

use serde_json::Value;

use crate::error::{IoError, IoErrorKind};

/// The lines of one or more breakline files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Breaklines {
    /// Distinct vertices (x, y, z), z NaN when the file gives none.
    pub xyz: Vec<[f64; 3]>,
    /// Segments as pairs of indices into `xyz`, never zero-length.
    pub segments: Vec<[u32; 2]>,
    /// Lines read (rings included).
    pub lines: usize,
    index: HashMap<(u64, u64), u32>,
}

impl Breaklines {
    /// Adds one line (`closed`: a ring, last vertex joined to the first).
    pub fn add_line(&mut self, vertices: &[[f64; 3]], closed: bool) {
        let mut ids: Vec<u32> = Vec::with_capacity(vertices.len() + 1);
        for &[x, y, z] in vertices {
            let key = ((x + 0.0).to_bits(), (y + 0.0).to_bits());
            let next = self.xyz.len() as u32;
            let id = *self.index.entry(key).or_insert(next);
            if id == next {
                self.xyz.push([x, y, z]);
            }
            ids.push(id);
        }
        if closed && ids.len() > 2 && ids.first() != ids.last() {
            ids.push(ids[0]);
        }
        for w in ids.windows(2) {
            if w[0] != w[1] {
                self.segments.push([w[0], w[1]]);
            }
        }
        self.lines += 1;
    }
}

/// Reads the breaklines of `paths` (GeoJSON by `.geojson`/`.json`, GeoPackage by `.gpkg`).
pub fn read_breaklines(paths: &[impl AsRef<Path>]) -> Result<Breaklines, IoError> {
    let mut out = Breaklines::default();
    for path in paths {
        let path = path.as_ref();
        let before = out.segments.len();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("geojson") | Some("json") => read_geojson(path, &mut out)?,
            Some("gpkg") => crate::gpkg::read_lines(path, &mut out)?,
            Some("shp") => read_shapefile(path, &mut out)?,
            _ => {
                return Err(IoError::new(
                    IoErrorKind::UnknownFormat,
                    path,
                    "breaklines are read from GeoJSON (.geojson, .json), GeoPackage (.gpkg) or Shapefile (.shp)",
                ))
            }
        }
        if out.segments.len() == before {
            return Err(IoError::new(
                IoErrorKind::Unsupported,
                path,
                "no lines: a breakline file needs LineStrings or Polygons with two distinct vertices",
            ));
        }
    }
    Ok(out)
}

fn read_geojson(path: &Path, out: &mut Breaklines) -> Result<(), IoError> {
    let text = std::fs::read(path).map_err(|e| IoError::from_io(path, e))?;
    let value: Value = serde_json::from_slice(&text).map_err(|e| {
        IoError::new(IoErrorKind::Parse, path, format!("not JSON: {e}"))
            .at(crate::Location::Line(e.line() as u64))
    })?;
    let err = |msg: String| IoError::new(IoErrorKind::Unsupported, path, msg);
    let mut geometries: Vec<(&Value, usize)> = Vec::new();
    match value.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => {
            let features = value
                .get("features")
                .and_then(Value::as_array)
                .ok_or_else(|| err("a FeatureCollection without a features array".into()))?;
            for (i, f) in features.iter().enumerate() {
                match f.get("geometry") {
                    Some(Value::Null) | None => {}
                    Some(g) => geometries.push((g, i)),
                }
            }
        }
        Some("Feature") => {
            if let Some(g) = value.get("geometry").filter(|g| !g.is_null()) {
                geometries.push((g, 0));
            }
        }
        Some(_) => geometries.push((&value, 0)),
        None => return Err(err("not GeoJSON (no \"type\")".into())),
    }
    for (g, feature) in geometries {
        geometry(g, out).map_err(|m| {
            IoError::new(
                IoErrorKind::Unsupported,
                path,
                format!("feature {feature}: {m}"),
            )
        })?;
    }
    Ok(())
}

/// Adds the lines of a shapefile's shapes.
fn read_shapefile(path: &Path, out: &mut Breaklines) -> Result<(), IoError> {
    use shapefile::Shape;
    let upper = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e == "SHP");
    for part in ["shx", "dbf"] {
        let sibling = path.with_extension(if upper {
            part.to_ascii_uppercase()
        } else {
            part.to_string()
        });
        if !sibling.is_file() {
            return Err(IoError::new(
                IoErrorKind::Unsupported,
                path,
                format!(
                    "missing {}: a shapefile is a .shp with its .shx and .dbf beside it",
                    sibling.display()
                ),
            ));
        }
    }
    if !path.is_file() {
        return Err(IoError::from_io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        ));
    }
    let bad = |msg: String| IoError::new(IoErrorKind::Parse, path, msg);
    let mut reader = shapefile::ShapeReader::from_path(path)
        .map_err(|e| bad(format!("not a shapefile: {e}")))?;
    let xy = |p: &shapefile::Point| [p.x, p.y, f64::NAN];
    let xym = |p: &shapefile::PointM| [p.x, p.y, f64::NAN];
    let xyz = |p: &shapefile::PointZ| [p.x, p.y, p.z];
    for (i, shape) in reader.iter_shapes().enumerate() {
        let shape = shape.map_err(|e| bad(format!("shape {i}: {e}")))?;
        let mut line = |v: Vec<[f64; 3]>, closed: bool| -> Result<(), IoError> {
            if let Some(p) = v.iter().find(|p| !(p[0].is_finite() && p[1].is_finite())) {
                return Err(bad(format!(
                    "shape {i}: a vertex is not finite: ({}, {})",
                    p[0], p[1]
                )));
            }
            let v: Vec<[f64; 3]> = v
                .into_iter()
                .map(|p| [p[0], p[1], if p[2].is_finite() { p[2] } else { f64::NAN }])
                .collect();
            out.add_line(&v, closed);
            Ok(())
        };
        match &shape {
            Shape::NullShape => {}
            Shape::Polyline(l) => {
                for part in l.parts() {
                    line(part.iter().map(xy).collect(), false)?;
                }
            }
            Shape::PolylineM(l) => {
                for part in l.parts() {
                    line(part.iter().map(xym).collect(), false)?;
                }
            }
            Shape::PolylineZ(l) => {
                for part in l.parts() {
                    line(part.iter().map(xyz).collect(), false)?;
                }
            }
            Shape::Polygon(p) => {
                for ring in p.rings() {
                    line(ring.points().iter().map(xy).collect(), true)?;
                }
            }
            Shape::PolygonM(p) => {
                for ring in p.rings() {
                    line(ring.points().iter().map(xym).collect(), true)?;
                }
            }
            Shape::PolygonZ(p) => {
                for ring in p.rings() {
                    line(ring.points().iter().map(xyz).collect(), true)?;
                }
            }
            other => {
                return Err(IoError::new(
                    IoErrorKind::Unsupported,
                    path,
                    format!(
                        "shape {i}: unknown geometry {}: breaklines are PolyLine or Polygon shapes",
                        other.shapetype()
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Adds the lines of one GeoJSON geometry.
fn geometry(g: &Value, out: &mut Breaklines) -> Result<(), String> {
    let kind = g.get("type").and_then(Value::as_str).unwrap_or("(no type)");
    let coords = || {
        g.get("coordinates")
            .ok_or(format!("a {kind} without coordinates"))
    };
    match kind {
        "LineString" => out.add_line(&positions(coords()?)?, false),
        "MultiLineString" => {
            for line in list(coords()?)? {
                out.add_line(&positions(line)?, false);
            }
        }
        "Polygon" => {
            for ring in list(coords()?)? {
                out.add_line(&positions(ring)?, true);
            }
        }
        "MultiPolygon" => {
            for polygon in list(coords()?)? {
                for ring in list(polygon)? {
                    out.add_line(&positions(ring)?, true);
                }
            }
        }
        "GeometryCollection" => {
            let parts = g
                .get("geometries")
                .and_then(Value::as_array)
                .ok_or("a GeometryCollection without geometries")?;
            for part in parts {
                geometry(part, out)?;
            }
        }
        other => {
            return Err(format!(
                "unknown geometry {other}: breaklines are LineStrings or Polygons"
            ))
        }
    }
    Ok(())
}

fn list(v: &Value) -> Result<&Vec<Value>, String> {
    v.as_array()
        .ok_or_else(|| "coordinates are not an array".to_string())
}

/// The positions of a coordinate array: `[x, y]` or `[x, y, z]` (more values ignored).
fn positions(v: &Value) -> Result<Vec<[f64; 3]>, String> {
    list(v)?
        .iter()
        .map(|p| {
            let p = list(p)?;
            let num = |i: usize| p.get(i).and_then(Value::as_f64);
            match (num(0), num(1)) {
                (Some(x), Some(y)) if x.is_finite() && y.is_finite() => {
                    Ok([x, y, num(2).filter(|z| z.is_finite()).unwrap_or(f64::NAN)])
                }
                _ => Err(format!(
                    "a position is not two finite numbers: {}",
                    Value::Array(p.clone())
                )),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_rings_and_shared_vertices() {
        let mut b = Breaklines::default();
        b.add_line(
            &[
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 2.0],
                [1.0, 0.0, 9.0],
                [2.0, 0.0, 3.0],
            ],
            false,
        );
        b.add_line(
            &[
                [0.0, 0.0, 5.0],
                [0.0, 1.0, 1.0],
                [1.0, 1.0, 1.0],
                [0.0, 0.0, 1.0],
            ],
            true,
        );
        assert_eq!(b.xyz.len(), 5);
        assert_eq!(b.xyz[0][2], 1.0); // the first z wins
        assert_eq!(b.segments, vec![[0, 1], [1, 2], [0, 3], [3, 4], [4, 0]]);
        assert_eq!(b.lines, 2);
    }
}
