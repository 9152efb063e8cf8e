//! Triangle's file pair (Shewchuk's `triangle` program): `NAME.node` (vertices, with z as the
//! one attribute) and `NAME.ele` (triangles), both 1-based as Triangle writes them by default.
//! The reader takes either file name and accepts 0- or 1-based numbering (from the first
//! vertex number, as Triangle does).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{IoError, IoErrorKind, Location};
use crate::mesh::{Mesh, MeshRef};
use crate::output::{write_err, PendingFile};
use crate::text::{for_each_line, parse_f64, parse_index};

fn pair(path: &Path) -> (PathBuf, PathBuf) {
    (path.with_extension("node"), path.with_extension("ele"))
}

pub(crate) fn write(
    path: &Path,
    mesh: &MeshRef<'_>,
    order: &[u32],
    remap: &[u32],
    control: &dyn tingrow::Control,
) -> Result<Vec<PathBuf>, IoError> {
    let (node_path, ele_path) = pair(path);
    let node = PendingFile::create(&node_path)?;
    let ele = PendingFile::create(&ele_path)?;
    {
        // About 70 bytes a node line.
        let mut w = node.writer_with(control, order.len() as u64 * 70)?;
        let err = write_err(&node_path);
        writeln!(
            w,
            "# Delaunay TIN vertices written by tingrow {}; attribute 1 is z",
            env!("CARGO_PKG_VERSION")
        )
        .map_err(&err)?;
        if let Some(label) = mesh.crs.and_then(|c| c.epsg_label()) {
            writeln!(w, "# crs {label}").map_err(&err)?;
        }
        writeln!(w, "{} 2 1 0", order.len()).map_err(&err)?;
        for (k, &i) in order.iter().enumerate() {
            let [x, y] = mesh.xy[i as usize];
            let z = mesh.z.map_or(0.0, |z| z[i as usize]);
            writeln!(w, "{} {x} {y} {z}", k + 1).map_err(&err)?;
        }
        w.flush().map_err(&err)?;
    }
    {
        let mut w = ele.writer_with(control, mesh.triangles.len() as u64 / 3 * 30)?;
        let err = write_err(&ele_path);
        writeln!(
            w,
            "# Delaunay triangles written by tingrow {}, counter-clockwise",
            env!("CARGO_PKG_VERSION")
        )
        .map_err(&err)?;
        writeln!(w, "{} 3 0", mesh.triangles.len() / 3).map_err(&err)?;
        for (k, t) in mesh.triangles.chunks_exact(3).enumerate() {
            writeln!(
                w,
                "{} {} {} {}",
                k + 1,
                remap[t[0] as usize] + 1,
                remap[t[1] as usize] + 1,
                remap[t[2] as usize] + 1
            )
            .map_err(&err)?;
        }
        w.flush().map_err(&err)?;
    }
    node.commit()?;
    ele.commit()?;
    Ok(vec![node_path, ele_path])
}

fn strip(line: &str) -> &str {
    line.split('#').next().unwrap_or("").trim()
}

pub(crate) fn read(path: &Path) -> Result<Mesh, IoError> {
    let (node_path, ele_path) = pair(path);
    for p in [&node_path, &ele_path] {
        if !p.exists() {
            return Err(IoError::new(
                IoErrorKind::NotFound,
                p,
                "no such file (Triangle meshes are a .node and .ele pair)",
            ));
        }
    }
    let mut mesh = Mesh::default();
    let mut z = Vec::new();
    let mut expected: Option<(usize, usize)> = None;
    let mut base: Option<i64> = None;
    for_each_line(&node_path, |n, line| {
        let line = strip(line);
        if line.is_empty() {
            return Ok(true);
        }
        let mut tok = line.split_ascii_whitespace();
        match expected {
            None => {
                let nv = parse_index(&node_path, n, tok.next(), "vertex count")?;
                let _dim = tok.next();
                let attrs = match tok.next() {
                    Some(t) => parse_index(&node_path, n, Some(t), "attribute count")?,
                    None => 0,
                };
                expected = Some((nv.max(0) as usize, attrs.max(0) as usize));
            }
            Some((nv, attrs)) => {
                if mesh.xy.len() >= nv {
                    return Ok(false);
                }
                let id = parse_index(&node_path, n, tok.next(), "vertex number")?;
                let b = *base.get_or_insert(id);
                if id - b != mesh.xy.len() as i64 {
                    return Err(IoError::new(
                        IoErrorKind::Corrupt,
                        &node_path,
                        format!("vertex number {id} is out of sequence"),
                    )
                    .at(Location::Line(n)));
                }
                let x = parse_f64(&node_path, n, tok.next(), "x")?;
                let y = parse_f64(&node_path, n, tok.next(), "y")?;
                let zv = if attrs > 0 {
                    parse_f64(&node_path, n, tok.next(), "attribute")?
                } else {
                    0.0
                };
                mesh.xy.push([x, y]);
                z.push(zv);
            }
        }
        Ok(true)
    })?;
    let (nv, attrs) = expected
        .ok_or_else(|| IoError::new(IoErrorKind::Truncated, &node_path, "no header line"))?;
    if mesh.xy.len() != nv {
        return Err(IoError::new(
            IoErrorKind::Truncated,
            &node_path,
            format!(
                "the header announces {nv} vertices, the file has {}",
                mesh.xy.len()
            ),
        ));
    }
    let base = base.unwrap_or(1);
    let mut nt: Option<usize> = None;
    let mut read_t = 0usize;
    for_each_line(&ele_path, |n, line| {
        let line = strip(line);
        if line.is_empty() {
            return Ok(true);
        }
        let mut tok = line.split_ascii_whitespace();
        match nt {
            None => {
                nt = Some(parse_index(&ele_path, n, tok.next(), "triangle count")?.max(0) as usize)
            }
            Some(count) => {
                if read_t >= count {
                    return Ok(false);
                }
                let _id = tok.next();
                for _ in 0..3 {
                    let v = parse_index(&ele_path, n, tok.next(), "vertex index")? - base;
                    if v < 0 || v >= nv as i64 {
                        return Err(IoError::new(
                            IoErrorKind::Corrupt,
                            &ele_path,
                            format!("vertex {} is out of range", v + base),
                        )
                        .at(Location::Line(n)));
                    }
                    mesh.triangles.push(v as u32);
                }
                read_t += 1;
            }
        }
        Ok(true)
    })?;
    if nt != Some(read_t) {
        return Err(IoError::new(
            IoErrorKind::Truncated,
            &ele_path,
            format!(
                "the header announces {} triangles, the file has {read_t}",
                nt.unwrap_or(0)
            ),
        ));
    }
    if attrs > 0 {
        mesh.z = Some(z);
    }
    Ok(mesh)
}
