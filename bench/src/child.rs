//! The engine process for the Rust engines (tingrow, spade, delaunator).
//!
//! Protocol on stdin/stdout (the CGAL adapter speaks the same): load the point file into the
//! engine's own point type, print `ready`; on `go` run the one timed call and print
//! `done <seconds> [key=value ...]`, keeping the result alive so the parent can read the peak
//! memory; then on `dump <path>` write the mesh file and print `dumped`, or on `exit` quit.
//! Nothing but the triangulation call is inside the timed region.

use std::io::{BufRead, Write};
use std::path::Path;
use std::time::Instant;

use tingrow::{Algorithm, Triangulation};

use crate::points::{read_points, write_mesh};

fn expect_line(input: &mut impl BufRead) -> String {
    let mut line = String::new();
    // EOF (parent gone) reads as "exit".
    if input.read_line(&mut line).unwrap_or(0) == 0 {
        return "exit".into();
    }
    line.trim().to_string()
}

fn say(msg: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{msg}");
    let _ = out.flush();
}

/// Waits for `go`; returns false if told to exit instead.
fn wait_go(stdin: &mut impl BufRead) -> bool {
    say("ready");
    expect_line(stdin) == "go"
}

/// After `done`: waits for `dump <path>` (calls `dump`) or `exit`.
fn finish(stdin: &mut impl BufRead, dump: impl FnOnce(&Path) -> std::io::Result<()>) {
    let cmd = expect_line(stdin);
    if let Some(path) = cmd.strip_prefix("dump ") {
        match dump(Path::new(path)) {
            Ok(()) => say("dumped"),
            Err(e) => say(&format!("error cannot write {path}: {e}")),
        }
        let _ = expect_line(stdin);
    }
}

/// Runs one engine on one point file, speaking the protocol. Returns the process exit code.
pub fn run(engine: &str, points: &Path) -> i32 {
    let mut stdin = std::io::stdin().lock();
    let result = match engine {
        "tingrow" => run_tingrow(points, &mut stdin),
        "spade" => run_spade(points, &mut stdin),
        "delaunator" => run_delaunator(points, &mut stdin),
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

fn run_tingrow(path: &Path, stdin: &mut impl BufRead) -> Result<(), String> {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let n = read_points(path, |x, y| pts.push([x, y]))?;
    pts.shrink_to_fit();
    if !wait_go(stdin) {
        return Ok(());
    }
    // The production engine, as tested: growth, default duplicate policy, one thread.
    let builder = Triangulation::builder()
        .algorithm(Algorithm::Growth)
        .threads(1);
    let t = Instant::now();
    let tri = builder.build(&pts);
    let secs = t.elapsed().as_secs_f64();
    let tri = tri.map_err(|e| format!("tingrow {}: {e}", e.kind()))?;
    let s = &tri.stats;
    let per_tri = |v: u64| v as f64 / s.triangles.max(1) as f64;
    say(&format!(
        "done {secs:.9} index={:.6} hull={:.6} growth={:.6} output={:.6} cells_per_tri={:.3} bounded_per_tri={:.3} evals_per_tri={:.3} \
         exact_share={:.6} pending_peak={} engine_bytes_per_pt={:.1} vertices={} triangles={}",
        s.seconds.index,
        s.seconds.hull,
        s.seconds.growth,
        s.seconds.output,
        per_tri(s.cells_visited),
        per_tri(s.cells_bounded),
        per_tri(s.points_evaluated),
        s.exact_share(),
        s.pending_peak,
        s.engine_bytes as f64 / n.max(1) as f64,
        s.vertices,
        s.triangles,
    ));
    finish(stdin, |out| write_mesh(out, None, tri.triangle_iter()));
    Ok(())
}

fn run_spade(path: &Path, stdin: &mut impl BufRead) -> Result<(), String> {
    use spade::{DelaunayTriangulation, Point2, Triangulation as _};
    let mut pts: Vec<Point2<f64>> = Vec::new();
    read_points(path, |x, y| pts.push(Point2::new(x, y)))?;
    pts.shrink_to_fit();
    if !wait_go(stdin) {
        return Ok(());
    }
    let t = Instant::now();
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load(pts);
    let secs = t.elapsed().as_secs_f64();
    let dt = dt.map_err(|e| format!("spade: {e:?}"))?;
    say(&format!(
        "done {secs:.9} vertices={} triangles={}",
        dt.num_vertices(),
        dt.num_inner_faces()
    ));
    finish(stdin, |out| {
        // spade's bulk load renumbers the vertices: dump its own vertex table.
        let verts: Vec<[f64; 2]> = dt
            .vertices()
            .map(|v| [v.position().x, v.position().y])
            .collect();
        let tris = dt
            .inner_faces()
            .map(|f| f.vertices().map(|v| v.fix().index() as u32));
        write_mesh(out, Some(&verts), tris.collect::<Vec<_>>().into_iter())
    });
    Ok(())
}

fn run_delaunator(path: &Path, stdin: &mut impl BufRead) -> Result<(), String> {
    use delaunator::Point;
    let mut pts: Vec<Point> = Vec::new();
    read_points(path, |x, y| pts.push(Point { x, y }))?;
    pts.shrink_to_fit();
    if !wait_go(stdin) {
        return Ok(());
    }
    let t = Instant::now();
    let dt = delaunator::triangulate(&pts);
    let secs = t.elapsed().as_secs_f64();
    say(&format!(
        "done {secs:.9} triangles={} hull={}",
        dt.len(),
        dt.hull.len()
    ));
    finish(stdin, |out| {
        let tri = |t: usize| {
            [
                dt.triangles[3 * t] as u32,
                dt.triangles[3 * t + 1] as u32,
                dt.triangles[3 * t + 2] as u32,
            ]
        };
        // delaunator's documented orientation is for y-down screen coordinates; take the
        // orientation of its first non-degenerate triangle as its convention and apply it to
        // all (a mesh of mixed orientation still fails the check).
        let xy = |i: u32| [pts[i as usize].x, pts[i as usize].y];
        let flip = (0..dt.len())
            .map(|t| {
                let [a, b, c] = tri(t);
                tingrow::predicates::orient2d(xy(a), xy(b), xy(c))
            })
            .find(|o| *o != 0.0)
            .is_some_and(|o| o < 0.0);
        let tris = (0..dt.len()).map(|t| {
            let [a, b, c] = tri(t);
            if flip {
                [a, c, b]
            } else {
                [a, b, c]
            }
        });
        write_mesh(out, None, tris)
    });
    Ok(())
}
