//! Time and search counters of the production engine on every named family
//! (`tingrow_gen::shapes::FAMILIES`), one thread, each result validated exactly:
//! `cargo run --release --example shapes -- N [family,...] [reps]`.
//!
//! Examples are built with the test suite's `self-check` feature, so every `build` here also
//! validates its result exactly before returning: the times include that validation. The
//! counters (and the engine's bytes a point, `engine_bytes`) are the engine's own. For the
//! engine's time use `bash bench/run.sh --shapes N`; for instructions, callgrind on the CLI
//! (`tingrow triangulate F --threads 1`) with `--toggle-collect='tingrow::pipeline::*'`.
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let only: Option<Vec<String>> = args
        .next()
        .filter(|s| s != "all")
        .map(|s| s.split(',').map(str::to_owned).collect());
    let reps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    for &(name, generate, _) in tingrow_gen::shapes::FAMILIES {
        if only.as_ref().is_some_and(|o| !o.iter().any(|x| x == name)) {
            continue;
        }
        let pts = generate(n, 1);
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..reps {
            let t = Instant::now();
            let tri = tingrow::Triangulation::builder()
                .threads(1)
                .build(&pts)
                .expect("triangulation");
            times.push(t.elapsed().as_secs_f64());
            last = Some(tri);
        }
        times.sort_by(f64::total_cmp);
        let tri = last.expect("one run");
        // TINGROW_SHAPES_NO_CHECK=1 skips the validator (to count the engine's instructions alone).
        let valid = std::env::var_os("TINGROW_SHAPES_NO_CHECK").is_some()
            || tingrow::check_flat(&pts, &tri.triangles).is_valid();
        let s = &tri.stats;
        let per_tri = |v: u64| v as f64 / s.triangles.max(1) as f64;
        println!(
            "{name:>17} n={:>8}: {:>9.0} ns/pt  evals/tri {:>7.2}  cells/tri {:>7.2}  bounded/tri {:>7.2}  rounds/search {:>5.2}  exact {:>6.2}%  engine {:>5.1} B/pt  valid {valid}",
            pts.len(),
            times[times.len() / 2] * 1e9 / pts.len() as f64,
            per_tri(s.points_evaluated),
            per_tri(s.cells_visited),
            per_tri(s.cells_bounded),
            s.search_rounds as f64 / s.searches.max(1) as f64,
            100.0 * s.exact_share(),
            s.engine_bytes as f64 / pts.len() as f64,
        );
    }
}
