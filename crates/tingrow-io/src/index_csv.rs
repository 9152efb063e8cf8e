//! The plain triangle-index CSV: header `a,b,c`, one triangle per line, 0-based indices into
//! the input point file's rows (after any class filter), counter-clockwise.

use std::io::Write;
use std::path::Path;

use crate::error::{IoError, IoErrorKind, Location};
use crate::mesh::Mesh;
use crate::output::{write_err, PendingFile};
use crate::text::{for_each_line, parse_index};

pub(crate) fn write(
    path: &Path,
    triangles: &[u32],
    control: &dyn tingrow::Control,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    // About 22 bytes a row.
    let mut w = pending.writer_with(control, triangles.len() as u64 / 3 * 22)?;
    let err = write_err(path);
    w.write_all(b"a,b,c\n").map_err(&err)?;
    for t in triangles.chunks_exact(3) {
        writeln!(w, "{},{},{}", t[0], t[1], t[2]).map_err(&err)?;
    }
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

pub(crate) fn read(path: &Path) -> Result<Mesh, IoError> {
    let mut mesh = Mesh {
        indices_only: true,
        ..Mesh::default()
    };
    let mut first = true;
    for_each_line(path, |n, line| {
        if line.is_empty() || line.starts_with('#') {
            return Ok(true);
        }
        let fields: Vec<&str> = line
            .split([',', ';', '\t', ' '])
            .filter(|f| !f.is_empty())
            .collect();
        if first {
            first = false;
            if fields.iter().any(|f| f.trim().parse::<i64>().is_err()) {
                return Ok(true);
            }
        }
        if fields.len() < 3 {
            return Err(IoError::new(
                IoErrorKind::Parse,
                path,
                format!("expected 3 indices, found {}", fields.len()),
            )
            .at(Location::Line(n)));
        }
        for f in &fields[..3] {
            let v = parse_index(path, n, Some(f.trim()), "triangle index")?;
            if !(0..u32::MAX as i64).contains(&v) {
                return Err(IoError::new(
                    IoErrorKind::Parse,
                    path,
                    format!("index {v} is out of range"),
                )
                .at(Location::Line(n)));
            }
            mesh.triangles.push(v as u32);
        }
        Ok(true)
    })?;
    Ok(mesh)
}
