//! `tingrow-bench scale`: the multi-core speed-up and the 100-million-point runs (issue 5).
//!
//! Three parts, in this order, in one run:
//!
//! 1. **Speed-up**, in this one process: uniform points (4M), interleaved rounds of one thread
//!    and two threads with several tile counts (the order rotates every round), medians; every
//!    run's triangle set is compared with the single-threaded one (fingerprint), which is
//!    itself checked with `tingrow::check_flat`. The tile counts that 16 and 64 cores would use
//!    (16 tiles per thread) are measured on two threads and feed the model of [`crate::scale_report`].
//! 2. **Memory of the multi-core engine**, from outside: the same 4M points in fresh child
//!    processes, one and two threads ([`crate::measure`]: peak RSS minus RSS after loading).
//! 3. **Size**: 1M-point sets (uniform and LiDAR-like) in child processes, several
//!    repetitions, then the 100M-point sets once each, single-threaded then two threads; peak
//!    memory from outside; each 100M single-threaded result validated in its child after the
//!    peak was read, each two-thread result compared with it by fingerprint.
//!
//! This module runs and records; [`crate::scale_report`] turns the records into the section.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::measure::{self, Sample};
use crate::scale_child::{self, fingerprint, mem_available, Mode, Run, SetSpec};
use crate::scale_report;
use crate::table::load_average;

/// Options of `tingrow-bench scale`.
#[derive(clap::Args, Debug, Clone)]
pub struct ScaleArgs {
    /// Small sizes and few repetitions (checks the harness; not a measurement).
    #[arg(long)]
    pub quick: bool,
    /// Markdown file to write the section into (BENCHMARKS.md).
    #[arg(long)]
    pub write: Option<PathBuf>,
    /// Points of the speed-up part.
    #[arg(long, default_value_t = 4_000_000)]
    pub speedup_n: usize,
    /// Interleaved repetitions of one thread and the main two-thread settings.
    #[arg(long, default_value_t = 7)]
    pub reps: usize,
    /// Repetitions of the tile-count sweep (two threads, many tiles).
    #[arg(long, default_value_t = 3)]
    pub sweep_reps: usize,
    /// Child-process repetitions of the 4M memory measurement.
    #[arg(long, default_value_t = 3)]
    pub memory_reps: usize,
    /// Points of the reference size of the size part.
    #[arg(long, default_value_t = 1_000_000)]
    pub small_n: usize,
    /// Repetitions at the reference size.
    #[arg(long, default_value_t = 5)]
    pub small_reps: usize,
    /// Points of the large sets.
    #[arg(long, default_value_t = 100_000_000)]
    pub big_n: usize,
    /// Leave out the speed-up and memory parts (development).
    #[arg(long)]
    pub skip_speedup: bool,
    /// Leave out the size part (development).
    #[arg(long)]
    pub skip_size: bool,
    /// Before each part, wait until the 1-minute load average is at most this (other work on
    /// the machine takes cores the two-thread runs need)...
    #[arg(long, default_value_t = 1.0)]
    pub quiet_load: f64,
    /// ...but at most this many seconds before the speed-up part, a fifth of it before the
    /// others (0: do not wait).
    #[arg(long, default_value_t = 600)]
    pub quiet_wait: u64,
    /// Per-message time limit for child processes, in seconds.
    #[arg(long, default_value_t = 3600)]
    pub timeout: u64,
}

impl ScaleArgs {
    /// The `--quick` sizes.
    fn effective(&self) -> ScaleArgs {
        let mut a = self.clone();
        if a.quick {
            a.speedup_n = a.speedup_n.min(300_000);
            a.reps = a.reps.min(3);
            a.sweep_reps = 1;
            a.memory_reps = 1;
            a.small_n = a.small_n.min(100_000);
            a.small_reps = a.small_reps.min(2);
            a.big_n = a.big_n.min(2_000_000);
            a.quiet_wait = 0;
        }
        a.reps = a.reps.max(1);
        a.sweep_reps = a.sweep_reps.max(1);
        a.memory_reps = a.memory_reps.max(1);
        a.small_reps = a.small_reps.max(1);
        a
    }
}

/// The two-thread settings of the speed-up part: tiles per thread, and whether it is one of
/// the main settings (repeated `reps` times) or of the sweep (`sweep_reps`).
const TILE_SETTINGS: [(usize, bool); 9] = [
    (16, true),
    (4, true),
    (1, true),
    (2, false),
    (8, false),
    (32, false),
    (64, false),
    (128, false),
    (512, false),
];
const QUICK_TILE_SETTINGS: [(usize, bool); 3] = [(16, true), (1, true), (128, false)];

/// The default tiles per thread of the engine (what the model's cores would use).
pub const DEFAULT_TILES_PER_THREAD: usize = 16;

/// Runs of one setting of the speed-up part.
#[derive(Debug, Clone)]
pub struct SpeedupConfig {
    /// How the engine was called.
    pub mode: Mode,
    /// Repetitions planned.
    pub reps: usize,
    /// Whether it belongs to the main settings.
    pub main: bool,
    /// The runs, in order.
    pub runs: Vec<Run>,
    /// Runs whose triangle set differed from the single-threaded one.
    pub differing: usize,
}

/// The speed-up part's record.
#[derive(Debug, Clone)]
pub struct Speedup {
    /// The points.
    pub set: SetSpec,
    /// `check_flat` on the single-threaded reference result (one line), and whether valid.
    pub reference_check: (bool, String),
    /// The settings, one thread first.
    pub configs: Vec<SpeedupConfig>,
    /// The machine's own ceiling: two single-threaded triangulations of the same points run at
    /// once, one per thread, interleaved with the settings (`reps` times).
    pub pairs: Vec<PairRun>,
}

/// Two single-threaded calls run at the same time on two threads of this process.
#[derive(Debug, Clone, Copy)]
pub struct PairRun {
    /// Wall seconds until both had finished.
    pub wall: f64,
    /// Each call's own wall seconds (working copy and build).
    pub each: [f64; 2],
    /// CPU seconds of the process over the pair.
    pub cpu: f64,
}

/// Runs two single-threaded calls at once (each on its own OS thread, no rayon pool).
fn pair_once(points: &[[f64; 2]], one: Mode) -> Result<PairRun, String> {
    let cpu0 = scale_child::process_cpu_seconds();
    let t0 = Instant::now();
    // Each call's own time is the `Run` that `run_once` measures (working copy + build).
    let each: Result<Vec<f64>, String> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|_| {
                scope.spawn(move || scale_child::run_once(points, one).map(|(run, _)| run.total()))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("pair run panicked".into())))
            .collect()
    });
    let wall = t0.elapsed().as_secs_f64();
    let cpu = (scale_child::process_cpu_seconds() - cpu0).max(0.0);
    let each = each?;
    Ok(PairRun {
        wall,
        each: [each[0], each[1]],
        cpu,
    })
}

/// One child-process measurement.
#[derive(Debug, Clone)]
pub struct ChildRun {
    /// Point set.
    pub set: SetSpec,
    /// How the engine was called.
    pub mode: Mode,
    /// What the parent saw.
    pub sample: Sample,
    /// The extras of the `done` line.
    pub extras: BTreeMap<String, String>,
    /// Reply to `fingerprint`, if asked.
    pub fingerprint: Option<String>,
    /// Reply to `validate`, if asked (`key=value` words).
    pub validation: Option<BTreeMap<String, String>>,
}

impl ChildRun {
    /// A numeric extra of the `done` line (NaN if missing).
    pub fn get(&self, key: &str) -> f64 {
        self.extras
            .get(key)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    }

    /// The hash part of the fingerprint reply.
    pub fn hash(&self) -> Option<&str> {
        self.fingerprint
            .as_deref()
            .and_then(|f| f.split_whitespace().next())
    }
}

/// Something that did not run, and why.
#[derive(Debug, Clone)]
pub struct Skipped {
    /// What.
    pub what: String,
    /// Why.
    pub why: String,
}

/// Everything one `scale` run recorded.
#[derive(Debug)]
pub struct Record {
    /// The options in effect.
    pub args: ScaleArgs,
    /// Part 1.
    pub speedup: Option<Speedup>,
    /// Part 2: child runs on the speed-up points.
    pub memory: Vec<ChildRun>,
    /// Part 3: reference-size child runs.
    pub small: Vec<ChildRun>,
    /// Part 3: large child runs.
    pub big: Vec<ChildRun>,
    /// What was left out.
    pub skipped: Vec<Skipped>,
    /// Failures (a run that errored).
    pub failures: Vec<String>,
    /// Load average at the start and the end.
    pub load: (String, String),
    /// Seconds per part.
    pub part_seconds: Vec<(&'static str, f64)>,
    /// Per part: seconds waited for a quiet machine, and the load average when it started.
    pub waits: Vec<(&'static str, f64, String)>,
}

/// Waits (up to `args.quiet_wait` seconds) until the 1-minute load average is at most
/// `args.quiet_load`; records the wait and the load the part starts with.
fn wait_quiet(args: &ScaleArgs, part: &'static str, limit: u64, rec: &mut Record) {
    let t = Instant::now();
    let load1 = || {
        load_average()
            .split_whitespace()
            .next()
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    if limit > 0 && load1() > args.quiet_load {
        log(&format!(
            "{part}: load average {}; waiting up to {limit} s for it to fall to {}",
            load_average(),
            args.quiet_load
        ));
        while load1() > args.quiet_load && t.elapsed().as_secs() < limit {
            std::thread::sleep(Duration::from_secs(5));
        }
    }
    let waited = t.elapsed().as_secs_f64();
    rec.waits.push((part, waited, load_average()));
    log(&format!(
        "{part}: starting after {waited:.0} s; load average {}",
        load_average()
    ));
}

fn log(msg: &str) {
    eprintln!("[scale {}] {msg}", clock());
}

fn clock() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    format!(
        "{:02}:{:02}:{:02}",
        secs / 3600 % 24,
        secs / 60 % 60,
        secs % 60
    )
}

/// Runs the scale benchmark and writes the section.
pub fn run(args: ScaleArgs, root: &Path) -> Result<(), String> {
    let started = Instant::now();
    let args = args.effective();
    let env = crate::report::Environment::collect(root, None)?;
    let me = std::env::current_exe().map_err(|e| format!("cannot find own binary: {e}"))?;
    let mut rec = Record {
        args: args.clone(),
        speedup: None,
        memory: Vec::new(),
        small: Vec::new(),
        big: Vec::new(),
        skipped: Vec::new(),
        failures: Vec::new(),
        load: (load_average(), String::new()),
        part_seconds: Vec::new(),
        waits: Vec::new(),
    };
    log(&format!(
        "start; load average {}; {:.1} GiB available",
        rec.load.0,
        mem_available() as f64 / GIB
    ));
    let timeout = Duration::from_secs(args.timeout);

    if !args.skip_speedup {
        wait_quiet(&args, "speed-up", args.quiet_wait, &mut rec);
        let t = Instant::now();
        rec.speedup = Some(speedup(&args)?);
        rec.part_seconds
            .push(("speed-up (in process)", t.elapsed().as_secs_f64()));
        wait_quiet(&args, "memory", args.quiet_wait / 5, &mut rec);
        let t = Instant::now();
        memory_part(&args, &me, timeout, &mut rec);
        rec.part_seconds
            .push(("memory (child processes)", t.elapsed().as_secs_f64()));
    }
    if !args.skip_size {
        wait_quiet(&args, "size", args.quiet_wait / 5, &mut rec);
        let t = Instant::now();
        size_part(&args, &me, timeout, &mut rec);
        rec.part_seconds
            .push(("size (child processes)", t.elapsed().as_secs_f64()));
    }
    rec.load.1 = load_average();
    let elapsed = started.elapsed();
    log(&format!(
        "done in {:.1} min; load average {}",
        elapsed.as_secs_f64() / 60.0,
        rec.load.1
    ));

    let section = scale_report::section(&env, &rec, elapsed);
    println!("{section}");
    if let Some(path) = &args.write {
        let path = if path.is_absolute() {
            path.clone()
        } else {
            std::env::current_dir()
                .unwrap_or_else(|_| root.to_path_buf())
                .join(path)
        };
        crate::report::write_marked(&path, &section, scale_report::START, scale_report::END)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        log(&format!("wrote the section into {}", path.display()));
    }
    Ok(())
}

const GIB: f64 = (1u64 << 30) as f64;

fn speedup(args: &ScaleArgs) -> Result<Speedup, String> {
    let set = SetSpec::uniform(args.speedup_n, 3);
    log(&format!("speed-up: making {}", set.name()));
    let points = set.make();
    let one = Mode {
        threads: 1,
        tiles_per_thread: DEFAULT_TILES_PER_THREAD,
    };

    // Reference (not timed): the single-threaded result, validated exactly.
    let (_, reference) = scale_child::run_once(&points, one)?;
    let t = Instant::now();
    let report = tingrow::check_flat(&points, &reference.triangles);
    let reference_check = (
        report.is_valid(),
        format!(
            "{} ({:.1} s)",
            report.to_string().lines().next().unwrap_or(""),
            t.elapsed().as_secs_f64()
        ),
    );
    log(&format!("speed-up: reference {}", reference_check.1));
    let reference_hash = fingerprint(&reference.triangles);
    drop(reference);

    let settings: &[(usize, bool)] = if args.quick {
        &QUICK_TILE_SETTINGS
    } else {
        &TILE_SETTINGS
    };
    let mut configs = vec![SpeedupConfig {
        mode: one,
        reps: args.reps,
        main: true,
        runs: Vec::new(),
        differing: 0,
    }];
    for &(tpt, main) in settings {
        configs.push(SpeedupConfig {
            mode: Mode {
                threads: 2,
                tiles_per_thread: tpt,
            },
            reps: if main { args.reps } else { args.sweep_reps },
            main,
            runs: Vec::new(),
            differing: 0,
        });
    }
    let rounds = configs.iter().map(|c| c.reps).max().unwrap_or(0);
    let mut pairs = Vec::new();
    // Slot `configs.len()` of a round is the pair run (the machine's ceiling).
    let pair_slot = configs.len();
    for round in 0..rounds {
        let mut active: Vec<usize> = (0..configs.len())
            .filter(|&k| configs[k].reps > round)
            .collect();
        if round < args.reps {
            active.push(pair_slot);
        }
        for j in 0..active.len() {
            let k = active[(j + round) % active.len()];
            if k == pair_slot {
                let pr = pair_once(&points, one)?;
                log(&format!(
                    "speed-up round {}/{rounds}: {:<28} {:>7.3} s (cpu {:>7.3} s) each {:.3} s, {:.3} s",
                    round + 1,
                    "2 × 1 thread at once",
                    pr.wall,
                    pr.cpu,
                    pr.each[0],
                    pr.each[1]
                ));
                pairs.push(pr);
                continue;
            }
            let mode = configs[k].mode;
            let (run, tri) = scale_child::run_once(&points, mode)?;
            let same = fingerprint(&tri.triangles) == reference_hash;
            drop(tri);
            log(&format!(
                "speed-up round {}/{rounds}: {:<28} {:>7.3} s (cpu {:>7.3} s) serial {:.3} s{}",
                round + 1,
                mode.label(),
                run.total(),
                run.cpu,
                run.serial(),
                if same { "" } else { "  DIFFERENT TRIANGLES" }
            ));
            let c = &mut configs[k];
            if !same {
                c.differing += 1;
            }
            c.runs.push(run);
        }
    }
    Ok(Speedup {
        set,
        reference_check,
        configs,
        pairs,
    })
}

fn child_command(me: &Path, set: SetSpec, mode: Mode) -> Command {
    let mut c = Command::new(me);
    c.arg("scale-child")
        .arg(set.arg())
        .arg(mode.threads.to_string())
        .arg(mode.tiles_per_thread.to_string());
    c
}

/// Runs one child measurement with the given after-messages; `None` (and a failure noted) on
/// error.
fn child_run(
    me: &Path,
    set: SetSpec,
    mode: Mode,
    timeout: Duration,
    fingerprint: bool,
    validate: bool,
    rec: &mut Record,
) -> Option<ChildRun> {
    let mut after: Vec<(String, &str)> = Vec::new();
    if fingerprint {
        after.push(("fingerprint".into(), "fingerprint"));
    }
    if validate {
        after.push(("validate".into(), "validate"));
    }
    let what = format!("{} with {}", set.name(), mode.label());
    match measure::measure_then(child_command(me, set, mode), timeout, &after) {
        Ok((sample, replies)) => {
            let extras: BTreeMap<String, String> = sample.extras.iter().cloned().collect();
            let mut replies = replies.into_iter();
            let fingerprint = fingerprint.then(|| replies.next()).flatten();
            let validation = validate.then(|| replies.next()).flatten().map(|r| {
                r.split_whitespace()
                    .filter_map(|w| w.split_once('='))
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect::<BTreeMap<_, _>>()
            });
            let run = ChildRun {
                set,
                mode,
                sample,
                extras,
                fingerprint,
                validation,
            };
            log(&format!(
                "{what}: {:.3} s = {:.0} ns/pt (cpu {:.0} ns/pt), peak {:.1} B/pt{}{}",
                run.sample.seconds,
                run.sample.seconds * 1e9 / set.n as f64,
                run.get("cpu") * 1e9 / set.n as f64,
                run.sample.peak_bytes as f64 / set.n as f64,
                run.hash()
                    .map(|h| format!(", fingerprint {h}"))
                    .unwrap_or_default(),
                run.validation
                    .as_ref()
                    .map(|v| format!(
                        ", validate: {}",
                        v.iter()
                            .map(|(k, v)| format!("{k}={v}"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    ))
                    .unwrap_or_default()
            ));
            Some(run)
        }
        Err(e) => {
            log(&format!("{what}: FAILED: {e}"));
            rec.failures.push(format!("{what}: {e}"));
            None
        }
    }
}

fn memory_part(args: &ScaleArgs, me: &Path, timeout: Duration, rec: &mut Record) {
    let set = SetSpec::uniform(args.speedup_n, 3);
    let modes = [
        Mode {
            threads: 1,
            tiles_per_thread: DEFAULT_TILES_PER_THREAD,
        },
        Mode {
            threads: 2,
            tiles_per_thread: DEFAULT_TILES_PER_THREAD,
        },
    ];
    for rep in 0..args.memory_reps {
        for j in 0..modes.len() {
            let mode = modes[(j + rep) % modes.len()];
            if let Some(r) = child_run(me, set, mode, timeout, false, false, rec) {
                rec.memory.push(r);
            }
        }
    }
}

/// Bytes a large child needs beyond what the machine holds now: its points (16 B/pt) and the
/// engine's peak (below 100 B/pt for one thread, about 130 for two, from the 4M runs).
fn child_need(n: usize, threads: usize) -> u64 {
    let per_point = if threads == 1 { 16 + 100 } else { 16 + 130 };
    (per_point * n) as u64
}

fn size_part(args: &ScaleArgs, me: &Path, timeout: Duration, rec: &mut Record) {
    let one = Mode {
        threads: 1,
        tiles_per_thread: DEFAULT_TILES_PER_THREAD,
    };
    let two = Mode {
        threads: 2,
        tiles_per_thread: DEFAULT_TILES_PER_THREAD,
    };
    let smalls = [
        SetSpec::uniform(args.small_n, 2),
        SetSpec::lidar(args.small_n, 6),
    ];
    let combos: Vec<(SetSpec, Mode)> = smalls.iter().flat_map(|&s| [(s, one), (s, two)]).collect();
    for rep in 0..args.small_reps {
        for j in 0..combos.len() {
            let (set, mode) = combos[(j + rep) % combos.len()];
            // The first repetition of each: fingerprint; of one thread also the validator.
            let first = rep == 0;
            if let Some(r) = child_run(
                me,
                set,
                mode,
                timeout,
                first,
                first && mode.threads == 1,
                rec,
            ) {
                rec.small.push(r);
            }
        }
    }
    let bigs = [
        SetSpec::uniform(args.big_n, 2),
        SetSpec::lidar(args.big_n, 6),
    ];
    for set in bigs {
        for mode in [one, two] {
            let need = child_need(set.n, mode.threads);
            let avail = mem_available();
            if need > avail {
                let why = format!(
                    "needs about {:.1} GiB, {:.1} GiB available",
                    need as f64 / GIB,
                    avail as f64 / GIB
                );
                log(&format!(
                    "{} with {}: skipped ({why})",
                    set.name(),
                    mode.label()
                ));
                rec.skipped.push(Skipped {
                    what: format!("{} with {}", set.name(), mode.label()),
                    why,
                });
                continue;
            }
            if let Some(r) = child_run(me, set, mode, timeout, true, mode.threads == 1, rec) {
                rec.big.push(r);
            }
        }
    }
}
