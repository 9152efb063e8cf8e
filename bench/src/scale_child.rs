//! The scale benchmark's point sets, its one timed run, and its engine process.
//!
//! A run is the whole public path a caller takes: the working copy (`PointSet::new`, which
//! validates and copies the points) and then `build_point_set`, timed separately; the CPU
//! time of the process (all threads, exited ones included) is read around it from
//! `/proc/self/stat`. The engine process (`tingrow-bench scale-child SET THREADS TILES`) makes
//! its point set *inside* the process (100M points are 1.6 GB: no file), then speaks the
//! protocol of [`crate::measure`]: `ready`, `go`, `done <seconds> key=value ...`, and after the
//! parent has read the peak memory, on request, `fingerprint` (an order-independent hash of
//! the triangle set) and `validate` (the exact validator, run after everything but the points
//! and the triangles has been freed). This module never changes how the engine is called.

use std::io::{BufRead, Write};
use std::time::Instant;

use tingrow::{PointSet, Stats, Triangulation};

/// Which generator makes a point set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `tingrow_gen::uniform(n, seed)`.
    Uniform,
    /// `with_duplicates(lidar_tile(⌈n / 1.05⌉, seed), 0.05, seed + 1)` cut to `n` points.
    Lidar,
}

/// A point set: generator, size, seed. Written `uniform:N:SEED` or `lidar:N:SEED`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SetSpec {
    /// Generator.
    pub kind: Kind,
    /// Points, duplicates included.
    pub n: usize,
    /// Seed.
    pub seed: u64,
}

/// Share of extra exact copies in the LiDAR-like sets.
pub const LIDAR_DUPLICATE_SHARE: f64 = 0.05;

impl SetSpec {
    /// Uniform points in the unit square.
    pub fn uniform(n: usize, seed: u64) -> SetSpec {
        SetSpec {
            kind: Kind::Uniform,
            n,
            seed,
        }
    }

    /// A LiDAR-like, mm-quantised tile with duplicates.
    pub fn lidar(n: usize, seed: u64) -> SetSpec {
        SetSpec {
            kind: Kind::Lidar,
            n,
            seed,
        }
    }

    /// The `kind:n:seed` form (the child's argument).
    pub fn arg(&self) -> String {
        let kind = match self.kind {
            Kind::Uniform => "uniform",
            Kind::Lidar => "lidar",
        };
        format!("{kind}:{}:{}", self.n, self.seed)
    }

    /// Parses the `kind:n:seed` form.
    pub fn parse(s: &str) -> Result<SetSpec, String> {
        let bad = || format!("bad point set {s:?} (want uniform:N:SEED or lidar:N:SEED)");
        let mut it = s.split(':');
        let kind = match it.next() {
            Some("uniform") => Kind::Uniform,
            Some("lidar") => Kind::Lidar,
            _ => return Err(bad()),
        };
        let n = it.next().and_then(|v| v.parse().ok()).ok_or_else(bad)?;
        let seed = it.next().and_then(|v| v.parse().ok()).ok_or_else(bad)?;
        if it.next().is_some() {
            return Err(bad());
        }
        Ok(SetSpec { kind, n, seed })
    }

    /// Short name for tables.
    pub fn name(&self) -> String {
        let kind = match self.kind {
            Kind::Uniform => "uniform",
            Kind::Lidar => "LiDAR-like",
        };
        format!("{kind} {}", crate::points::size_label(self.n))
    }

    /// How the set is made, for the report.
    pub fn recipe(&self) -> String {
        match self.kind {
            Kind::Uniform => format!("`uniform({}, {})`", self.n, self.seed),
            Kind::Lidar => format!(
                "`with_duplicates(lidar_tile({}, {}), {LIDAR_DUPLICATE_SHARE}, {})` cut to {} points",
                lidar_base(self.n),
                self.seed,
                self.seed + 1,
                self.n
            ),
        }
    }

    /// Makes the points (deterministic).
    pub fn make(&self) -> Vec<[f64; 2]> {
        match self.kind {
            Kind::Uniform => tingrow_gen::uniform(self.n, self.seed),
            Kind::Lidar => {
                let base = tingrow_gen::lidar_tile(lidar_base(self.n), self.seed);
                let mut pts =
                    tingrow_gen::with_duplicates(base, LIDAR_DUPLICATE_SHARE, self.seed + 1);
                pts.truncate(self.n);
                pts.shrink_to_fit();
                pts
            }
        }
    }
}

/// Base points of a LiDAR-like set of `n` points: enough that the copies bring it to `n`.
fn lidar_base(n: usize) -> usize {
    (n as f64 / (1.0 + LIDAR_DUPLICATE_SHARE)).ceil() as usize
}

/// How the engine is called.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mode {
    /// `threads(n)`.
    pub threads: usize,
    /// `tiles_per_thread(k)` (ignored for one thread).
    pub tiles_per_thread: usize,
}

impl Mode {
    /// The builder for this mode: growth, default duplicate policy and halo.
    pub fn builder(&self) -> tingrow::TriangulationBuilder<'static> {
        Triangulation::builder()
            .algorithm(tingrow::Algorithm::Growth)
            .threads(self.threads)
            .tiles_per_thread(self.tiles_per_thread)
    }

    /// Label for tables: `1 thread`, `2 threads, 8 tiles/thread`.
    pub fn label(&self) -> String {
        if self.threads == 1 {
            "1 thread".into()
        } else {
            format!(
                "{} threads × {} tiles/thread",
                self.threads, self.tiles_per_thread
            )
        }
    }
}

/// What one run measured.
#[derive(Clone, Debug)]
pub struct Run {
    /// Seconds of `PointSet::new` (validation and the working copy).
    pub copy: f64,
    /// Seconds of `build_point_set`.
    pub build: f64,
    /// CPU seconds of the process over both, all threads.
    pub cpu: f64,
    /// The engine's statistics.
    pub stats: Stats,
}

impl Run {
    /// Wall seconds of the whole call (copy + build).
    pub fn total(&self) -> f64 {
        self.copy + self.build
    }

    /// Seconds of the parts that run on one thread: working copy, index (with duplicate
    /// merging), hull, stitching, final pass, output. For one thread, growth is serial too but
    /// is not counted here.
    pub fn serial(&self) -> f64 {
        let s = &self.stats.seconds;
        let par = self
            .stats
            .parallel
            .map_or(0.0, |p| p.stitch_seconds + p.final_pass_seconds);
        self.copy + s.index + s.hull + s.output + par
    }

    /// The `key=value` words of the child's `done` line.
    pub fn words(&self) -> String {
        let s = &self.stats;
        let mut w = format!(
            "copy={:.6} build={:.6} cpu={:.6} index={:.6} hull={:.6} growth={:.6} output={:.6} \
             vertices={} duplicates={} triangles={} engine_bytes={}",
            self.copy,
            self.build,
            self.cpu,
            s.seconds.index,
            s.seconds.hull,
            s.seconds.growth,
            s.seconds.output,
            s.vertices,
            s.duplicates,
            s.triangles,
            s.engine_bytes
        );
        if let Some(p) = s.parallel {
            w.push_str(&format!(
                " tiles={} tile_s={:.6} stitch_s={:.6} final_s={:.6} final_tris={} tile_tris={} loaded={}",
                p.tiles,
                p.tile_seconds,
                p.stitch_seconds,
                p.final_pass_seconds,
                p.final_pass_triangles,
                p.tile_triangles,
                p.loaded_points
            ));
        }
        w
    }
}

/// One timed run: `PointSet::new(points)` then `mode.builder().build_point_set(set)`.
pub fn run_once(points: &[[f64; 2]], mode: Mode) -> Result<(Run, Triangulation), String> {
    let builder = mode.builder();
    let cpu0 = process_cpu_seconds();
    let t0 = Instant::now();
    let set = PointSet::new(points).map_err(|e| format!("tingrow {}: {e}", e.kind()))?;
    let t1 = Instant::now();
    let tri = builder
        .build_point_set(set)
        .map_err(|e| format!("tingrow {}: {e}", e.kind()))?;
    let t2 = Instant::now();
    let cpu1 = process_cpu_seconds();
    let run = Run {
        copy: (t1 - t0).as_secs_f64(),
        build: (t2 - t1).as_secs_f64(),
        cpu: (cpu1 - cpu0).max(0.0),
        stats: tri.stats.clone(),
    };
    Ok((run, tri))
}

/// User + system CPU seconds of this process, all threads including exited ones (fields 14
/// and 15 of `/proc/self/stat`, in clock ticks).
pub fn process_cpu_seconds() -> f64 {
    let text = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = text.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / crate::measure::clock_ticks_per_second()
}

/// An order-independent hash of a triangle set: each triangle rotated to start at its smallest
/// vertex (orientation kept), hashed, and the hashes summed. Equal sets give equal values;
/// different sets collide with probability about 2^-64.
pub fn fingerprint(triangles: &[u32]) -> u64 {
    fn mix(mut z: u64) -> u64 {
        // splitmix64's finaliser.
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    triangles
        .chunks_exact(3)
        .map(|t| {
            let m = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            let (a, b, c) = (t[m], t[(m + 1) % 3], t[(m + 2) % 3]);
            mix(mix(mix(a as u64 ^ 0x9e37_79b9_7f4a_7c15) ^ b as u64) ^ c as u64)
        })
        .fold(0u64, u64::wrapping_add)
}

/// `MemAvailable` of `/proc/meminfo` in bytes (0 if unreadable).
pub fn mem_available() -> u64 {
    meminfo_kb("MemAvailable:") * 1024
}

fn meminfo_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .unwrap_or_default()
        .lines()
        .find_map(|l| l.strip_prefix(key)?.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Extra bytes `tingrow::check` allocates for `n` points and `t` triangles (beyond the points
/// and triangles it is given): its rescaled copy of the points (16 B/pt), four `u32` tables
/// over the points, and 12 bytes per half-edge for the edge sort (interior edges are tested
/// as the sorted runs are read, so nothing per edge outlives the sort).
pub fn validator_bytes(n: usize, t: usize) -> u64 {
    (32 * n + 36 * t) as u64
}

/// This process's `VmHWM` (peak resident set) in bytes.
fn own_peak_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .find_map(|l| {
            l.strip_prefix("VmHWM:")?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .unwrap_or(0u64)
        * 1024
}

fn say(msg: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{msg}");
    let _ = out.flush();
}

fn next_line(input: &mut impl BufRead) -> String {
    let mut line = String::new();
    if input.read_line(&mut line).unwrap_or(0) == 0 {
        return "exit".into();
    }
    line.trim().to_string()
}

/// The engine process: `set` as `kind:n:seed`. Returns the exit code.
pub fn child(set: &str, mode: Mode) -> i32 {
    // This process is by far the largest on the machine when it runs 100M points: if memory
    // runs out, let the kernel end it rather than someone else's work.
    let _ = std::fs::write("/proc/self/oom_score_adj", "1000");
    match child_inner(set, mode) {
        Ok(()) => 0,
        Err(e) => {
            say(&format!("error {e}"));
            1
        }
    }
}

fn child_inner(set: &str, mode: Mode) -> Result<(), String> {
    let spec = SetSpec::parse(set)?;
    let mut stdin = std::io::stdin().lock();
    let points = spec.make();
    say("ready");
    if next_line(&mut stdin) != "go" {
        return Ok(());
    }
    let (run, tri) = run_once(&points, mode)?;
    say(&format!("done {:.9} {}", run.total(), run.words()));
    let mut tri = Some(tri);
    loop {
        match next_line(&mut stdin).as_str() {
            "fingerprint" => match &tri {
                Some(t) => say(&format!(
                    "fingerprint {:016x} triangles={}",
                    fingerprint(&t.triangles),
                    t.num_triangles()
                )),
                None => say("error fingerprint after validate"),
            },
            "validate" => {
                let Some(t) = tri.take() else {
                    say("error validate twice");
                    continue;
                };
                say(&validate(&points, t));
            }
            _ => return Ok(()),
        }
    }
}

/// Frees everything but the triangles, then runs the exact validator if the machine has the
/// memory for it. The reply line starts with `validate`.
fn validate(points: &[[f64; 2]], tri: Triangulation) -> String {
    // Free the other arrays now (a partly moved value keeps its other fields to the end of
    // the scope).
    let Triangulation {
        triangles,
        halfedges,
        hull,
        vertex_of,
        constrained,
        stats,
        segments,
        added_points,
        added_z,
    } = tri;
    drop((halfedges, hull, vertex_of, constrained, stats));
    drop((segments, added_points, added_z));
    let t_count = triangles.len() / 3;
    // `check_flat` would copy the flat list into triples while keeping the flat list; make the
    // triples and free the flat list first (the same validator, 12 B/pt less at its peak).
    let tris: Vec<[u32; 3]> = triangles
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    drop(triangles);
    let need = validator_bytes(points.len(), t_count);
    let avail = mem_available();
    // A margin of 5% and 1 GiB for everything else on the machine.
    if (need as f64) * 1.05 + (1u64 << 30) as f64 > avail as f64 {
        return format!(
            "validate skipped=1 need_bytes={need} available_bytes={avail} triangles={t_count}"
        );
    }
    let t = Instant::now();
    let report = tingrow::check(points, &tris);
    let secs = t.elapsed().as_secs_f64();
    let first = report
        .problems
        .first()
        .map(|p| format!("{p:?}").replace(char::is_whitespace, ""))
        .unwrap_or_else(|| "-".into());
    format!(
        "validate skipped=0 valid={} problems={} triangles={} distinct={} hull={} interior_edges={} \
         seconds={secs:.3} peak_bytes={} need_bytes={need} available_bytes={avail} first={first}",
        report.is_valid(),
        report.problem_count,
        report.triangles,
        report.distinct_points,
        report.hull_points,
        report.interior_edges,
        own_peak_bytes()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_specs_round_trip_and_make_their_size() {
        for spec in [SetSpec::uniform(1000, 4), SetSpec::lidar(2100, 6)] {
            assert_eq!(SetSpec::parse(&spec.arg()).unwrap(), spec);
            let pts = spec.make();
            assert_eq!(pts.len(), spec.n);
            assert_eq!(pts, spec.make(), "deterministic");
        }
        assert!(SetSpec::parse("uniform:10").is_err());
        assert!(SetSpec::parse("grid:10:1").is_err());
    }

    #[test]
    fn lidar_sets_have_duplicates_and_millimetres() {
        let pts = SetSpec::lidar(20_000, 6).make();
        let distinct = crate::validate::distinct_sorted(&pts).len();
        let dups = pts.len() - distinct;
        // About 5% extra copies; a few are lost when the shuffled set is cut to size.
        assert!(dups > 700 && dups < 1100, "{dups} duplicates");
        for p in &pts {
            for (v, o) in [(p[0], 85_000.0), (p[1], 447_000.0)] {
                let mm = (v - o) * 1000.0;
                assert!((mm - mm.round()).abs() < 1e-3, "{v} not on a millimetre");
            }
        }
    }

    #[test]
    fn fingerprint_ignores_order_and_rotation_but_not_orientation() {
        let pts = tingrow_gen::uniform(2000, 5);
        let tri = tingrow::triangulate(&pts).unwrap();
        let f = fingerprint(&tri.triangles);
        let mut shuffled: Vec<[u32; 3]> = tri.triangle_iter().collect();
        shuffled.reverse();
        for t in shuffled.iter_mut().step_by(3) {
            t.rotate_left(1);
        }
        let flat: Vec<u32> = shuffled.iter().flatten().copied().collect();
        assert_eq!(fingerprint(&flat), f);
        let mut flipped = flat.clone();
        flipped.swap(0, 1);
        assert_ne!(fingerprint(&flipped), f);
        assert_ne!(fingerprint(&flat[3..]), f);
    }

    #[test]
    fn two_threads_give_the_same_fingerprint_as_one() {
        let pts = SetSpec::lidar(30_000, 3).make();
        let (one, t1) = run_once(
            &pts,
            Mode {
                threads: 1,
                tiles_per_thread: 4,
            },
        )
        .unwrap();
        let (two, t2) = run_once(
            &pts,
            Mode {
                threads: 2,
                tiles_per_thread: 8,
            },
        )
        .unwrap();
        assert!(tingrow::check_flat(&pts, &t1.triangles).is_valid());
        assert_eq!(fingerprint(&t1.triangles), fingerprint(&t2.triangles));
        assert!(one.stats.parallel.is_none());
        let p = two.stats.parallel.expect("two threads report their split");
        assert_eq!(
            p.tile_triangles + p.final_pass_triangles,
            t2.num_triangles()
        );
        assert!(two.serial() > 0.0 && two.total() >= two.build);
    }

    #[test]
    fn validator_estimate_covers_its_arrays() {
        // The validator's own arrays: a rescaled copy of the points, four u32 tables over them
        // and one `[u32; 3]` per half-edge for the edge sort.
        let (n, t) = (100_000_000usize, 200_000_000usize);
        let arrays = n * (std::mem::size_of::<[f64; 2]>() + 4 * std::mem::size_of::<u32>())
            + 3 * t * std::mem::size_of::<[u32; 3]>();
        let b = validator_bytes(n, t) as usize;
        assert!(b >= arrays && b < arrays + arrays / 10, "{b} vs {arrays}");
    }
}
