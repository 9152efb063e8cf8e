//! Object File Format: `OFF`, counts, vertices `x y z`, faces `3 a b c` (0-based). The CRS
//! label goes into a `#` comment, which OFF readers skip.

use std::io::Write;
use std::path::Path;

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
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    // About 60 bytes a vertex line and 25 a face line.
    let total = order.len() as u64 * 60 + mesh.triangles.len() as u64 / 3 * 25;
    let mut w = pending.writer_with(control, total)?;
    let err = write_err(path);
    writeln!(w, "OFF").map_err(&err)?;
    writeln!(
        w,
        "# Delaunay TIN written by tingrow {}",
        env!("CARGO_PKG_VERSION")
    )
    .map_err(&err)?;
    if let Some(label) = mesh.crs.and_then(|c| c.epsg_label()) {
        writeln!(w, "# crs {label}").map_err(&err)?;
    }
    writeln!(w, "{} {} 0", order.len(), mesh.triangles.len() / 3).map_err(&err)?;
    for &i in order {
        let [x, y] = mesh.xy[i as usize];
        let z = mesh.z.map_or(0.0, |z| z[i as usize]);
        writeln!(w, "{x} {y} {z}").map_err(&err)?;
    }
    for t in mesh.triangles.chunks_exact(3) {
        writeln!(
            w,
            "3 {} {} {}",
            remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]
        )
        .map_err(&err)?;
    }
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

pub(crate) fn read(path: &Path) -> Result<Mesh, IoError> {
    let mut mesh = Mesh::default();
    let mut z = Vec::new();
    let mut counts: Option<(usize, usize)> = None;
    let mut seen_magic = false;
    let mut faces_read = 0usize;
    for_each_line(path, |n, line| {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            return Ok(true);
        }
        let mut rest = line;
        if !seen_magic {
            if !rest.starts_with("OFF") {
                return Err(IoError::new(
                    IoErrorKind::Corrupt,
                    path,
                    "not an OFF file (no 'OFF' header)",
                )
                .at(Location::Line(n)));
            }
            seen_magic = true;
            rest = rest[3..].trim();
            if rest.is_empty() {
                return Ok(true);
            }
        }
        let mut tok = rest.split_ascii_whitespace();
        match counts {
            None => {
                let nv = parse_index(path, n, tok.next(), "vertex count")?;
                let nf = parse_index(path, n, tok.next(), "face count")?;
                if nv < 0 || nf < 0 {
                    return Err(IoError::new(IoErrorKind::Corrupt, path, "negative counts")
                        .at(Location::Line(n)));
                }
                counts = Some((nv as usize, nf as usize));
            }
            Some((nv, nf)) => {
                if mesh.xy.len() < nv {
                    let x = parse_f64(path, n, tok.next(), "vertex x")?;
                    let y = parse_f64(path, n, tok.next(), "vertex y")?;
                    let zv = parse_f64(path, n, tok.next(), "vertex z").unwrap_or(0.0);
                    mesh.xy.push([x, y]);
                    z.push(zv);
                } else if faces_read < nf {
                    let k = parse_index(path, n, tok.next(), "face size")?;
                    let mut face = Vec::new();
                    for _ in 0..k.max(0) {
                        let v = parse_index(path, n, tok.next(), "face index")?;
                        if v < 0 || v >= nv as i64 {
                            return Err(IoError::new(
                                IoErrorKind::Corrupt,
                                path,
                                format!("face index {v} is out of range"),
                            )
                            .at(Location::Line(n)));
                        }
                        face.push(v as u32);
                    }
                    if face.len() < 3 {
                        return Err(IoError::new(
                            IoErrorKind::Corrupt,
                            path,
                            "a face needs at least 3 vertices",
                        )
                        .at(Location::Line(n)));
                    }
                    for k in 1..face.len() - 1 {
                        mesh.triangles
                            .extend_from_slice(&[face[0], face[k], face[k + 1]]);
                    }
                    faces_read += 1;
                } else {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    })?;
    match counts {
        Some((nv, nf)) if mesh.xy.len() == nv && faces_read == nf => {}
        Some((nv, nf)) => {
            return Err(IoError::new(
                IoErrorKind::Truncated,
                path,
                format!("the header announces {nv} vertices and {nf} faces, the file has {} and {faces_read}", mesh.xy.len()),
            ))
        }
        None => return Err(IoError::new(IoErrorKind::Truncated, path, "no vertex and face counts")),
    }
    mesh.z = Some(z);
    Ok(mesh)
}
