//! `tingrow-bench`: tingrow's production engine against CGAL, spade and delaunator, in one run.
//!
//! `tingrow-bench run` makes every input once, then for each input runs every engine once per
//! repetition, round-robin (the engine order rotates each repetition), each measurement in a
//! fresh child process (see [`measure`]); it validates each engine's output once per input with
//! `tingrow::check` and writes its section of `BENCHMARKS.md` between
//! `<!-- bench-rust:start -->` and `<!-- bench-rust:end -->`. `tingrow-bench child ENGINE FILE`
//! is the engine process for the Rust engines; CGAL's is `bench/cgal/cgal_adapter.cpp`. Use
//! `bash bench/run.sh` (builds everything, installs CGAL if missing) rather than calling it
//! directly.
//!
//! This crate never changes how an engine is called to make it faster: each one runs through
//! its ordinary public API with default settings, single-threaded.

mod cdt;
mod child;
mod measure;
mod points;
mod report;
mod scale;
mod scale_child;
mod scale_report;
mod table;
mod validate;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};

use measure::Sample;
use points::Input;
use validate::Verdict;

#[derive(Parser)]
#[command(about = "Peer comparison benchmark for tingrow (use bench/run.sh)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Runs the whole benchmark and writes the report.
    Run(RunArgs),
    /// Multi-core speed-up and 100M-point runs (issue 5); use bench/scale.sh.
    Scale(scale::ScaleArgs),
    /// Engine process of the scale benchmark (internal).
    ScaleChild {
        /// Point set: uniform:N:SEED or lidar:N:SEED.
        set: String,
        /// Threads.
        threads: usize,
        /// Tiles per thread.
        tiles_per_thread: usize,
    },
    /// Constrained Delaunay benchmark (issue 12); use bench/cdt.sh.
    Cdt(cdt::CdtArgs),
    /// Engine process of the constrained benchmark (internal).
    CdtChild {
        /// tingrow or spade.
        engine: String,
        /// Point file to load.
        points: PathBuf,
        /// Segment file to load.
        segments: PathBuf,
    },
    /// Engine process for one Rust engine (internal).
    Child {
        /// tingrow, spade or delaunator.
        engine: String,
        /// Point file to load.
        points: PathBuf,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// Small inputs, one repetition: checks that the harness works.
    #[arg(long)]
    quick: bool,
    /// Repetitions per engine and input (median reported).
    #[arg(long, default_value_t = 5)]
    reps: usize,
    /// Repetitions for inputs of 2M points or more.
    #[arg(long, default_value_t = 5)]
    reps_large: usize,
    /// The CGAL adapter binary (built by bench/run.sh); without it CGAL is left out.
    #[arg(long)]
    cgal: Option<PathBuf>,
    /// Markdown file to write the section into (BENCHMARKS.md).
    #[arg(long)]
    write: Option<PathBuf>,
    /// Folder for the point and mesh files.
    #[arg(long, default_value = "target/bench-work")]
    work: PathBuf,
    /// Skip the validity check of the outputs.
    #[arg(long)]
    no_validate: bool,
    /// Per-measurement time limit in seconds.
    #[arg(long, default_value_t = 600)]
    timeout: u64,
    /// Only the inputs whose name contains this (for development).
    #[arg(long)]
    only: Option<String>,
    /// Instead of the peer inputs: every family of `tingrow_gen::shapes` at this many points
    /// (the hull-run families at `--shapes-hull` at most); writes the "shapes" section.
    #[arg(long)]
    shapes: Option<usize>,
    /// With `--shapes`: the size of the hull-run families (circle, two rows).
    #[arg(long, default_value_t = 100_000)]
    shapes_hull: usize,
    /// Only these engines, comma-separated (for development): tingrow,cgal,spade,delaunator.
    #[arg(long, value_delimiter = ',')]
    engines: Option<Vec<String>>,
}

/// One engine of the comparison.
#[derive(Clone, Debug)]
pub struct Engine {
    /// Key: tingrow, cgal, spade, delaunator.
    pub key: &'static str,
    /// Label with version for the tables.
    pub label: String,
    /// Whether it is a peer (everything but tingrow).
    pub peer: bool,
}

/// Everything measured for one input.
#[derive(Debug, Default)]
pub struct InputResult {
    /// Point count.
    pub n: usize,
    /// Distinct points.
    pub distinct: usize,
    /// Samples per engine key.
    pub samples: BTreeMap<&'static str, Vec<Sample>>,
    /// First error per engine key (the engine is then left out of this input's timings).
    pub errors: BTreeMap<&'static str, String>,
    /// Validity per engine key.
    pub verdicts: BTreeMap<&'static str, Verdict>,
    /// Repetitions run.
    pub reps: usize,
}

fn main() {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::CdtChild {
            engine,
            points,
            segments,
        } => std::process::exit(cdt::child(&engine, &points, &segments)),
        Cmd::Cdt(args) => {
            if let Err(e) = cdt::run(args, &repo_root()) {
                eprintln!("tingrow-bench cdt: {e}");
                std::process::exit(1);
            }
        }
        Cmd::Child { engine, points } => std::process::exit(child::run(&engine, &points)),
        Cmd::ScaleChild {
            set,
            threads,
            tiles_per_thread,
        } => std::process::exit(scale_child::child(
            &set,
            scale_child::Mode {
                threads,
                tiles_per_thread,
            },
        )),
        Cmd::Scale(args) => {
            if let Err(e) = scale::run(args, &repo_root()) {
                eprintln!("tingrow-bench scale: {e}");
                std::process::exit(1);
            }
        }
        Cmd::Run(args) => {
            if let Err(e) = run(args) {
                eprintln!("tingrow-bench: {e}");
                std::process::exit(1);
            }
        }
    }
}

/// The repository root (this crate lives in `bench/`).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bench/ has a parent")
        .to_path_buf()
}

fn run(args: RunArgs) -> Result<(), String> {
    let started = Instant::now();
    let root = repo_root();
    let work = if args.work.is_absolute() {
        args.work.clone()
    } else {
        root.join(&args.work)
    };
    std::fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let me = std::env::current_exe().map_err(|e| format!("cannot find own binary: {e}"))?;
    let env = report::Environment::collect(&root, args.cgal.as_deref())?;

    let mut engines = vec![Engine {
        key: "tingrow",
        label: "tingrow".into(),
        peer: false,
    }];
    if args.cgal.is_some() {
        engines.push(Engine {
            key: "cgal",
            label: format!("CGAL {}", env.cgal_version),
            peer: true,
        });
    } else {
        eprintln!("tingrow-bench: no --cgal adapter given; CGAL is left out");
    }
    engines.push(Engine {
        key: "spade",
        label: format!("spade {}", env.spade_version),
        peer: true,
    });
    engines.push(Engine {
        key: "delaunator",
        label: format!("delaunator {}", env.delaunator_version),
        peer: true,
    });

    if let Some(keep) = &args.engines {
        engines.retain(|e| keep.iter().any(|k| k == e.key));
    }
    let (reps, reps_large) = if args.quick {
        (1, 1)
    } else {
        (args.reps.max(1), args.reps_large.max(1))
    };
    let mut inputs = match args.shapes {
        Some(n) => points::shape_inputs(n, args.shapes_hull),
        None => points::inputs(args.quick),
    };
    if let Some(only) = &args.only {
        inputs.retain(|i| i.name.contains(only.as_str()));
    }
    let timeout = Duration::from_secs(args.timeout);
    let mut results: Vec<(Input, InputResult)> = Vec::new();
    let total_inputs = inputs.len();
    for (k, mut input) in inputs.into_iter().enumerate() {
        let pts = input.points(&root)?;
        input.n = pts.len();
        let file = work.join(format!("input-{k}.pts"));
        points::write_points(&file, &pts)
            .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
        let distinct = validate::distinct_sorted(&pts);
        let reps = if pts.len() >= 2_000_000 {
            reps_large
        } else {
            reps
        };
        let mut res = InputResult {
            n: pts.len(),
            distinct: distinct.len(),
            reps,
            ..InputResult::default()
        };
        for rep in 0..reps {
            for j in 0..engines.len() {
                let engine = &engines[(j + rep) % engines.len()];
                if res.errors.contains_key(engine.key) {
                    continue;
                }
                let cmd = engine_command(engine.key, &me, args.cgal.as_deref(), &file);
                let dump = (rep == 0 && !args.no_validate)
                    .then(|| work.join(format!("mesh-{}.bin", engine.key)));
                match measure::measure(cmd, timeout, dump.as_deref()) {
                    Ok(s) => {
                        eprintln!(
                            "[{}/{}] {:<22} rep {}/{} {:<10} {:>8.3} s (cpu {:>7.2} s) {:>6.0} ns/pt {:>6.1} B/pt",
                            k + 1,
                            total_inputs,
                            input.name,
                            rep + 1,
                            reps,
                            engine.key,
                            s.seconds,
                            s.cpu_seconds,
                            s.seconds * 1e9 / pts.len() as f64,
                            s.peak_bytes as f64 / pts.len() as f64
                        );
                        res.samples.entry(engine.key).or_default().push(s);
                    }
                    Err(e) => {
                        eprintln!(
                            "[{}/{}] {} {}: FAILED: {e}",
                            k + 1,
                            total_inputs,
                            input.name,
                            engine.key
                        );
                        res.errors.insert(engine.key, e);
                    }
                }
                if let Some(path) = dump {
                    if !res.errors.contains_key(engine.key) {
                        let t = Instant::now();
                        let verdict = points::read_mesh(&path)
                            .map(|mesh| validate::judge(&pts, &distinct, &mesh))
                            .unwrap_or_else(|e| Verdict {
                                valid: false,
                                summary: format!("**unreadable output**: {e}"),
                            });
                        eprintln!(
                            "      check {}: {} ({:.1} s)",
                            engine.key,
                            verdict.summary,
                            t.elapsed().as_secs_f64()
                        );
                        res.verdicts.insert(engine.key, verdict);
                    }
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        let _ = std::fs::remove_file(&file);
        results.push((input, res));
    }

    let elapsed = started.elapsed();
    let section = report::section(&report::Run {
        env: &env,
        engines: &engines,
        results: &results,
        quick: args.quick,
        shapes: args.shapes.is_some(),
        elapsed,
        validated: !args.no_validate,
    });
    println!("{section}");
    if let Some(path) = &args.write {
        let path = if path.is_absolute() {
            path.clone()
        } else {
            std::env::current_dir().unwrap_or(root.clone()).join(path)
        };
        report::write_section(&path, &section, args.shapes.is_some())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!(
            "tingrow-bench: wrote the section into {} ({:.0} s in all)",
            path.display(),
            elapsed.as_secs_f64()
        );
    }
    Ok(())
}

fn engine_command(key: &str, me: &Path, cgal: Option<&Path>, points: &Path) -> Command {
    if key == "cgal" {
        let mut c = Command::new(cgal.expect("cgal engine only with an adapter"));
        c.arg(points);
        c
    } else {
        let mut c = Command::new(me);
        c.arg("child").arg(key).arg(points);
        c
    }
}
