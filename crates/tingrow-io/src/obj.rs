//! Wavefront OBJ: `v x y z` and 1-based `f a b c` lines. OBJ has no CRS field, so the WKT goes
//! to a `.prj` file beside it (the convention of shapefiles and GDAL); the EPSG label also goes
//! in a comment.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{IoError, IoErrorKind, Location};
use crate::mesh::{Mesh, MeshRef};
use crate::output::{write_err, PendingFile};
use crate::text::{for_each_line, parse_f64, parse_index};

pub(crate) fn write(
    path: &Path,
    mesh: &MeshRef<'_>,
    order: &[u32],
    remap: &[u32],
    control: &dyn tingrow::Control,
) -> Result<Vec<PathBuf>, IoError> {
    let pending = PendingFile::create(path)?;
    // Standard output gets the OBJ only: a `.prj` has nowhere to go.
    let prj = match mesh.crs.and_then(|c| c.wkt.as_ref()) {
        Some(wkt) if !crate::output::is_stdout(path) => {
            let prj_path = path.with_extension("prj");
            let p = PendingFile::create(&prj_path)?;
            let mut w = p.writer()?;
            w.write_all(wkt.as_bytes()).map_err(write_err(&prj_path))?;
            w.flush().map_err(write_err(&prj_path))?;
            drop(w);
            Some(p)
        }
        _ => None,
    };
    // About 60 bytes a vertex line and 25 a face line.
    let total = order.len() as u64 * 60 + mesh.triangles.len() as u64 / 3 * 25;
    let mut w = pending.writer_with(control, total)?;
    let err = write_err(path);
    writeln!(
        w,
        "# Delaunay TIN written by tingrow {}",
        env!("CARGO_PKG_VERSION")
    )
    .map_err(&err)?;
    if let Some(label) = mesh.crs.and_then(|c| c.epsg_label()) {
        writeln!(w, "# crs {label}").map_err(&err)?;
    }
    writeln!(
        w,
        "# {} vertices, {} triangles",
        order.len(),
        mesh.triangles.len() / 3
    )
    .map_err(&err)?;
    for &i in order {
        let [x, y] = mesh.xy[i as usize];
        let z = mesh.z.map_or(0.0, |z| z[i as usize]);
        writeln!(w, "v {x} {y} {z}").map_err(&err)?;
    }
    for t in mesh.triangles.chunks_exact(3) {
        writeln!(
            w,
            "f {} {} {}",
            remap[t[0] as usize] + 1,
            remap[t[1] as usize] + 1,
            remap[t[2] as usize] + 1
        )
        .map_err(&err)?;
    }
    w.flush().map_err(&err)?;
    drop(w);
    let mut paths = vec![path.to_path_buf()];
    pending.commit()?;
    if let Some(p) = prj {
        paths.push(p.path().to_path_buf());
        p.commit()?;
    }
    Ok(paths)
}

pub(crate) fn read(path: &Path) -> Result<Mesh, IoError> {
    let mut mesh = Mesh::default();
    let mut z = Vec::new();
    for_each_line(path, |n, line| {
        let mut tok = line.split_ascii_whitespace();
        match tok.next() {
            Some("v") => {
                let x = parse_f64(path, n, tok.next(), "vertex x")?;
                let y = parse_f64(path, n, tok.next(), "vertex y")?;
                let zv = match tok.next() {
                    Some(t) => parse_f64(path, n, Some(t), "vertex z")?,
                    None => 0.0,
                };
                mesh.xy.push([x, y]);
                z.push(zv);
            }
            Some("f") => {
                let mut face = Vec::with_capacity(3);
                for t in tok {
                    let idx = parse_index(path, n, t.split('/').next(), "face index")?;
                    let resolved = if idx > 0 {
                        idx - 1
                    } else {
                        mesh.xy.len() as i64 + idx
                    };
                    if idx == 0 || resolved < 0 || resolved >= u32::MAX as i64 {
                        return Err(IoError::new(
                            IoErrorKind::Parse,
                            path,
                            format!("face index {idx} is invalid"),
                        )
                        .at(Location::Line(n)));
                    }
                    face.push(resolved as u32);
                }
                if face.len() < 3 {
                    return Err(IoError::new(
                        IoErrorKind::Parse,
                        path,
                        "a face needs at least 3 vertices",
                    )
                    .at(Location::Line(n)));
                }
                for k in 1..face.len() - 1 {
                    mesh.triangles
                        .extend_from_slice(&[face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
        Ok(true)
    })?;
    mesh.z = Some(z);
    let prj = path.with_extension("prj");
    if let Ok(wkt) = std::fs::read_to_string(&prj) {
        mesh.crs = Some(crate::Crs::from_wkt(&wkt));
    }
    Ok(mesh)
}
