//! The `bench-scale` section of `BENCHMARKS.md`: tables, the multi-core model and the verdict
//! on each target of issue 5, all from one [`Record`].
//!
//! The section lies between `<!-- bench-scale:start -->` and `<!-- bench-scale:end -->`.
//! This module only formats and derives (medians, ratios, the model); it never measures.

use std::fmt::Write as _;
use std::time::Duration;

use crate::points::size_label;
use crate::report::Environment;
use crate::scale::{ChildRun, Record, SpeedupConfig, DEFAULT_TILES_PER_THREAD};
use crate::scale_child::{Kind, Mode, Run};
use crate::table::{median, Table};

/// Start marker of this section.
pub const START: &str = "<!-- bench-scale:start -->";
/// End marker of this section.
pub const END: &str = "<!-- bench-scale:end -->";

/// Targets of issue 5.
const SPEEDUP_TARGET: f64 = 1.7;
const SERIAL_TARGET: f64 = 0.15;
const BYTES_TARGET: f64 = 80.0;
const GROWTH_TARGET: f64 = 1.25;

/// Cores the model is asked about.
const MODEL_CORES: [usize; 3] = [2, 16, 64];

fn yes_no(ok: bool) -> &'static str {
    if ok {
        "**met**"
    } else {
        "**not met**"
    }
}

fn med(runs: &[Run], f: impl Fn(&Run) -> f64) -> f64 {
    median(runs.iter().map(f).collect())
}

fn range(runs: &[Run], f: impl Fn(&Run) -> f64) -> (f64, f64) {
    runs.iter()
        .map(f)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

fn tile_s(r: &Run) -> f64 {
    r.stats.parallel.map_or(f64::NAN, |p| p.tile_seconds)
}
fn stitch_s(r: &Run) -> f64 {
    r.stats.parallel.map_or(0.0, |p| p.stitch_seconds)
}
fn final_s(r: &Run) -> f64 {
    r.stats.parallel.map_or(0.0, |p| p.final_pass_seconds)
}
/// Serial parts that do not depend on the split: working copy, index, hull, output.
fn fixed_serial(r: &Run) -> f64 {
    r.copy + r.stats.seconds.index + r.stats.seconds.hull + r.stats.seconds.output
}

/// Derived numbers of one two-thread setting.
struct Split {
    tiles: usize,
    final_share: f64,
    halo: f64,
}

fn split_of(c: &SpeedupConfig) -> Option<Split> {
    let r = c.runs.first()?;
    let p = r.stats.parallel?;
    Some(Split {
        tiles: p.tiles,
        final_share: p.final_pass_triangles as f64 / r.stats.triangles.max(1) as f64,
        halo: p.loaded_points as f64 / r.stats.vertices.max(1) as f64 - 1.0,
    })
}

fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else if x != 0.0 && x.abs() < 0.001 {
        format!("{:.4}%", 100.0 * x)
    } else {
        format!("{:.2}%", 100.0 * x)
    }
}

fn secs(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{x:.3}")
    }
}

/// Model of `p` cores from the two-thread measurement at the tile count `p` cores would use.
struct ModelRow {
    cores: usize,
    tiles: usize,
    fixed: f64,
    stitch: f64,
    final_pass: f64,
    /// Tile work from CPU time.
    work: f64,
    halo: f64,
    final_share: f64,
    time: f64,
    time_wall: f64,
    amdahl: f64,
}

/// CPU seconds of the tile phase: the process's CPU time over the call minus the wall time of
/// the parts that run on one thread.
fn tile_cpu(r: &Run) -> f64 {
    r.cpu - r.serial()
}

/// The whole section, markers included.
pub fn section(env: &Environment, rec: &Record, elapsed: Duration) -> String {
    let mut s = String::new();
    let a = &rec.args;
    let _ = writeln!(s, "{START}");
    if a.quick {
        let _ = writeln!(
            s,
            "## Scale — SMOKE RUN (`--quick`: small sizes, few repetitions; not a measurement)\n"
        );
    } else {
        let _ = writeln!(
            s,
            "## Scale: two cores, and {} points in memory (`make bench-scale`)\n",
            size_label(a.big_n)
        );
    }
    let parts: Vec<String> = rec
        .part_seconds
        .iter()
        .map(|(name, t)| format!("{name} {:.1} min", t / 60.0))
        .collect();
    let _ = writeln!(
        s,
        "Written by `{}` on {}; the measuring run, builds excluded, took {:.1} min ({}). Every number in this \
         section comes from that one run.\n",
        env.command,
        env.date,
        elapsed.as_secs_f64() / 60.0,
        parts.join(", ")
    );
    let _ = writeln!(
        s,
        "- **Machine**: {}, {}, {} memory; {}. Shared with other work: load average {} at the start, {} at the end \
         (1, 5, 15 min).",
        env.cpu, env.cpus, env.memory, env.os, rec.load.0, rec.load.1
    );
    if !rec.waits.is_empty() {
        let w: Vec<String> = rec
            .waits
            .iter()
            .map(|(part, secs, load)| format!("{part} after waiting {secs:.0} s, at load {load}"))
            .collect();
        let _ = writeln!(
            s,
            "  Each part waits (at most {} s) for the 1-minute load average to fall to {}: {}.",
            a.quiet_wait,
            a.quiet_load,
            w.join("; ")
        );
    }
    let _ = writeln!(
        s,
        "- **tingrow** commit `{}`{}, {}, release profile of the workspace.",
        env.tingrow_commit, env.tingrow_dirty, env.rustc
    );
    let _ = writeln!(
        s,
        "- **The call**: `PointSet::new(&points)` (validation and the engine's working copy, timed on its own) then \
         `Triangulation::builder().algorithm(Algorithm::Growth).threads(t).tiles_per_thread(k).build_point_set(set)` \
         (default halo, 6 mean spacings; duplicates merged, first kept). *Time* is both together, timed in the \
         process that makes the call; *CPU* is the process's user + system time over it, all threads \
         (`/proc/self/stat`). Growth with one thread is the fastest single-thread mode of the engine (the paper's \
         algorithms A, B and C search brute force, quadratic in n)."
    );
    s.push('\n');

    verdicts(&mut s, rec);
    if let Some(sp) = &rec.speedup {
        speedup_section(&mut s, rec, sp);
    }
    if !rec.memory.is_empty() {
        memory_section(&mut s, rec);
    }
    if !rec.small.is_empty() || !rec.big.is_empty() || !rec.skipped.is_empty() {
        size_section(&mut s, rec);
    }
    if !rec.failures.is_empty() {
        let _ = writeln!(s, "### Failures\n");
        for f in &rec.failures {
            let _ = writeln!(s, "- {}", f.replace('|', "/"));
        }
        s.push('\n');
    }
    let _ = writeln!(s, "{END}");
    s
}

fn one_thread(sp: &crate::scale::Speedup) -> Option<&SpeedupConfig> {
    sp.configs.iter().find(|c| c.mode.threads == 1)
}

fn config(sp: &crate::scale::Speedup, threads: usize, tpt: usize) -> Option<&SpeedupConfig> {
    sp.configs
        .iter()
        .find(|c| c.mode.threads == threads && c.mode.tiles_per_thread == tpt && !c.runs.is_empty())
}

fn default_two(sp: &crate::scale::Speedup) -> Option<&SpeedupConfig> {
    config(sp, 2, DEFAULT_TILES_PER_THREAD)
}

fn model(sp: &crate::scale::Speedup) -> Vec<ModelRow> {
    let (Some(one), Some(two)) = (one_thread(sp), default_two(sp)) else {
        return Vec::new();
    };
    let t1 = med(&one.runs, Run::total);
    let fixed = med(&two.runs, fixed_serial);
    let s2 = med(&two.runs, Run::serial) / t1;
    let mut rows = Vec::new();
    for p in MODEL_CORES {
        // p cores with the default k tiles per thread use kp tiles: measured as 2 threads with
        // kp/2 tiles per thread.
        let Some(c) = config(sp, 2, DEFAULT_TILES_PER_THREAD * p / 2) else {
            continue;
        };
        let Some(split) = split_of(c) else { continue };
        let stitch = med(&c.runs, stitch_s);
        let final_pass = med(&c.runs, final_s);
        let work = med(&c.runs, tile_cpu);
        let work_wall = 2.0 * med(&c.runs, tile_s);
        let time = fixed + stitch + final_pass + work / p as f64;
        let time_wall = fixed + stitch + final_pass + work_wall / p as f64;
        rows.push(ModelRow {
            cores: p,
            tiles: split.tiles,
            fixed,
            stitch,
            final_pass,
            work,
            halo: split.halo,
            final_share: split.final_share,
            time,
            time_wall,
            amdahl: 1.0 / (s2 + (1.0 - s2) / p as f64),
        });
    }
    rows
}

fn verdicts(s: &mut String, rec: &Record) {
    let _ = writeln!(s, "### Targets of issue 5\n");
    let mut t = Table::new(["target", "measured", ""]).left(&[1, 2]);
    if let Some(sp) = &rec.speedup {
        if let (Some(one), Some(two)) = (one_thread(sp), default_two(sp)) {
            let t1 = med(&one.runs, Run::total);
            let t2 = med(&two.runs, Run::total);
            let c1 = med(&one.runs, |r| r.cpu);
            let c2 = med(&two.runs, |r| r.cpu);
            t.row([
                format!(
                    "two threads ≥ {SPEEDUP_TARGET}× one thread, {} uniform, medians of {} \
                     interleaved runs",
                    size_label(sp.set.n),
                    one.runs.len().min(two.runs.len())
                ),
                format!(
                    "{:.2}× ({t1:.3} s → {t2:.3} s; CPU {c1:.3} s → {c2:.3} s)",
                    t1 / t2
                ),
                yes_no(t1 / t2 >= SPEEDUP_TARGET).to_string(),
            ]);
            if !sp.pairs.is_empty() {
                let (ceiling, slowdown) = pair_ceiling(sp, t1);
                t.row([
                    format!(
                        "(no target) this machine's ceiling: two single-threaded calls at once, one \
                         per core, {} runs",
                        sp.pairs.len()
                    ),
                    format!(
                        "{ceiling:.2}× the work of one call per unit of time (each call \
                         {slowdown:.2}× slower than alone); the engine reaches {:.0}% of it",
                        100.0 * (t1 / t2) / ceiling
                    ),
                    String::new(),
                ]);
            }
            let serial = med(&two.runs, Run::serial) / t1;
            let no_copy = med(&two.runs, |r| r.serial() - r.copy) / t1;
            t.row([
                format!(
                    "serial part under about {:.0}% (working copy, index with duplicate merging, \
                     hull, stitching, final pass, output ÷ one-thread time)",
                    100.0 * SERIAL_TARGET
                ),
                format!(
                    "{} ({} without the working copy)",
                    pct(serial),
                    pct(no_copy)
                ),
                yes_no(serial <= SERIAL_TARGET).to_string(),
            ]);
            let differing: usize = sp.configs.iter().map(|c| c.differing).sum();
            let runs: usize = sp.configs.iter().map(|c| c.runs.len()).sum();
            t.row([
                format!(
                    "same triangle set for every thread and tile count ({runs} runs of {} \
                     settings, fingerprint against the validated one-thread result)",
                    sp.configs.len()
                ),
                if differing == 0 {
                    "all identical".to_string()
                } else {
                    format!("**{differing} differ**")
                },
                yes_no(differing == 0 && sp.reference_check.0).to_string(),
            ]);
        }
    }
    if let Some(row) = rec
        .memory
        .iter()
        .filter(|r| r.mode.threads == 2)
        .map(|r| r.sample.peak_bytes as f64 / r.set.n as f64)
        .reduce(f64::max)
    {
        t.row([
            format!(
                "(no target) two threads' peak memory, {} uniform, against the core's \
                 {BYTES_TARGET:.0} B/pt",
                size_label(rec.args.speedup_n)
            ),
            format!(
                "{row:.1} B/pt (largest of {} runs)",
                rec.memory.iter().filter(|r| r.mode.threads == 2).count()
            ),
            if row <= BYTES_TARGET {
                "within"
            } else {
                "above"
            }
            .to_string(),
        ]);
    }
    for kind in [Kind::Uniform, Kind::Lidar] {
        for big in rec
            .big
            .iter()
            .filter(|r| r.set.kind == kind && r.mode.threads == 1)
        {
            let name = big.set.name();
            let bpp = big.sample.peak_bytes as f64 / big.set.n as f64;
            t.row([
                format!(
                    "{name}: peak memory ≤ {BYTES_TARGET:.0} B/pt (peak RSS − RSS after load), one \
                     thread"
                ),
                format!("{bpp:.1} B/pt"),
                yes_no(bpp <= BYTES_TARGET).to_string(),
            ]);
            if let Some(r) = small_ratio(rec, big) {
                t.row([
                    format!(
                        "{name}: ns/pt ≤ {GROWTH_TARGET}× that at {}, one thread",
                        size_label(r.small_n)
                    ),
                    format!(
                        "{:.0} vs {:.0} ns/pt: {:.2}× (CPU: {:.2}×)",
                        r.big_ns,
                        r.small_ns,
                        r.big_ns / r.small_ns,
                        r.big_cpu_ns / r.small_cpu_ns
                    ),
                    yes_no(r.big_ns / r.small_ns <= GROWTH_TARGET).to_string(),
                ]);
            }
            let (ok, text) = validation_text(big);
            t.row([
                format!("{name}: validated (`tingrow::check`)"),
                text,
                yes_no(ok).to_string(),
            ]);
            if let Some(two) = rec
                .big
                .iter()
                .find(|r| r.set == big.set && r.mode.threads == 2)
            {
                let same = two.hash().is_some() && two.hash() == big.hash();
                t.row([
                    format!("{name}: two threads give the same triangle set"),
                    if same {
                        "identical (fingerprint)"
                    } else {
                        "**different**"
                    }
                    .to_string(),
                    yes_no(same).to_string(),
                ]);
            }
        }
    }
    for sk in &rec.skipped {
        t.row([
            sk.what.to_string(),
            format!("not run: {}", sk.why),
            "**not measured**".to_string(),
        ]);
    }
    s.push_str(&t.render());
    s.push('\n');
}

fn validation_text(r: &ChildRun) -> (bool, String) {
    match &r.validation {
        None => (false, "not validated".into()),
        Some(v) if v.get("skipped").map(String::as_str) == Some("1") => (
            false,
            format!(
                "skipped: the validator needs {:.1} GiB, {:.1} GiB were available",
                gib(v, "need_bytes"),
                gib(v, "available_bytes")
            ),
        ),
        Some(v) => {
            let valid = v.get("valid").map(String::as_str) == Some("true");
            let text = if valid {
                format!(
                    "valid: {} triangles, {} distinct points, {} interior edges Delaunay ({:.1} s; peak RSS of the \
                     process while validating {:.2} GiB = {:.0} B/pt)",
                    v.get("triangles").map_or("?", String::as_str),
                    v.get("distinct").map_or("?", String::as_str),
                    v.get("interior_edges").map_or("?", String::as_str),
                    v.get("seconds").and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN),
                    gib(v, "peak_bytes"),
                    gib(v, "peak_bytes") * (1u64 << 30) as f64 / r.set.n as f64
                )
            } else {
                format!(
                    "**invalid**: {} problems, first {}",
                    v.get("problems").map_or("?", String::as_str),
                    v.get("first").map_or("?", String::as_str)
                )
            };
            (valid, text)
        }
    }
}

fn gib(v: &std::collections::BTreeMap<String, String>, k: &str) -> f64 {
    v.get(k)
        .and_then(|x| x.parse::<f64>().ok())
        .map_or(f64::NAN, |b| b / (1u64 << 30) as f64)
}

struct SmallRatio {
    small_n: usize,
    small_ns: f64,
    small_cpu_ns: f64,
    big_ns: f64,
    big_cpu_ns: f64,
}

/// The big run against the median of the reference-size runs of the same kind and mode.
fn small_ratio(rec: &Record, big: &ChildRun) -> Option<SmallRatio> {
    let small: Vec<&ChildRun> = rec
        .small
        .iter()
        .filter(|r| r.set.kind == big.set.kind && r.mode == big.mode)
        .collect();
    if small.is_empty() {
        return None;
    }
    let n = small[0].set.n as f64;
    Some(SmallRatio {
        small_n: small[0].set.n,
        small_ns: median(small.iter().map(|r| r.sample.seconds * 1e9 / n).collect()),
        small_cpu_ns: median(small.iter().map(|r| r.get("cpu") * 1e9 / n).collect()),
        big_ns: big.sample.seconds * 1e9 / big.set.n as f64,
        big_cpu_ns: big.get("cpu") * 1e9 / big.set.n as f64,
    })
}

/// The machine's ceiling from the pair runs: `2 · T1 / T_pair` (medians), and how much slower
/// each call of a pair was than a call alone.
fn pair_ceiling(sp: &crate::scale::Speedup, t1: f64) -> (f64, f64) {
    let wall = median(sp.pairs.iter().map(|p| p.wall).collect());
    let each = median(sp.pairs.iter().flat_map(|p| p.each).collect());
    (2.0 * t1 / wall, each / t1)
}

/// The two-thread settings that ran, by tiles per thread.
fn two_thread_configs(sp: &crate::scale::Speedup) -> Vec<&SpeedupConfig> {
    let mut twos: Vec<&SpeedupConfig> = sp
        .configs
        .iter()
        .filter(|c| c.mode.threads == 2 && !c.runs.is_empty())
        .collect();
    twos.sort_by_key(|c| c.mode.tiles_per_thread);
    twos
}

fn speedup_section(s: &mut String, rec: &Record, sp: &crate::scale::Speedup) {
    let a = &rec.args;
    let n = sp.set.n as f64;
    let _ = writeln!(
        s,
        "### 1. Multi-core speed-up on {} uniform points, one process\n",
        size_label(sp.set.n)
    );
    let _ = writeln!(
        s,
        "{} made once in the benchmark process (`tingrow-bench scale`); first one untimed single-threaded run, \
         checked with `tingrow::check_flat`: {}. Then rounds: each round runs every setting once, the order rotated \
         every round; one thread and the main two-thread settings {} times, the other tile counts {} times. Every \
         run's triangle set is compared with the checked one (order-independent fingerprint). Tiles: the engine \
         splits the box into `round(√(threads × k))` columns and as many rows as needed.\n",
        sp.set.recipe(),
        sp.reference_check.1,
        a.reps,
        a.sweep_reps
    );
    let Some(one) = one_thread(sp) else { return };
    let t1 = med(&one.runs, Run::total);
    let mut table = Table::new([
        "setting",
        "tiles",
        "runs",
        "time s, median (min–max)",
        "ns/pt",
        "CPU s",
        "CPU ÷ time",
        "speed-up vs 1 thread (medians)",
        "speed-up, fastest runs",
        "final-pass share of triangles",
        "halo redundancy",
        "same triangles",
    ])
    .left(&[11]);
    let t1_best = range(&one.runs, Run::total).0;
    for c in &sp.configs {
        if c.runs.is_empty() {
            continue;
        }
        let t = med(&c.runs, Run::total);
        let (lo, hi) = range(&c.runs, Run::total);
        let cpu = med(&c.runs, |r| r.cpu);
        let split = split_of(c);
        table.row([
            format!(
                "{}{}",
                c.mode.label(),
                if c.main || c.mode.threads == 1 {
                    ""
                } else {
                    " (sweep)"
                }
            ),
            split
                .as_ref()
                .map_or("—".into(), |p| p.tiles.to_string())
                .to_string(),
            c.runs.len().to_string(),
            format!("{:.3} ({:.3}–{:.3})", t, lo, hi),
            format!("{:.0}", t * 1e9 / n),
            format!("{:.3}", cpu),
            format!("{:.2}", cpu / t),
            format!("{:.2}×", t1 / t),
            format!("{:.2}×", t1_best / lo),
            split
                .as_ref()
                .map_or("—".into(), |p| pct(p.final_share))
                .to_string(),
            split
                .as_ref()
                .map_or("—".into(), |p| pct(p.halo))
                .to_string(),
            if c.differing == 0 { "yes" } else { "**no**" }.to_string(),
        ]);
    }
    if !sp.pairs.is_empty() {
        let (ceiling, _) = pair_ceiling(sp, t1);
        let wall = median(sp.pairs.iter().map(|p| p.wall).collect());
        let cpu = median(sp.pairs.iter().map(|p| p.cpu).collect());
        table.row([
            "2 × 1 thread at once (machine ceiling)".to_string(),
            "—".to_string(),
            sp.pairs.len().to_string(),
            format!("{:.3} for both", wall),
            format!("{:.0} per call", wall * 1e9 / n / 2.0),
            format!("{:.3}", cpu),
            format!("{:.2}", cpu / wall),
            format!("{:.2}× (throughput)", ceiling),
            "—".to_string(),
            "—".to_string(),
            "—".to_string(),
            "—".to_string(),
        ]);
    }
    s.push_str(&table.render());
    if !sp.pairs.is_empty() {
        let (ceiling, slowdown) = pair_ceiling(sp, t1);
        let _ = writeln!(
            s,
            "\n*Machine ceiling*: in the same rounds, two complete single-threaded calls on the same points run at \
             the same time, each on its own thread — work that needs no splitting, no halo and no serial part. \
             Two cores did {ceiling:.2}× the work of one per unit of time; each call took {slowdown:.2}× as long as \
             alone (the cores share caches, memory bandwidth and possibly a physical core: the 2 vCPUs of this \
             virtual machine). No split of one triangulation can beat this ratio here."
        );
    }
    let _ = writeln!(
        s,
        "\n*Final-pass share*: triangles made by the serial final pass ÷ all triangles. *Halo redundancy*: points \
         loaded by all tiles ÷ distinct points − 1 (each tile also triangulates its halo). CPU ÷ time near the \
         thread count means both threads were busy; below it, a thread waited (load imbalance, serial phases, or a \
         core taken by other work on the machine).\n"
    );

    // Phases.
    let _ = writeln!(
        s,
        "#### Where the time goes (medians, seconds; serial parts run on one thread)\n"
    );
    let mut t = Table::new([
        "setting",
        "working copy",
        "index + duplicate merging",
        "hull",
        "growth (1 thread) / tile phase (parallel)",
        "stitching",
        "final pass",
        "output",
        "serial sum",
        "serial ÷ 1-thread time",
    ]);
    for c in &sp.configs {
        if c.runs.is_empty() || !(c.main || c.mode.threads == 1) {
            continue;
        }
        let growth_or_tiles = if c.mode.threads == 1 {
            med(&c.runs, |r| r.stats.seconds.growth)
        } else {
            med(&c.runs, tile_s)
        };
        let serial = med(&c.runs, Run::serial);
        t.row([
            c.mode.label(),
            secs(med(&c.runs, |r| r.copy)),
            secs(med(&c.runs, |r| r.stats.seconds.index)),
            secs(med(&c.runs, |r| r.stats.seconds.hull)),
            secs(growth_or_tiles),
            if c.mode.threads == 1 {
                "—".into()
            } else {
                secs(med(&c.runs, stitch_s))
            }
            .to_string(),
            if c.mode.threads == 1 {
                "—".into()
            } else {
                secs(med(&c.runs, final_s))
            }
            .to_string(),
            secs(med(&c.runs, |r| r.stats.seconds.output)),
            secs(serial),
            pct(serial / t1),
        ]);
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\nThe single-threaded row's serial sum leaves out its growth (which is the part the tiles share). \
         Stitching = merging the tiles' triangles into one mesh and seeding the final pass; the tiles' own \
         hand-over of triangles (in tile order, under a lock) happens inside the tile phase.\n"
    );

    // Sweep.
    let _ = writeln!(
        s,
        "#### Tile count: what the split costs (two threads, medians)\n"
    );
    let mut t = Table::new([
        "tiles per thread",
        "tiles",
        "final-pass triangles",
        "final-pass share",
        "halo redundancy",
        "tile phase s",
        "tile work, CPU s",
        "2 × tile phase s",
        "tile work, CPU ns per loaded point",
        "stitching s",
        "final pass s",
        "runs",
    ])
    .all_right();
    for c in two_thread_configs(sp) {
        let Some(split) = split_of(c) else { continue };
        let loaded = c.runs[0].stats.parallel.map_or(0, |p| p.loaded_points) as f64;
        let work = med(&c.runs, tile_cpu);
        t.row([
            c.mode.tiles_per_thread.to_string(),
            split.tiles.to_string(),
            c.runs[0]
                .stats
                .parallel
                .map_or(0, |p| p.final_pass_triangles)
                .to_string(),
            pct(split.final_share),
            pct(split.halo),
            format!("{:.3}", med(&c.runs, tile_s)),
            format!("{:.3}", work),
            format!("{:.3}", 2.0 * med(&c.runs, tile_s)),
            format!("{:.0}", work * 1e9 / loaded),
            format!("{:.3}", med(&c.runs, stitch_s)),
            format!("{:.4}", med(&c.runs, final_s)),
            c.runs.len().to_string(),
        ]);
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\n*Tile work, CPU*: the process's CPU time over the call minus the wall time of its serial parts, i.e. \
         the core-seconds the tile phase used. *2 × tile phase* is what two cores could have given it: the gap is \
         load imbalance between the threads, waiting for a core taken by other work, and the in-order hand-over of \
         finished tiles.\n"
    );

    // What the tiles' threads did.
    let one_growth = med(&one.runs, |r| r.stats.seconds.growth);
    let _ = writeln!(
        s,
        "#### What the tile threads did (thread-seconds summed over tiles, medians)\n"
    );
    let mut t = Table::new([
        "setting",
        "loading + own index + hull",
        "growth",
        "choosing final triangles",
        "hand-over",
        "sum",
        &format!("sum ÷ one thread's growth ({:.3} s)", one_growth),
        "sum ÷ 2 against the tile phase",
    ]);
    for c in two_thread_configs(sp) {
        let part = |f: fn(&tingrow::ParallelStats) -> f64| {
            med(&c.runs, |r| r.stats.parallel.as_ref().map_or(f64::NAN, f))
        };
        let prep = part(|p| p.tile_prep_seconds);
        let growth = part(|p| p.tile_growth_seconds);
        let keep = part(|p| p.tile_keep_seconds);
        let merge = part(|p| p.tile_merge_seconds);
        let sum = prep + growth + keep + merge;
        t.row([
            c.mode.label(),
            format!("{:.3}", prep),
            format!("{:.3}", growth),
            format!("{:.3}", keep),
            format!("{:.3}", merge),
            format!("{:.3}", sum),
            format!("{:.2}", sum / one_growth),
            format!("{:.3} / {:.3}", sum / 2.0, med(&c.runs, tile_s)),
        ]);
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\nEach tile loads its points with their halo from the global index, builds its own index and hull \
         over them (work the single-threaded run does once, as its serial index and hull phases), grows, keeps \
         its final owned triangles, and hands them over under a lock. *sum ÷ one thread's growth* above 1 is \
         work the split adds; *sum ÷ 2* below the tile phase is time a thread waited.\n"
    );

    // Model.
    let rows = model(sp);
    if let (Some(two), false) = (default_two(sp), rows.is_empty()) {
        let s2 = med(&two.runs, Run::serial) / t1;
        let k = DEFAULT_TILES_PER_THREAD;
        let _ = writeln!(s, "#### Model for more cores\n");
        let _ = writeln!(
            s,
            "With `p` cores and the default {DEFAULT_TILES_PER_THREAD} tiles per thread the engine makes `{k}p` tiles. \
             Each tile count was measured above on two threads, so the split's costs at that count — halo \
             redundancy `h({k}p)`, final-pass share `φ({k}p)` and the serial seconds of stitching `St({k}p)` and of the \
             final pass `F({k}p)` — are measured, not guessed; only the division of the tile work by `p` is modelled:\n"
        );
        let _ = writeln!(
            s,
            "    T(p) = S0 + St({k}p) + F({k}p) + W({k}p) / p,    speed-up(p) = T1 / T(p)\n"
        );
        let _ = writeln!(
            s,
            "`T1` = {:.3} s, the single-threaded median. `S0` = working copy + index + hull + output of the two-thread \
             runs = {:.3} s (independent of the split). `W(T)` = tile work in core-seconds at `T` tiles, measured on \
             two threads as CPU time (table above); it holds the halo redundancy (`W ≈ w·n·(1 + h)`, `w` the tile \
             engine's cost per loaded point, which falls as tiles shrink and fit in cache) and the two-core memory \
             contention. Dividing it by `p` assumes balanced tiles and no further loss of per-core throughput (memory \
             bandwidth, the in-order hand-over of tiles under one lock): an upper bound. The column *W = 2 × tile \
             phase* repeats the model with the tile work as two cores' wall time instead (imbalance and waiting \
             included): a lower estimate on this shared machine. For comparison, plain Amdahl with the two-core \
             serial fraction `s` = {} (serial parts ÷ `T1`): `1 / (s + (1 − s) / p)`.\n",
            t1,
            rows[0].fixed,
            pct(s2)
        );
        let mut t = Table::new([
            "cores p",
            "tiles",
            "measured at",
            "h",
            "φ",
            "S0 s",
            "St s",
            "F s",
            "W core-s",
            "T(p) s",
            "speed-up",
            "serial share of T(p)",
            "speed-up, W = 2 × tile phase",
            "Amdahl with s",
            "limit p → ∞",
        ])
        .all_right()
        .left(&[2]);
        for r in &rows {
            let serial = r.fixed + r.stitch + r.final_pass;
            t.row([
                r.cores.to_string(),
                r.tiles.to_string(),
                format!(
                    "2 threads × {} tiles/thread",
                    DEFAULT_TILES_PER_THREAD * r.cores / 2
                ),
                pct(r.halo),
                pct(r.final_share),
                format!("{:.3}", r.fixed),
                format!("{:.3}", r.stitch),
                format!("{:.4}", r.final_pass),
                format!("{:.3}", r.work),
                format!("{:.3}", r.time),
                format!("{:.2}×", t1 / r.time),
                pct(serial / r.time),
                format!("{:.2}×", t1 / r.time_wall),
                format!("{:.2}×", r.amdahl),
                format!("{:.1}×", t1 / serial),
            ]);
        }
        s.push_str(&t.render());
        let _ = writeln!(
            s,
            "\nThe p = 2 row applies the model to the two-core measurement (with `W = 2 × tile phase` it gives back \
             the measured time, up to medians of sums against sums of medians). The serial parts bound the speed-up: the limit column is \
             `T1 / (S0 + St + F)`.\n"
        );
    }
}

fn memory_section(s: &mut String, rec: &Record) {
    let n = rec.args.speedup_n;
    let _ = writeln!(
        s,
        "### Peak memory of the multi-core engine, from outside ({} uniform)\n",
        size_label(n)
    );
    let _ = writeln!(
        s,
        "Each run in a fresh child process (`tingrow-bench scale-child`) that makes the points, then says ready; the \
         parent reads its `VmRSS`, resets the peak (`clear_refs`), lets it run the call, and reads `VmHWM` with the \
         result alive: *peak RSS − RSS after load*, the working copy and the output included. Runs interleaved.\n"
    );
    let mut t = Table::new([
        "setting",
        "runs",
        "peak B/pt, median (min–max)",
        "time s, median",
        "CPU s, median",
    ]);
    for threads in [1, 2] {
        let runs: Vec<&ChildRun> = rec
            .memory
            .iter()
            .filter(|r| r.mode.threads == threads)
            .collect();
        if runs.is_empty() {
            continue;
        }
        let b: Vec<f64> = runs
            .iter()
            .map(|r| r.sample.peak_bytes as f64 / n as f64)
            .collect();
        let (lo, hi) = b
            .iter()
            .fold((f64::INFINITY, 0f64), |(a, c), &x| (a.min(x), c.max(x)));
        t.row([
            runs[0].mode.label(),
            runs.len().to_string(),
            format!("{:.1} ({:.1}–{:.1})", median(b), lo, hi),
            format!(
                "{:.3}",
                median(runs.iter().map(|r| r.sample.seconds).collect())
            ),
            format!("{:.3}", median(runs.iter().map(|r| r.get("cpu")).collect())),
        ]);
    }
    s.push_str(&t.render());
    s.push('\n');
}

fn size_section(s: &mut String, rec: &Record) {
    let a = &rec.args;
    let _ = writeln!(
        s,
        "### 2. {} points in memory, against {} in the same run\n",
        size_label(a.big_n),
        size_label(a.small_n)
    );
    let _ = writeln!(
        s,
        "Every run in a fresh child process that makes its points itself (no file), measured from outside as above. \
         The {} sets ran {} times each (interleaved), the {} sets once each, after them; one thread, then two. Each \
         one-thread {} result is validated in its child after the parent has read the peak: the child frees \
         everything but the points and the triangles, turns the flat index list into triples and frees the flat \
         list, then runs `tingrow::check` (what `check_flat` does, without keeping both lists), if `MemAvailable` \
         covers the validator's arrays. Two-thread results are compared with the one-thread result of the same set \
         by an order-independent fingerprint of the triangle set.\n",
        size_label(a.small_n),
        a.small_reps,
        size_label(a.big_n),
        size_label(a.big_n)
    );
    // Inputs.
    let mut t =
        Table::new(["set", "points", "distinct", "duplicates merged", "made by"]).left(&[4]);
    let mut seen = Vec::new();
    for r in rec.small.iter().chain(rec.big.iter()) {
        if seen.contains(&r.set) {
            continue;
        }
        seen.push(r.set);
        t.row([
            r.set.name(),
            r.set.n.to_string(),
            r.extras
                .get("vertices")
                .map_or("?", String::as_str)
                .to_string(),
            r.extras
                .get("duplicates")
                .map_or("?", String::as_str)
                .to_string(),
            r.set.recipe(),
        ]);
    }
    s.push_str(&t.render());
    s.push('\n');

    let mut t = Table::new([
        "set",
        "setting",
        "runs",
        "working copy s",
        "index s",
        "hull s",
        "growth s",
        "output s",
        "time s",
        "ns/pt",
        "CPU ns/pt",
        &format!("ns/pt ÷ {}", size_label(a.small_n)),
        &format!("CPU ÷ {}", size_label(a.small_n)),
        "peak B/pt",
    ])
    .left(&[1]);
    let mut groups: Vec<(crate::scale_child::SetSpec, Mode)> = Vec::new();
    for r in rec.small.iter().chain(rec.big.iter()) {
        if !groups.contains(&(r.set, r.mode)) {
            groups.push((r.set, r.mode));
        }
    }
    for (set, mode) in groups {
        let runs: Vec<&ChildRun> = rec
            .small
            .iter()
            .chain(rec.big.iter())
            .filter(|r| r.set == set && r.mode == mode)
            .collect();
        let m = |f: &dyn Fn(&ChildRun) -> f64| median(runs.iter().map(|r| f(r)).collect());
        let n = set.n as f64;
        let ns = m(&|r| r.sample.seconds) * 1e9 / n;
        let cpu_ns = m(&|r| r.get("cpu")) * 1e9 / n;
        let (ratio, cpu_ratio) = if set.n == a.big_n && a.big_n != a.small_n {
            match small_ratio(rec, runs[0]) {
                Some(r) => (
                    format!("{:.2}×", ns / r.small_ns),
                    format!("{:.2}×", cpu_ns / r.small_cpu_ns),
                ),
                None => ("—".into(), "—".into()),
            }
        } else {
            ("1 (reference)".into(), "1 (reference)".into())
        };
        t.row([
            set.name(),
            mode.label(),
            runs.len().to_string(),
            format!("{:.3}", m(&|r| r.get("copy"))),
            format!("{:.3}", m(&|r| r.get("index"))),
            format!("{:.3}", m(&|r| r.get("hull"))),
            format!("{:.3}", m(&|r| r.get("growth"))),
            format!("{:.3}", m(&|r| r.get("output"))),
            format!("{:.3}", m(&|r| r.sample.seconds)),
            format!("{:.0}", ns),
            format!("{:.0}", cpu_ns),
            ratio.to_string(),
            cpu_ratio.to_string(),
            format!("{:.1}", m(&|r| r.sample.peak_bytes as f64 / n)),
        ]);
    }
    s.push_str(&t.render());
    let _ = writeln!(
        s,
        "\nMedians over the runs. The core's budget is {BYTES_TARGET:.0} B/pt and {GROWTH_TARGET}× the {}-point \
         ns/pt; the loaded input (16 B/pt) is not counted, the engine's working copy is. For two threads, growth is \
         the tile phase plus stitching plus the final pass.\n",
        size_label(a.small_n)
    );

    // Validity and identity.
    let mut t =
        Table::new(["set", "setting", "checked", "same triangles as one thread"]).left(&[1, 2, 3]);
    for r in rec.small.iter().chain(rec.big.iter()) {
        if r.validation.is_none() && r.fingerprint.is_none() {
            continue;
        }
        let reference = rec
            .small
            .iter()
            .chain(rec.big.iter())
            .find(|o| o.set == r.set && o.mode.threads == 1 && o.fingerprint.is_some());
        let same = match (r.mode.threads, reference) {
            (1, _) => "(reference)".to_string(),
            (_, Some(o)) if o.hash().is_some() && o.hash() == r.hash() => "identical".into(),
            (_, Some(_)) => "**different**".into(),
            (_, None) => "—".into(),
        };
        let checked = if r.validation.is_some() {
            validation_text(r).1
        } else {
            "fingerprint only".into()
        };
        t.row([
            r.set.name(),
            r.mode.label(),
            checked.to_string(),
            same.to_string(),
        ]);
    }
    s.push_str(&t.render());
    s.push('\n');
    for sk in &rec.skipped {
        let _ = writeln!(s, "- Not run: {} ({}).", sk.what, sk.why);
    }
    if !rec.skipped.is_empty() {
        s.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scale::{ScaleArgs, Speedup};
    use crate::scale_child::SetSpec;
    use clap::Parser;

    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        args: ScaleArgs,
    }

    /// A run with the given phase seconds (two threads when `tiles` is given).
    fn run(copy: f64, index: f64, growth: f64, cpu: f64, tiles: Option<(usize, f64)>) -> Run {
        let mut stats = tingrow::Stats {
            vertices: 1000,
            triangles: 2000,
            ..Default::default()
        };
        stats.seconds.index = index;
        stats.seconds.hull = 0.1;
        stats.seconds.output = 0.1;
        stats.seconds.growth = growth;
        stats.parallel = tiles.map(|(t, tile_seconds)| tingrow::ParallelStats {
            threads: 2,
            tiles: t,
            tile_triangles: 1990,
            final_pass_triangles: 10,
            loaded_points: 1100,
            tile_triangles_made: 2100,
            tile_seconds,
            stitch_seconds: 0.2,
            final_pass_seconds: 0.05,
            tile_prep_seconds: 0.5,
            tile_growth_seconds: 8.0,
            tile_keep_seconds: 0.3,
            tile_merge_seconds: 0.1,
        });
        Run {
            copy,
            build: index + 0.2 + growth,
            cpu,
            stats,
        }
    }

    fn config(threads: usize, tpt: usize, runs: Vec<Run>) -> SpeedupConfig {
        SpeedupConfig {
            mode: Mode {
                threads,
                tiles_per_thread: tpt,
            },
            reps: runs.len(),
            main: true,
            runs,
            differing: 0,
        }
    }

    #[test]
    fn model_follows_its_formula_and_verdicts_follow_the_targets() {
        // One thread: 0.1 copy + 0.5 index + 0.2 hull/output + 9.2 growth = 10 s.
        let one = config(1, 4, vec![run(0.1, 0.5, 9.2, 10.0, None); 3]);
        // Two threads: serial S0 = 0.1 + 0.5 + 0.1 + 0.1 = 0.8, stitch 0.2, final 0.05;
        // tile phase 4.5 s (growth 4.75 s with stitch and final pass), total 5.55 s.
        let two = config(
            2,
            DEFAULT_TILES_PER_THREAD,
            vec![run(0.1, 0.5, 4.75, 9.0, Some((9, 4.5))); 3],
        );
        // 16 cores with the default k tiles per thread: 16k tiles, 8k a thread on two threads.
        let sixteen = config(
            2,
            DEFAULT_TILES_PER_THREAD * 8,
            vec![run(0.1, 0.5, 6.25, 10.0, Some((64, 6.0))); 3],
        );
        let sp = Speedup {
            set: SetSpec::uniform(1000, 3),
            reference_check: (true, "valid".into()),
            configs: vec![one, two, sixteen],
            pairs: vec![
                crate::scale::PairRun {
                    wall: 10.5,
                    each: [10.4, 10.5],
                    cpu: 20.8,
                };
                3
            ],
        };
        let rows = model(&sp);
        assert_eq!(rows.iter().map(|r| r.cores).collect::<Vec<_>>(), [2, 16]);
        let r16 = &rows[1];
        assert!((r16.fixed - 0.8).abs() < 1e-12);
        assert!((r16.work - (10.0 - 1.05)).abs() < 1e-12);
        let expected = 0.8 + 0.2 + 0.05 + (10.0 - 1.05) / 16.0;
        assert!((r16.time - expected).abs() < 1e-12);
        assert!((r16.time_wall - (0.8 + 0.25 + 12.0 / 16.0)).abs() < 1e-12);
        assert_eq!(r16.tiles, 64);
        assert!((r16.halo - 0.1).abs() < 1e-12 && (r16.final_share - 0.005).abs() < 1e-12);

        let mut args = Wrap::parse_from(["x"]).args;
        args.speedup_n = 1000;
        let rec = Record {
            args,
            speedup: Some(sp),
            memory: Vec::new(),
            small: Vec::new(),
            big: Vec::new(),
            skipped: Vec::new(),
            failures: Vec::new(),
            load: ("1 1 1".into(), "2 2 2".into()),
            part_seconds: Vec::new(),
            waits: Vec::new(),
        };
        let text = section(&Environment::default(), &rec, Duration::from_secs(60));
        assert!(text.starts_with(START) && text.trim_end().ends_with(END));
        // 10 s against 5.55 s is 1.80×: the speed-up target is met; the serial part
        // (0.8 + 0.25 of 10 s = 10.5%) too.
        let line = |key: &str| {
            text.lines()
                .find(|l| l.contains(key))
                .unwrap_or_else(|| panic!("no line with {key:?} in\n{text}"))
                .to_string()
        };
        let speedup = line("two threads ≥ 1.7×");
        assert!(
            speedup.contains("1.80×") && speedup.ends_with("**met** |"),
            "{speedup}"
        );
        // Ceiling: 2 × 10 s / 10.5 s = 1.90×; each call 10.45 / 10 = 1.045× slower (shown 1.05×); the engine
        // reaches 1.80 / 1.90 = 95% of it.
        let ceiling = line("this machine's ceiling");
        assert!(
            ceiling.contains("1.90×")
                && ceiling.contains("1.05× slower")
                && ceiling.contains("95%"),
            "{ceiling}"
        );
        let serial = line("serial part under about 15%");
        assert!(
            serial.contains("10.50%") && serial.ends_with("**met** |"),
            "{serial}"
        );
    }
}
