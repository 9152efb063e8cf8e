//! `tingrow-bench cdt` (issue 12, `make bench-cdt`): constrained Delaunay triangulations of a
//! LiDAR-like tile with a street grid and closed rings as constraints; tingrow against CGAL's
//! `Constrained_Delaunay_triangulation_2`, spade's `ConstrainedDelaunayTriangulation` and
//! Triangle (`pc`), each measured in a fresh child process (see [`crate::measure`]: wall and
//! CPU time of the one call, peak memory from outside as `VmHWM` beyond the loaded input),
//! engines interleaved, medians over the repetitions; every engine's output is validated once
//! per input with `tingrow::check_constrained`.
//!
//! The input: `tingrow_gen::lidar_tile(n, 1)` plus every vertex of the lines (a vertex at the
//! same location as a tile point is that point): 50 + 50 street lines across the tile, 20 m
//! apart, a vertex every metre (100,000 segments, shared vertices at the crossings), and in
//! each of the 49 × 49 blocks between them one closed 12 m × 12 m ring 4 m inside the streets,
//! a vertex every metre (48 segments each, 115,248 in all). No two segments cross. The point
//! set is the same for every constraint count, so the counts measure the constraints alone:
//! `k` constraints are the first `k/2` street segments (lines in the order h0, v0, h1, v1, …)
//! and the first `k/2` ring segments (blocks row by row).

use std::collections::HashMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::measure::{self, Sample};
use crate::table::{self, median, Table};

/// Markers of the section in BENCHMARKS.md.
const START: &str = "<!-- bench-cdt:start -->";
const END: &str = "<!-- bench-cdt:end -->";

#[derive(clap::Args)]
pub struct CdtArgs {
    /// Tile points before the line vertices are added.
    #[arg(long, default_value_t = 1_000_000)]
    n: usize,
    /// Constraint counts (segments), comma-separated; at most 200,000.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,25000,50000,100000,200000"
    )]
    counts: Vec<usize>,
    /// The count whose run is the headline comparison.
    #[arg(long, default_value_t = 100_000)]
    headline: usize,
    /// Repetitions per engine and count (median reported).
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// The CGAL CDT adapter (built by bench/cdt.sh); without it CGAL is left out.
    #[arg(long)]
    cgal: Option<PathBuf>,
    /// A Python with numpy and `triangle` for the Triangle engine; without it Triangle is left out.
    #[arg(long)]
    python: Option<PathBuf>,
    /// Markdown file to write the section into (BENCHMARKS.md).
    #[arg(long)]
    write: Option<PathBuf>,
    /// Folder for the point, segment and mesh files.
    #[arg(long, default_value = "target/bench-work")]
    work: PathBuf,
    /// Per-measurement time limit in seconds.
    #[arg(long, default_value_t = 600)]
    timeout: u64,
    /// Only these engines, comma-separated: tingrow,cgal,spade,triangle.
    #[arg(long, value_delimiter = ',')]
    engines: Option<Vec<String>>,
}

/// The benchmark's input: points, then the street and ring segments (all segments at once).
pub struct CdtInput {
    pub points: Vec<[f64; 2]>,
    pub streets: Vec<[u32; 2]>,
    pub rings: Vec<[u32; 2]>,
}

impl CdtInput {
    /// The first `k/2` street and `k - k/2` ring segments.
    pub fn constraints(&self, k: usize) -> Vec<[u32; 2]> {
        let s = (k / 2).min(self.streets.len());
        let r = (k - s).min(self.rings.len());
        self.streets[..s]
            .iter()
            .chain(&self.rings[..r])
            .copied()
            .collect()
    }
}

/// Builds the input described in the module documentation.
pub fn make_input(n: usize) -> CdtInput {
    let mut points = tingrow_gen::lidar_tile(n, 1);
    let (ox, oy) = (85_000.0, 447_000.0);
    let mut at: HashMap<(u64, u64), u32> = HashMap::with_capacity(points.len() + 250_000);
    for (i, p) in points.iter().enumerate() {
        at.entry((p[0].to_bits(), p[1].to_bits()))
            .or_insert(i as u32);
    }
    let mut vertex = |x: f64, y: f64, points: &mut Vec<[f64; 2]>| -> u32 {
        let p = [ox + x, oy + y];
        *at.entry((p[0].to_bits(), p[1].to_bits()))
            .or_insert_with(|| {
                points.push(p);
                (points.len() - 1) as u32
            })
    };
    let mut streets = Vec::new();
    for j in 0..50 {
        let c = 10.0 + 20.0 * j as f64;
        for horizontal in [true, false] {
            let mut prev = None;
            for i in 0..=1000 {
                let (x, y) = if horizontal {
                    (i as f64, c)
                } else {
                    (c, i as f64)
                };
                let v = vertex(x, y, &mut points);
                if let Some(u) = prev {
                    streets.push([u, v]);
                }
                prev = Some(v);
            }
        }
    }
    let mut rings = Vec::new();
    for by in 0..49 {
        for bx in 0..49 {
            let (x0, y0) = (14.0 + 20.0 * bx as f64, 14.0 + 20.0 * by as f64);
            // The ring's 48 unit steps, counter-clockwise from its lower-left corner.
            let mut ring = Vec::with_capacity(48);
            for i in 0..12 {
                ring.push((x0 + i as f64, y0));
            }
            for i in 0..12 {
                ring.push((x0 + 12.0, y0 + i as f64));
            }
            for i in 0..12 {
                ring.push((x0 + 12.0 - i as f64, y0 + 12.0));
            }
            for i in 0..12 {
                ring.push((x0, y0 + 12.0 - i as f64));
            }
            let ids: Vec<u32> = ring
                .iter()
                .map(|&(x, y)| vertex(x, y, &mut points))
                .collect();
            for i in 0..ids.len() {
                rings.push([ids[i], ids[(i + 1) % ids.len()]]);
            }
        }
    }
    CdtInput {
        points,
        streets,
        rings,
    }
}

fn write_segments(path: &Path, segs: &[[u32; 2]]) -> std::io::Result<()> {
    let mut bytes = Vec::with_capacity(8 + 8 * segs.len());
    bytes.extend_from_slice(&(segs.len() as u64).to_le_bytes());
    for s in segs {
        bytes.extend_from_slice(&s[0].to_le_bytes());
        bytes.extend_from_slice(&s[1].to_le_bytes());
    }
    std::fs::write(path, bytes)
}

fn read_segments(path: &Path) -> Result<Vec<[u32; 2]>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let k = bytes
        .get(..8)
        .map(|b| u64::from_le_bytes(b.try_into().unwrap()) as usize)
        .ok_or_else(|| format!("{}: not a segment file", path.display()))?;
    if bytes.len() != 8 + 8 * k {
        return Err(format!(
            "{}: {} bytes for {k} segments",
            path.display(),
            bytes.len()
        ));
    }
    let u = |b: &[u8]| u32::from_le_bytes(b.try_into().unwrap());
    Ok(bytes[8..]
        .chunks_exact(8)
        .map(|c| [u(&c[..4]), u(&c[4..])])
        .collect())
}

/// Engine process for the Rust CDT engines (`tingrow-bench cdt-child ENGINE POINTS SEGMENTS`),
/// speaking the protocol of [`crate::child`]. Returns the exit code.
pub fn child(engine: &str, points: &Path, segments: &Path) -> i32 {
    let mut stdin = std::io::stdin().lock();
    let result = match engine {
        "tingrow" => child_tingrow(points, segments, &mut stdin),
        "spade" => child_spade(points, segments, &mut stdin),
        other => Err(format!("unknown engine {other}")),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            say(&format!("error {e}"));
            1
        }
    }
}

fn say(msg: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{msg}");
    let _ = out.flush();
}

fn line(input: &mut impl BufRead) -> String {
    let mut l = String::new();
    if input.read_line(&mut l).unwrap_or(0) == 0 {
        return "exit".into();
    }
    l.trim().to_string()
}

fn finish(stdin: &mut impl BufRead, dump: impl FnOnce(&Path) -> std::io::Result<()>) {
    let cmd = line(stdin);
    if let Some(path) = cmd.strip_prefix("dump ") {
        match dump(Path::new(path)) {
            Ok(()) => say("dumped"),
            Err(e) => say(&format!("error cannot write {path}: {e}")),
        }
        let _ = line(stdin);
    }
}

fn child_tingrow(points: &Path, segments: &Path, stdin: &mut impl BufRead) -> Result<(), String> {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    crate::points::read_points(points, |x, y| pts.push([x, y]))?;
    pts.shrink_to_fit();
    let segs = read_segments(segments)?;
    say("ready");
    if line(stdin) != "go" {
        return Ok(());
    }
    // The production engine with constraints: growth, one thread, default settings.
    let builder = tingrow::Triangulation::builder()
        .algorithm(tingrow::Algorithm::Growth)
        .threads(1)
        .constraints(&segs);
    let t = Instant::now();
    let tri = builder.build(&pts);
    let secs = t.elapsed().as_secs_f64();
    let tri = tri.map_err(|e| format!("tingrow {}: {e}", e.kind()))?;
    say(&format!(
        "done {secs:.9} vertices={} triangles={}",
        tri.stats.vertices,
        tri.num_triangles()
    ));
    finish(stdin, |out| {
        crate::points::write_mesh(out, None, tri.triangle_iter())
    });
    Ok(())
}

fn child_spade(points: &Path, segments: &Path, stdin: &mut impl BufRead) -> Result<(), String> {
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};
    let mut pts: Vec<Point2<f64>> = Vec::new();
    crate::points::read_points(points, |x, y| pts.push(Point2::new(x, y)))?;
    pts.shrink_to_fit();
    let edges: Vec<[usize; 2]> = read_segments(segments)?
        .iter()
        .map(|s| [s[0] as usize, s[1] as usize])
        .collect();
    say("ready");
    if line(stdin) != "go" {
        return Ok(());
    }
    let t = Instant::now();
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(pts, edges);
    let secs = t.elapsed().as_secs_f64();
    let cdt = cdt.map_err(|e| format!("spade: {e:?}"))?;
    say(&format!(
        "done {secs:.9} vertices={} triangles={}",
        cdt.num_vertices(),
        cdt.num_inner_faces()
    ));
    finish(stdin, |out| {
        let verts: Vec<[f64; 2]> = cdt
            .vertices()
            .map(|v| [v.position().x, v.position().y])
            .collect();
        let tris: Vec<[u32; 3]> = cdt
            .inner_faces()
            .map(|f| f.vertices().map(|v| v.fix().index() as u32))
            .collect();
        crate::points::write_mesh(out, Some(&verts), tris.into_iter())
    });
    Ok(())
}

/// Validates a dumped mesh with `tingrow::check_constrained` against the input points and
/// constraints: a mesh with its own vertex table is mapped back to the input by location (the
/// first input point at each location). Returns a one-line verdict.
fn judge(
    pts: &[[f64; 2]],
    at: &HashMap<(u64, u64), u32>,
    segs: &[[u32; 2]],
    pieces: &std::collections::HashSet<(u32, u32)>,
    mesh: &crate::points::Mesh,
) -> (bool, String) {
    let key = |p: [f64; 2]| {
        let norm = |v: f64| if v == 0.0 { 0.0f64 } else { v };
        (norm(p[0]).to_bits(), norm(p[1]).to_bits())
    };
    let tris: Vec<[u32; 3]> = match &mesh.vertices {
        None => mesh.triangles.clone(),
        Some(verts) => {
            let mut foreign = 0usize;
            let map: Vec<u32> = verts
                .iter()
                .map(|&p| {
                    at.get(&key(p)).copied().unwrap_or_else(|| {
                        foreign += 1;
                        u32::MAX
                    })
                })
                .collect();
            if foreign > 0 {
                return (
                    false,
                    format!("**invalid**: {foreign} output vertices are not input points"),
                );
            }
            mesh.triangles
                .iter()
                .map(|t| t.map(|v| map.get(v as usize).copied().unwrap_or(u32::MAX)))
                .collect()
        }
    };
    let report = tingrow::check_constrained(pts, &tris, segs);
    if report.is_valid() {
        return (true, "valid".into());
    }
    let only_delaunay = report
        .problems
        .iter()
        .all(|p| matches!(p, tingrow::Problem::NotDelaunay { .. }));
    if only_delaunay {
        // Tie-breaks: an edge that fails only under tingrow's perturbation (its four points
        // exactly cocircular, `incircle = 0`) is locally Delaunay without it. Count the edges
        // that fail without any perturbation (opposite vertex strictly inside), excluding the
        // constraint pieces (the constrained edges of tingrow's own valid CDT).
        let (strict, ties) = unperturbed_violations(pts, &tris, pieces);
        if strict == 0 {
            return (
                true,
                format!(
                    "valid up to ties: a CDT; {} edges fail only under tingrow's perturbation \
                     ({ties} interior edges have four exactly cocircular points)",
                    report.problem_count
                ),
            );
        }
        return (
            false,
            format!("**invalid**: {strict} edges not locally Delaunay even without perturbation"),
        );
    }
    let mut kinds: std::collections::BTreeMap<String, usize> = Default::default();
    for p in &report.problems {
        let name: String = format!("{p:?}")
            .chars()
            .take_while(|c| c.is_alphanumeric())
            .collect();
        *kinds.entry(name).or_default() += 1;
    }
    let listed: Vec<String> = kinds.iter().map(|(k, v)| format!("{k} ×{v}")).collect();
    (
        false,
        format!(
            "**invalid**: {} problems (first listed: {})",
            report.problem_count,
            listed.join(", ")
        ),
    )
}

/// Interior non-constraint edges whose opposite vertex lies strictly inside (unperturbed
/// exact incircle) the other triangle's circle, and those exactly on it.
fn unperturbed_violations(
    pts: &[[f64; 2]],
    tris: &[[u32; 3]],
    pieces: &std::collections::HashSet<(u32, u32)>,
) -> (usize, usize) {
    let mut opposite: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * tris.len());
    for t in tris {
        for k in 0..3 {
            opposite.insert((t[k], t[(k + 1) % 3]), t[(k + 2) % 3]);
        }
    }
    let (mut strict, mut ties) = (0, 0);
    let p = |v: u32| pts[v as usize];
    for t in tris {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            if a > b || pieces.contains(&(a.min(b), a.max(b))) {
                continue;
            }
            if let Some(&d) = opposite.get(&(b, a)) {
                let s = tingrow::predicates::incircle(p(a), p(b), p(c), p(d));
                if s > 0.0 {
                    strict += 1;
                } else if s == 0.0 {
                    ties += 1;
                }
            }
        }
    }
    (strict, ties)
}

fn version_of(cmd: &mut Command) -> String {
    cmd.arg("--version")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "?".into())
}

/// Runs the benchmark; writes its section when asked.
pub fn run(args: CdtArgs, root: &Path) -> Result<(), String> {
    let started = Instant::now();
    let work = if args.work.is_absolute() {
        args.work.clone()
    } else {
        root.join(&args.work)
    };
    std::fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let me = std::env::current_exe().map_err(|e| format!("cannot find own binary: {e}"))?;
    let env = crate::report::Environment::collect(root, None)?;
    let child_py = root.join("bench/triangle_cdt_child.py");

    let mut engines: Vec<(&'static str, String)> = vec![("tingrow", "tingrow".into())];
    if let Some(c) = &args.cgal {
        let v = version_of(&mut Command::new(c));
        let (ver, _) = v.split_once('|').unwrap_or((&v, ""));
        engines.push(("cgal", format!("{ver} CDT_2 (Epick)")));
    }
    engines.push(("spade", format!("spade {} CDT", env.spade_version)));
    if let Some(py) = &args.python {
        let v = version_of(Command::new(py).arg(&child_py));
        engines.push((
            "triangle",
            format!("{} pc", v.split(" (").next().unwrap_or(&v)),
        ));
    }
    if let Some(keep) = &args.engines {
        engines.retain(|(k, _)| keep.iter().any(|x| x == k));
    }
    let input = make_input(args.n);
    let pts = &input.points;
    eprintln!(
        "cdt: {} points ({} tile points + line vertices), {} street and {} ring segments",
        pts.len(),
        args.n,
        input.streets.len(),
        input.rings.len()
    );
    let pts_file = work.join("cdt-input.pts");
    crate::points::write_points(&pts_file, pts)
        .map_err(|e| format!("cannot write {}: {e}", pts_file.display()))?;
    let mut at: HashMap<(u64, u64), u32> = HashMap::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let norm = |v: f64| if v == 0.0 { 0.0f64 } else { v };
        at.entry((norm(p[0]).to_bits(), norm(p[1]).to_bits()))
            .or_insert(i as u32);
    }
    let timeout = Duration::from_secs(args.timeout);
    let mut counts = args.counts.clone();
    if !counts.contains(&args.headline) {
        counts.push(args.headline);
    }
    counts.sort_unstable();
    counts.dedup();
    // samples[count index][engine index]
    let mut samples: Vec<Vec<Vec<Sample>>> = vec![vec![Vec::new(); engines.len()]; counts.len()];
    let mut verdicts: Vec<Vec<String>> = vec![vec![String::new(); engines.len()]; counts.len()];
    let mut errors: Vec<Vec<Option<String>>> = vec![vec![None; engines.len()]; counts.len()];
    let load_start = table::load_average();
    for (ci, &k) in counts.iter().enumerate() {
        let segs = input.constraints(k);
        // The constraint pieces: the constrained edges of tingrow's CDT (valid, checked below).
        let pieces: std::collections::HashSet<(u32, u32)> = {
            let cdt = tingrow::Triangulation::builder()
                .constraints(&segs)
                .build(pts)
                .map_err(|e| format!("tingrow: {e}"))?;
            (0..cdt.triangles.len())
                .filter(|&e| cdt.constrained.get(e).copied().unwrap_or(false))
                .map(|e| {
                    let (a, b) = (cdt.triangles[e], cdt.triangles[e - e % 3 + (e % 3 + 1) % 3]);
                    (a.min(b), a.max(b))
                })
                .collect()
        };
        let seg_file = work.join(format!("cdt-{k}.seg"));
        write_segments(&seg_file, &segs)
            .map_err(|e| format!("cannot write {}: {e}", seg_file.display()))?;
        for rep in 0..args.reps.max(1) {
            for j in 0..engines.len() {
                let e = (j + rep) % engines.len();
                let key = engines[e].0;
                if errors[ci][e].is_some() {
                    continue;
                }
                let mut cmd = match key {
                    "cgal" => Command::new(args.cgal.as_ref().expect("cgal only with an adapter")),
                    "triangle" => {
                        let mut c =
                            Command::new(args.python.as_ref().expect("triangle only with python"));
                        c.arg(&child_py);
                        c
                    }
                    _ => {
                        let mut c = Command::new(&me);
                        c.arg("cdt-child").arg(key);
                        c
                    }
                };
                cmd.arg(&pts_file).arg(&seg_file);
                let dump = (rep == 0).then(|| work.join(format!("cdt-mesh-{key}.bin")));
                match measure::measure(cmd, timeout, dump.as_deref()) {
                    Ok(s) => {
                        eprintln!(
                            "[{k} segments] rep {}/{} {:<9} {:>7.3} s (cpu {:>6.2} s) {:>6.1} B/pt",
                            rep + 1,
                            args.reps,
                            key,
                            s.seconds,
                            s.cpu_seconds,
                            s.peak_bytes as f64 / pts.len() as f64
                        );
                        samples[ci][e].push(s);
                    }
                    Err(err) => {
                        eprintln!("[{k} segments] {key}: FAILED: {err}");
                        errors[ci][e] = Some(err);
                    }
                }
                if let Some(path) = dump {
                    if errors[ci][e].is_none() {
                        let t = Instant::now();
                        let (_, v) = crate::points::read_mesh(&path)
                            .map(|m| judge(pts, &at, &segs, &pieces, &m))
                            .unwrap_or_else(|e| (false, format!("**unreadable output**: {e}")));
                        eprintln!(
                            "      check {key}: {v} ({:.1} s)",
                            t.elapsed().as_secs_f64()
                        );
                        verdicts[ci][e] = v;
                    }
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        let _ = std::fs::remove_file(&seg_file);
    }
    let _ = std::fs::remove_file(&pts_file);
    let load_end = table::load_average();

    // The report.
    let n = pts.len() as f64;
    let med = |ci: usize, e: usize, f: fn(&Sample) -> f64| -> f64 {
        median(samples[ci][e].iter().map(f).collect())
    };
    let wall = |s: &Sample| s.seconds;
    let cpu = |s: &Sample| s.cpu_seconds;
    let bytes = |s: &Sample| s.peak_bytes as f64;
    let hi = counts.iter().position(|&c| c == args.headline).unwrap();
    let mut out = String::new();
    out.push_str(&format!(
        "{START}\n## Breaklines: constrained Delaunay (issue 12, `make bench-cdt`)\n\n"
    ));
    out.push_str(&format!(
        "Command: `{}`. Machine: {}, {}, {}; {}; {}. tingrow {}{}. Run {}, {:.0} s in all; \
         load average (1, 5, 15 min) {} at the start and {} at the end: the machine is shared \
         (2 cores, other builds running), so absolute times are inflated — compare the ratios \
         and the CPU times.\n\n",
        env.command,
        env.cpu,
        env.cpus,
        env.memory,
        env.os,
        env.rustc,
        &env.tingrow_commit[..env.tingrow_commit.len().min(12)],
        env.tingrow_dirty,
        env.date,
        started.elapsed().as_secs_f64(),
        load_start,
        load_end,
    ));
    out.push_str(&format!(
        "Input: `tingrow_gen::lidar_tile({}, 1)` (a 1 km LiDAR-like tile, millimetre-quantised) \
         plus the vertices of a street grid (50 + 50 lines 20 m apart, a vertex every metre: {} \
         segments) and of one closed 12 m × 12 m ring per block ({} segments): {} points. No \
         two segments cross. `k` constraints are the first k/2 street and k/2 ring segments; the \
         point set is the same for every k (see `bench/src/cdt.rs`). One thread each; every \
         engine's call in a fresh process, the engines interleaved (the order rotates each \
         repetition), {} repetitions, medians; peak memory is `VmHWM` beyond the loaded input, \
         read from outside, output included.\n\n",
        args.n,
        input.streets.len(),
        input.rings.len(),
        pts.len(),
        args.reps,
    ));
    out.push_str("Engines: ");
    out.push_str(
        &engines
            .iter()
            .map(|(k, l)| format!("`{k}` = {l}"))
            .collect::<Vec<_>>()
            .join("; "),
    );
    out.push_str(". CGAL: `insert_constraints(points, indices)` with `Exact_predicates_inexact_constructions_kernel` (adapter `bench/cgal/cgal_cdt_adapter.cpp`, CMake Release); spade: `bulk_load_cdt`; Triangle: `triangle.triangulate(…, \"pcQ\")`, the call alone timed (adapter `bench/triangle_cdt_child.py`); tingrow: `Triangulation::builder().threads(1).constraints(..).build`.\n\n");

    out.push_str(&format!("### {} segments: medians\n\n", args.headline));
    let mut t = Table::new([
        "engine",
        "wall (s)",
        "CPU (s)",
        "ns/pt (wall)",
        "peak B/pt",
        "wall ÷ tingrow",
        "tingrow ÷ engine",
        "validity (`check_constrained`)",
    ])
    .left(&[0, 7]);
    let tg = med(hi, 0, wall);
    for (e, (key, label)) in engines.iter().enumerate() {
        if let Some(err) = &errors[hi][e] {
            t.row([
                label.clone(),
                "failed".into(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                err.clone(),
            ]);
            continue;
        }
        let w = med(hi, e, wall);
        t.row([
            if *key == "tingrow" {
                format!("**{label}**")
            } else {
                label.clone()
            },
            format!("{w:.3}"),
            format!("{:.3}", med(hi, e, cpu)),
            format!("{:.0}", w * 1e9 / n),
            format!("{:.1}", med(hi, e, bytes) / n),
            format!("{:.2}", w / tg),
            format!("{:.2}", tg / w),
            verdicts[hi][e].clone(),
        ]);
    }
    out.push_str(&t.render());
    out.push_str("\n### Cost of the constraints: wall seconds (median) by segment count, and the increment over k = 0\n\n");
    let mut head = vec!["segments".to_string()];
    for (_, l) in &engines {
        head.push(format!("{l} (s)"));
        head.push("+ over 0 (µs/segment)".to_string());
    }
    let mut t = Table::new(head).all_right();
    let zero = counts.iter().position(|&c| c == 0);
    for (ci, &k) in counts.iter().enumerate() {
        let mut row = vec![format!("{k}")];
        for e in 0..engines.len() {
            if errors[ci][e].is_some() || samples[ci][e].is_empty() {
                row.push("failed".into());
                row.push(String::new());
                continue;
            }
            let w = med(ci, e, wall);
            row.push(format!("{w:.3}"));
            row.push(match zero {
                Some(z) if k > 0 && !samples[z][e].is_empty() => {
                    format!("{:.2}", (w - med(z, e, wall)) * 1e6 / k as f64)
                }
                _ => String::new(),
            });
        }
        t.row(row);
    }
    out.push_str(&t.render());
    out.push_str("\n### CPU seconds (median) by segment count\n\n");
    let mut head = vec!["segments".to_string()];
    head.extend(engines.iter().map(|(_, l)| l.clone()));
    let mut t = Table::new(head).all_right();
    for (ci, &k) in counts.iter().enumerate() {
        let mut row = vec![format!("{k}")];
        for (e, runs) in samples[ci].iter().enumerate() {
            row.push(if runs.is_empty() {
                "failed".into()
            } else {
                format!("{:.3}", med(ci, e, cpu))
            });
        }
        t.row(row);
    }
    out.push_str(&t.render());
    out.push_str("\n### Raw wall seconds per repetition, and validity, by segment count\n\n");
    let mut t = Table::new([
        "segments",
        "engine",
        "wall seconds (in run order)",
        "peak B/pt (median)",
        "validity",
    ])
    .left(&[1, 2, 4]);
    for (ci, &k) in counts.iter().enumerate() {
        for (e, (_, l)) in engines.iter().enumerate() {
            let runs: Vec<String> = samples[ci][e]
                .iter()
                .map(|s| format!("{:.3}", s.seconds))
                .collect();
            t.row([
                format!("{k}"),
                l.clone(),
                runs.join(", "),
                if samples[ci][e].is_empty() {
                    String::new()
                } else {
                    format!("{:.1}", med(ci, e, bytes) / n)
                },
                errors[ci][e]
                    .clone()
                    .unwrap_or_else(|| verdicts[ci][e].clone()),
            ]);
        }
    }
    out.push_str(&t.render());
    out.push_str(&format!("\n{END}\n"));
    println!("{out}");
    if let Some(path) = &args.write {
        crate::report::write_marked(path, &out, START, END)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!("cdt: wrote the section into {}", path.display());
    }
    Ok(())
}
