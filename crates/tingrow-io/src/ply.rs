//! Stanford PLY: a streaming reader for ASCII and binary (little- and big-endian) files that
//! takes the vertex coordinates (and classification/intensity, and faces for meshes), and the
//! binary little-endian writer. Coordinates are written as `double`: `float` steps by 3 cm at
//! 4.5e5, the size of projected LiDAR coordinates. The CRS travels in `comment crs ...` lines.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use tingrow::Control;

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind, Location};
use crate::mesh::{Mesh, MeshRef};
use crate::output::{write_err, PendingFile};
use crate::points::{cancelled, PointCloud, ReadOptions};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn decode(self, b: &[u8], enc: Encoding) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if enc == Encoding::Big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    crs: Option<Crs>,
    lines: u64,
}

fn corrupt(path: &Path, line: u64, msg: impl Into<String>) -> IoError {
    IoError::new(IoErrorKind::Corrupt, path, msg).at(Location::Line(line))
}

fn read_header(path: &Path, r: &mut impl BufRead) -> Result<Header, IoError> {
    let mut line = String::new();
    let mut n: u64 = 0;
    let mut next = |line: &mut String, n: &mut u64| -> Result<bool, IoError> {
        line.clear();
        let mut bytes = Vec::new();
        let got = r
            .read_until(b'\n', &mut bytes)
            .map_err(|e| IoError::from_io(path, e))?;
        if got > 4096 {
            return Err(corrupt(
                path,
                *n + 1,
                "header line longer than 4096 bytes: not a PLY header",
            ));
        }
        *n += 1;
        *line = String::from_utf8_lossy(&bytes)
            .trim_end_matches(['\n', '\r'])
            .to_string();
        Ok(got > 0)
    };
    if !next(&mut line, &mut n)? || line.trim() != "ply" {
        return Err(IoError::new(
            IoErrorKind::Corrupt,
            path,
            "not a PLY file (it does not start with 'ply')",
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut crs: Option<Crs> = None;
    loop {
        if !next(&mut line, &mut n)? {
            return Err(IoError::new(
                IoErrorKind::Truncated,
                path,
                "the PLY header has no 'end_header' line",
            ));
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            None => continue,
            Some("end_header") => break,
            Some("format") => {
                encoding = Some(match words.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => {
                        return Err(corrupt(
                            path,
                            n,
                            format!("unknown PLY format {:?}", other.unwrap_or("")),
                        ))
                    }
                })
            }
            Some("comment") | Some("obj_info") => {
                let rest = line.trim_start()[words[0].len()..].trim();
                if let Some(wkt) = rest.strip_prefix("crs_wkt ") {
                    crs = Some(Crs::from_wkt(wkt));
                } else if let Some(label) = rest.strip_prefix("crs ") {
                    if crs.is_none() {
                        let code = label
                            .split_whitespace()
                            .next()
                            .and_then(|l| l.strip_prefix("EPSG:"))
                            .and_then(|c| c.parse().ok());
                        if let Some(code) = code {
                            crs = Some(Crs::from_epsg(code));
                        }
                    }
                }
            }
            Some("element") => {
                let (Some(name), Some(count)) = (
                    words.get(1),
                    words.get(2).and_then(|c| c.parse::<u64>().ok()),
                ) else {
                    return Err(corrupt(
                        path,
                        n,
                        format!("bad element line '{}'", crate::error::shorten(&line)),
                    ));
                };
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(corrupt(path, n, "property before any element"));
                };
                let prop = if words.get(1) == Some(&"list") {
                    match (
                        words.get(2).and_then(|t| Scalar::parse(t)),
                        words.get(3).and_then(|t| Scalar::parse(t)),
                        words.get(4),
                    ) {
                        (Some(count), Some(item), Some(name)) => Property::List {
                            name: name.to_string(),
                            count,
                            item,
                        },
                        _ => {
                            return Err(corrupt(
                                path,
                                n,
                                format!("bad property line '{}'", crate::error::shorten(&line)),
                            ))
                        }
                    }
                } else {
                    match (words.get(1).and_then(|t| Scalar::parse(t)), words.get(2)) {
                        (Some(ty), Some(name)) => Property::Scalar {
                            name: name.to_string(),
                            ty,
                        },
                        _ => {
                            return Err(corrupt(
                                path,
                                n,
                                format!("bad property line '{}'", crate::error::shorten(&line)),
                            ))
                        }
                    }
                };
                el.props.push(prop);
            }
            Some(other) => {
                return Err(corrupt(
                    path,
                    n,
                    format!(
                        "unknown PLY header keyword '{}'",
                        crate::error::shorten(other)
                    ),
                ))
            }
        }
    }
    let Some(encoding) = encoding else {
        return Err(IoError::new(
            IoErrorKind::Corrupt,
            path,
            "the PLY header has no 'format' line",
        ));
    };
    Ok(Header {
        encoding,
        elements,
        crs,
        lines: n,
    })
}

/// Streams the values of one element, record by record.
struct ElementReader<'a, R: BufRead> {
    r: &'a mut R,
    enc: Encoding,
    path: &'a Path,
    line: u64,
    text: String,
    bytes: Vec<u8>,
}

impl<R: BufRead> ElementReader<'_, R> {
    /// Reads one record: scalar values in `scalars` (in property order), list items in `lists`.
    fn record(
        &mut self,
        el: &Element,
        scalars: &mut Vec<f64>,
        lists: &mut [Vec<f64>],
    ) -> Result<(), IoError> {
        scalars.clear();
        lists.iter_mut().for_each(Vec::clear);
        if self.enc == Encoding::Ascii {
            self.text.clear();
            let got = self
                .r
                .read_line(&mut self.text)
                .map_err(|e| IoError::from_io(self.path, e))?;
            self.line += 1;
            if got == 0 {
                return Err(IoError::new(
                    IoErrorKind::Truncated,
                    self.path,
                    format!("the file ends inside the '{}' element", el.name),
                )
                .at(Location::Line(self.line)));
            }
            let mut tokens = self.text.split_ascii_whitespace();
            let (path, line) = (self.path, self.line);
            let mut num = |what: &str| -> Result<f64, IoError> {
                let t = tokens.next().ok_or_else(|| {
                    IoError::new(
                        IoErrorKind::Parse,
                        path,
                        format!("missing value for '{what}'"),
                    )
                    .at(Location::Line(line))
                })?;
                t.parse::<f64>().map_err(|_| {
                    IoError::new(
                        IoErrorKind::Parse,
                        path,
                        format!(
                            "'{}' for '{what}' is not a number",
                            crate::error::shorten(t)
                        ),
                    )
                    .at(Location::Line(line))
                })
            };
            let mut li = 0;
            for p in &el.props {
                match p {
                    Property::Scalar { name, .. } => scalars.push(num(name)?),
                    Property::List { name, .. } => {
                        let k = num(name)?;
                        if !(0.0..=1e6).contains(&k) || k.fract() != 0.0 {
                            return Err(corrupt(
                                path,
                                line,
                                format!("list length {k} of '{name}' is impossible"),
                            ));
                        }
                        for _ in 0..k as usize {
                            let v = num(name)?;
                            lists[li].push(v);
                        }
                        li += 1;
                    }
                }
            }
            return Ok(());
        }
        let mut li = 0;
        for p in &el.props {
            match p {
                Property::Scalar { ty, .. } => {
                    let v = self.read_scalar(*ty, el)?;
                    scalars.push(v);
                }
                Property::List { count, item, name } => {
                    let k = self.read_scalar(*count, el)?;
                    if !(0.0..=1e6).contains(&k) {
                        return Err(IoError::new(
                            IoErrorKind::Corrupt,
                            self.path,
                            format!("list length {k} of '{name}' is impossible"),
                        ));
                    }
                    for _ in 0..k as usize {
                        let v = self.read_scalar(*item, el)?;
                        lists[li].push(v);
                    }
                    li += 1;
                }
            }
        }
        Ok(())
    }

    fn read_scalar(&mut self, ty: Scalar, el: &Element) -> Result<f64, IoError> {
        let size = ty.size();
        self.bytes.resize(size, 0);
        self.r.read_exact(&mut self.bytes).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                IoError::new(
                    IoErrorKind::Truncated,
                    self.path,
                    format!("the file ends inside the '{}' element", el.name),
                )
            } else {
                IoError::from_io(self.path, e)
            }
        })?;
        Ok(ty.decode(&self.bytes, self.enc))
    }
}

/// What a PLY file holds, for points and for meshes.
struct PlyData {
    xy: Vec<[f64; 2]>,
    z: Option<Vec<f64>>,
    class: Option<Vec<u8>>,
    intensity: Option<Vec<u16>>,
    triangles: Vec<u32>,
    crs: Option<Crs>,
}

fn read_ply(path: &Path, want_faces: bool, control: &dyn Control) -> Result<PlyData, IoError> {
    let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let file_len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut r = BufReader::with_capacity(1 << 20, file);
    let header = read_header(path, &mut r)?;
    let mut out = PlyData {
        xy: Vec::new(),
        z: None,
        class: None,
        intensity: None,
        triangles: Vec::new(),
        crs: header.crs.clone(),
    };
    let mut er = ElementReader {
        r: &mut r,
        enc: header.encoding,
        path,
        line: header.lines,
        text: String::new(),
        bytes: Vec::new(),
    };
    let mut seen_vertex = false;
    for el in &header.elements {
        let record_min = if header.encoding == Encoding::Ascii {
            2
        } else {
            el.props.len().max(1) as u64
        };
        if el.count > file_len / record_min + 1 {
            return Err(IoError::new(
                IoErrorKind::Truncated,
                path,
                format!(
                    "the header announces {} '{}' records, more than the file can hold",
                    el.count, el.name
                ),
            ));
        }
        let mut scalars = Vec::new();
        let mut lists: Vec<Vec<f64>> = vec![
            Vec::new();
            el.props
                .iter()
                .filter(|p| matches!(p, Property::List { .. }))
                .count()
        ];
        if el.name == "vertex" {
            seen_vertex = true;
            let scalar_pos = |names: &[&str]| {
                el.props
                    .iter()
                    .filter(|p| matches!(p, Property::Scalar { .. }))
                    .position(|p| names.iter().any(|n| p.name().eq_ignore_ascii_case(n)))
            };
            let (Some(xi), Some(yi)) = (scalar_pos(&["x"]), scalar_pos(&["y"])) else {
                return Err(IoError::new(
                    IoErrorKind::Corrupt,
                    path,
                    "the 'vertex' element has no x and y properties",
                ));
            };
            let zi = scalar_pos(&["z"]);
            let ci = scalar_pos(&["classification", "class"]);
            let ii = scalar_pos(&["intensity", "scalar_intensity"]);
            let n = el.count as usize;
            out.xy.reserve_exact(n);
            let mut z = zi.map(|_| Vec::with_capacity(n));
            let mut class = ci.map(|_| Vec::with_capacity(n));
            let mut inten = ii.map(|_| Vec::with_capacity(n));
            for i in 0..el.count {
                er.record(el, &mut scalars, &mut lists).map_err(|e| {
                    if e.location().is_none() {
                        e.at(Location::Point(i))
                    } else {
                        e
                    }
                })?;
                let (x, y) = (scalars[xi], scalars[yi]);
                let zv = zi.map(|k| scalars[k]);
                if !(x.is_finite() && y.is_finite() && zv.is_none_or(f64::is_finite)) {
                    return Err(IoError::new(
                        IoErrorKind::NonFinite,
                        path,
                        "a coordinate is NaN or infinite",
                    )
                    .at(if header.encoding == Encoding::Ascii {
                        Location::Line(er.line)
                    } else {
                        Location::Point(i)
                    }));
                }
                out.xy.push([x, y]);
                if let (Some(z), Some(v)) = (z.as_mut(), zv) {
                    z.push(v);
                }
                if let (Some(c), Some(k)) = (class.as_mut(), ci) {
                    c.push(scalars[k].clamp(0.0, 255.0) as u8);
                }
                if let (Some(c), Some(k)) = (inten.as_mut(), ii) {
                    c.push(scalars[k].clamp(0.0, 65535.0) as u16);
                }
                if i % 262_144 == 262_143 && !control.keep_going(i + 1, el.count) {
                    return Err(cancelled(path));
                }
            }
            out.z = z;
            out.class = class;
            out.intensity = inten;
        } else if el.name == "face" && want_faces {
            let Some(li) = el
                .props
                .iter()
                .filter(|p| matches!(p, Property::List { .. }))
                .position(|p| p.name() == "vertex_indices" || p.name() == "vertex_index")
            else {
                return Err(IoError::new(
                    IoErrorKind::Corrupt,
                    path,
                    "the 'face' element has no vertex_indices list",
                ));
            };
            out.triangles.reserve_exact(3 * el.count as usize);
            for i in 0..el.count {
                er.record(el, &mut scalars, &mut lists).map_err(|e| {
                    if e.location().is_none() {
                        e.at(Location::Face(i))
                    } else {
                        e
                    }
                })?;
                let f = &lists[li];
                if f.len() < 3 {
                    return Err(IoError::new(
                        IoErrorKind::Corrupt,
                        path,
                        format!("face {i} has {} vertices", f.len()),
                    ));
                }
                // Polygons become fans; a TIN has triangles only, which pass through unchanged.
                for k in 1..f.len() - 1 {
                    for v in [f[0], f[k], f[k + 1]] {
                        if !(0.0..u32::MAX as f64).contains(&v) {
                            return Err(IoError::new(
                                IoErrorKind::Corrupt,
                                path,
                                format!("face {i} has vertex index {v}"),
                            ));
                        }
                        out.triangles.push(v as u32);
                    }
                }
            }
        } else {
            if el.name == "face" && !want_faces && seen_vertex {
                break;
            }
            for _ in 0..el.count {
                er.record(el, &mut scalars, &mut lists)?;
            }
        }
    }
    if !seen_vertex {
        return Err(IoError::new(
            IoErrorKind::Corrupt,
            path,
            "the PLY file has no 'vertex' element",
        ));
    }
    Ok(out)
}

pub(crate) fn read_points(
    path: &Path,
    _options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let data = read_ply(path, false, control)?;
    let n = data.xy.len();
    let has_z = data.z.is_some();
    Ok(PointCloud {
        xy: data.xy,
        z: data.z.unwrap_or_else(|| vec![0.0; n]),
        has_z,
        classification: data.class,
        intensity: data.intensity,
        crs: data.crs,
        source: crate::points::SourceInfo {
            points_in_file: n as u64,
            ..Default::default()
        },
    })
}

/// The number of faces the PLY header announces (0 for a point file), reading the header only.
pub(crate) fn face_count(path: &Path) -> Result<u64, IoError> {
    let file = std::fs::File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let mut r = std::io::BufReader::new(file);
    let header = read_header(path, &mut r)?;
    Ok(header
        .elements
        .iter()
        .filter(|e| e.name == "face")
        .map(|e| e.count)
        .sum())
}

pub(crate) fn read_mesh(path: &Path) -> Result<Mesh, IoError> {
    let data = read_ply(path, true, &tingrow::NoControl)?;
    Ok(Mesh {
        xy: data.xy,
        z: data.z,
        triangles: data.triangles,
        crs: data.crs,
        indices_only: false,
    })
}

/// Binary little-endian PLY: `vertex` (x, y, z as double; classification uchar and intensity
/// ushort when given) and `face` (`list uchar int vertex_indices`).
pub(crate) fn write(
    path: &Path,
    mesh: &MeshRef<'_>,
    order: &[u32],
    remap: &[u32],
    edges: &[[u32; 2]],
    control: &dyn tingrow::Control,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    let edges: Vec<[u32; 2]> = edges
        .iter()
        .map(|e| [remap[e[0] as usize], remap[e[1] as usize]])
        .filter(|e| e[0] != u32::MAX && e[1] != u32::MAX)
        .collect();
    let per_vertex =
        24 + u64::from(mesh.classification.is_some()) + 2 * u64::from(mesh.intensity.is_some());
    let total = order.len() as u64 * per_vertex + mesh.triangles.len() as u64 / 3 * 13;
    let mut w = pending.writer_with(control, total)?;
    let err = write_err(path);
    let mut h = String::from("ply\nformat binary_little_endian 1.0\n");
    h.push_str(&format!(
        "comment generated by tingrow {} (Delaunay TIN)\n",
        env!("CARGO_PKG_VERSION")
    ));
    if let Some(crs) = mesh.crs {
        if let Some(label) = crs.epsg_label() {
            h.push_str(&format!("comment crs {label}\n"));
        }
        if let Some(wkt) = &crs.wkt {
            h.push_str(&format!("comment crs_wkt {wkt}\n"));
        }
    }
    h.push_str(&format!(
        "element vertex {}\nproperty double x\nproperty double y\nproperty double z\n",
        order.len()
    ));
    if mesh.classification.is_some() {
        h.push_str("property uchar classification\n");
    }
    if mesh.intensity.is_some() {
        h.push_str("property ushort intensity\n");
    }
    h.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\n",
        mesh.triangles.len() / 3
    ));
    if !edges.is_empty() {
        h.push_str(&format!(
            "element edge {}\nproperty int vertex1\nproperty int vertex2\n",
            edges.len()
        ));
    }
    h.push_str("end_header\n");
    w.write_all(h.as_bytes()).map_err(&err)?;
    for &i in order {
        let i = i as usize;
        let [x, y] = mesh.xy[i];
        let z = mesh.z.map_or(0.0, |z| z[i]);
        w.write_all(&x.to_le_bytes()).map_err(&err)?;
        w.write_all(&y.to_le_bytes()).map_err(&err)?;
        w.write_all(&z.to_le_bytes()).map_err(&err)?;
        if let Some(c) = mesh.classification {
            w.write_all(&[c[i]]).map_err(&err)?;
        }
        if let Some(v) = mesh.intensity {
            w.write_all(&v[i].to_le_bytes()).map_err(&err)?;
        }
    }
    let mut rec = [0u8; 13];
    rec[0] = 3;
    for t in mesh.triangles.chunks_exact(3) {
        for k in 0..3 {
            rec[1 + 4 * k..5 + 4 * k].copy_from_slice(&(remap[t[k] as usize] as i32).to_le_bytes());
        }
        w.write_all(&rec).map_err(&err)?;
    }
    for e in &edges {
        w.write_all(&(e[0] as i32).to_le_bytes()).map_err(&err)?;
        w.write_all(&(e[1] as i32).to_le_bytes()).map_err(&err)?;
    }
    w.flush().map_err(&err)?;
    drop(w);
    pending.commit()
}

/// Binary PLY of points only (a `vertex` element, no faces).
pub(crate) fn write_points(path: &Path, cloud: &PointCloud) -> Result<(), IoError> {
    let order: Vec<u32> = (0..cloud.len() as u32).collect();
    let mesh = MeshRef {
        xy: &cloud.xy,
        z: Some(&cloud.z),
        triangles: &[],
        classification: cloud.classification.as_deref(),
        intensity: cloud.intensity.as_deref(),
        crs: cloud.crs.as_ref(),
    };
    write(path, &mesh, &order, &order, &[], &tingrow::NoControl)
}
