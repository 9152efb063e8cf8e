//! The one pass over the inputs: every point goes, as a compact record, to the chunk file of
//! its grid cell (buffered per chunk, all buffers flushed when they hold the budget). Also
//! gathered on the way: the exact bounding box, the hull of the whole set, and the inputs'
//! CRS and attributes, checked as `tingrow_io::concatenate` checks them.

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};

use tingrow::region::Rect;
use tingrow::Control;
use tingrow_io::{Crs, IoError, PointCloud, ReadOptions};

use crate::grid::Grid;
use crate::hull::StreamingHull;
use crate::lines::Lines;
use crate::StreamError;

/// One point in a chunk file: x, y, z (`f64`), input file number and point number (`u32`,
/// the point's position in its file's points after the class filter), classification (`u8`)
/// and intensity (`u16`), little-endian: 35 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rec {
    pub xy: [f64; 2],
    pub z: f64,
    pub file: u32,
    pub point: u32,
    pub class: u8,
    pub intensity: u16,
}

pub(crate) const REC_BYTES: usize = 35;

impl Rec {
    pub(crate) fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.xy[0].to_le_bytes());
        out.extend_from_slice(&self.xy[1].to_le_bytes());
        out.extend_from_slice(&self.z.to_le_bytes());
        out.extend_from_slice(&self.file.to_le_bytes());
        out.extend_from_slice(&self.point.to_le_bytes());
        out.push(self.class);
        out.extend_from_slice(&self.intensity.to_le_bytes());
    }

    pub fn get(b: &[u8]) -> Rec {
        let f = |i: usize| f64::from_le_bytes(b[i..i + 8].try_into().expect("8 bytes"));
        let u = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().expect("4 bytes"));
        Rec {
            xy: [f(0), f(8)],
            z: f(16),
            file: u(24),
            point: u(28),
            class: b[32],
            intensity: u16::from_le_bytes([b[33], b[34]]),
        }
    }
}

/// The chunk file of chunk `id`.
pub(crate) fn chunk_path(dir: &Path, id: usize) -> PathBuf {
    dir.join(format!("{id}.bin"))
}

/// Reads chunk `id`'s records (none if it has no file).
pub(crate) fn read_chunk(dir: &Path, id: usize, out: &mut Vec<Rec>) -> Result<(), StreamError> {
    let path = chunk_path(dir, id);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(IoError::from_io(&path, e).into()),
    };
    out.extend(bytes.chunks_exact(REC_BYTES).map(Rec::get));
    Ok(())
}

/// Appends `recs` to their chunk files after the bucketing, with the counts, box and hull.
pub(crate) fn append(
    dir: &Path,
    grid: &Grid,
    b: &mut Bucketed,
    recs: &[Rec],
) -> Result<(), StreamError> {
    let mut by_chunk: Vec<(usize, Vec<u8>)> = Vec::new();
    let mut order: Vec<(usize, usize)> = recs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (cx, cy) = grid.chunk_of(r.xy);
            (grid.chunk_id(cx, cy), i)
        })
        .collect();
    order.sort_unstable();
    for (id, i) in order {
        if by_chunk.last().is_none_or(|(c, _)| *c != id) {
            by_chunk.push((id, Vec::new()));
        }
        recs[i].put(&mut by_chunk.last_mut().expect("one").1);
        b.counts[id] += 1;
    }
    for (id, bytes) in &by_chunk {
        let path = chunk_path(dir, *id);
        let mut f = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| IoError::from_io(&path, e))?;
        f.write_all(bytes).map_err(|e| IoError::from_io(&path, e))?;
        b.chunk_bytes += bytes.len() as u64;
    }
    if recs.is_empty() {
        return Ok(());
    }
    let xy: Vec<[f64; 2]> = recs.iter().map(|r| r.xy).collect();
    let mut bx = b.domain.map_or(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |d| [d.min[0], d.min[1], d.max[0], d.max[1]],
    );
    for p in &xy {
        bx = [
            bx[0].min(p[0]),
            bx[1].min(p[1]),
            bx[2].max(p[0]),
            bx[3].max(p[1]),
        ];
    }
    b.domain = Some(Rect::new([bx[0], bx[1]], [bx[2], bx[3]]));
    b.hull.add(&xy);
    b.points += recs.len() as u64;
    Ok(())
}

/// The estimated extent and point count of the inputs: LAS/LAZ headers where they have one,
/// else the points themselves (text and PLY are read once more for it).
pub(crate) fn estimate(
    paths: &[PathBuf],
    read: &ReadOptions,
    control: &dyn Control,
) -> Result<([f64; 4], u64), StreamError> {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut n = 0u64;
    for p in paths {
        let (count, e) = match tingrow_io::point_extent(p, read)? {
            Some(e) => (e.count, e.bbox),
            None => {
                let c = tingrow_io::read_points_with(p, read, control)?;
                (c.len() as u64, c.bbox())
            }
        };
        if count == 0 {
            continue;
        }
        n += count;
        b = [
            b[0].min(e[0]),
            b[1].min(e[1]),
            b[2].max(e[2]),
            b[3].max(e[3]),
        ];
    }
    if n == 0 {
        b = [0.0; 4];
    }
    Ok((b, n))
}

/// What the bucketing pass learnt.
pub(crate) struct Bucketed {
    /// Records per chunk.
    pub counts: Vec<u64>,
    /// The exact bounding box of all points (`None` without points).
    pub domain: Option<Rect>,
    pub hull: StreamingHull,
    pub crs: Option<Crs>,
    pub has_z: bool,
    pub classification: bool,
    pub intensity: bool,
    pub points: u64,
    pub points_in_file: u64,
    pub filtered_out: u64,
    /// The most bytes the chunk buffers held, and the largest file's point count.
    pub peak_buffer_bytes: u64,
    pub largest_file: u64,
    pub chunk_bytes: u64,
    /// Points read from each input file, in input order.
    pub file_points: Vec<u64>,
}

impl Bucketed {
    /// The metadata of the inputs bucketed, as a cloud without points: what
    /// `tingrow_io::concatenate` checks and merges when parts bucketed apart are joined.
    pub(crate) fn stub(&self) -> PointCloud {
        let mut s = PointCloud::from_xyz(Vec::new(), Some(Vec::new()));
        s.has_z = self.has_z;
        s.crs = self.crs.clone();
        s.classification = self.classification.then(Vec::new);
        s.intensity = self.intensity.then(Vec::new);
        s.source.points_in_file = self.points_in_file;
        s.source.filtered_out = self.filtered_out;
        s
    }
}

/// A cloud's metadata without its points, for `tingrow_io::concatenate`'s checks.
fn stub(c: &PointCloud) -> PointCloud {
    let mut s = PointCloud::from_xyz(Vec::new(), Some(Vec::new()));
    s.has_z = c.has_z;
    s.crs = c.crs.clone();
    s.classification = c.classification.as_ref().map(|_| Vec::new());
    s.intensity = c.intensity.as_ref().map(|_| Vec::new());
    s.source = c.source.clone();
    s
}

/// Chunk buffers, flushed to their files together when they hold `budget` bytes.
struct Buffers<'a> {
    dir: &'a Path,
    bufs: Vec<Vec<u8>>,
    held: u64,
    peak: u64,
    budget: u64,
    written: u64,
}

impl Buffers<'_> {
    fn push(&mut self, id: usize, r: &Rec) -> Result<(), StreamError> {
        r.put(&mut self.bufs[id]);
        self.held += REC_BYTES as u64;
        if self.held >= self.budget {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), StreamError> {
        self.peak = self.peak.max(self.held);
        for (id, buf) in self.bufs.iter_mut().enumerate() {
            if buf.is_empty() {
                continue;
            }
            let path = chunk_path(self.dir, id);
            let mut f = OpenOptions::new()
                .create(true)
                .append(true)
                .open(&path)
                .map_err(|e| IoError::from_io(&path, e))?;
            f.write_all(buf).map_err(|e| IoError::from_io(&path, e))?;
            self.written += buf.len() as u64;
            *buf = Vec::new();
        }
        self.held = 0;
        Ok(())
    }
}

/// Reads every input once, in order, and writes each point to its chunk file under `dir`.
/// The records of `paths[i]` carry file number `first_file + i` (a distributed run buckets
/// its inputs one file a task, [`crate::job::bucket_part`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn bucket(
    paths: &[PathBuf],
    first_file: usize,
    read: &ReadOptions,
    grid: &Grid,
    dir: &Path,
    budget: u64,
    mut lines: Option<&mut Lines>,
    control: &dyn Control,
) -> Result<Bucketed, StreamError> {
    let mut buffers = Buffers {
        dir,
        bufs: vec![Vec::new(); grid.chunks()],
        held: 0,
        peak: 0,
        budget: budget.max(1 << 16),
        written: 0,
    };
    let mut counts = vec![0u64; grid.chunks()];
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut hull = StreamingHull::default();
    let mut stubs: Vec<(PathBuf, PointCloud)> = Vec::with_capacity(paths.len());
    let (mut points, mut largest) = (0u64, 0u64);
    let mut file_points = Vec::with_capacity(paths.len());
    for (i, path) in paths.iter().enumerate() {
        let fi = first_file + i;
        let cloud = tingrow_io::read_points_with(path, read, control)?;
        stubs.push((path.clone(), stub(&cloud)));
        // The checks of `concatenate` (one CRS, all with z or none), on the metadata only.
        tingrow_io::concatenate(stubs.clone())?;
        if fi > u32::MAX as usize || cloud.len() > u32::MAX as usize {
            return Err(StreamError::Options(format!(
                "{}: more than {} files or points in a file",
                path.display(),
                u32::MAX
            )));
        }
        largest = largest.max(cloud.len() as u64);
        for (i, &p) in cloud.xy.iter().enumerate() {
            let (cx, cy) = grid.chunk_of(p);
            let id = grid.chunk_id(cx, cy);
            counts[id] += 1;
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
            let mut z = cloud.z[i];
            if let Some(lines) = lines.as_deref_mut() {
                lines.meet(p, &mut z);
            }
            let r = Rec {
                xy: p,
                z,
                file: fi as u32,
                point: i as u32,
                class: cloud.classification.as_ref().map_or(0, |c| c[i]),
                intensity: cloud.intensity.as_ref().map_or(0, |c| c[i]),
            };
            buffers.push(id, &r)?;
        }
        points += cloud.len() as u64;
        file_points.push(cloud.len() as u64);
        hull.add(&cloud.xy);
        if !control.keep_going(i as u64 + 1, paths.len() as u64) {
            return Err(StreamError::Core(tingrow::Error::Cancelled));
        }
    }
    let all = tingrow_io::concatenate(stubs)?;
    buffers.flush()?;
    Ok(Bucketed {
        counts,
        domain: (points > 0).then(|| Rect::new([b[0], b[1]], [b[2], b[3]])),
        hull,
        crs: all.crs,
        has_z: all.has_z,
        classification: all.classification.is_some(),
        intensity: all.intensity.is_some(),
        points,
        points_in_file: all.source.points_in_file,
        filtered_out: all.source.filtered_out,
        peak_buffer_bytes: buffers.peak,
        largest_file: largest,
        chunk_bytes: buffers.written,
        file_points,
    })
}
