//! The report: the environment of the run and the Markdown section of `BENCHMARKS.md`.
//!
//! The section lies between `<!-- bench-rust:start -->` and `<!-- bench-rust:end -->`; writing
//! replaces only that part of the file (or appends it), through a temporary file renamed into
//! place. Every number in it comes from the run that writes it.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use crate::measure::Sample;
use crate::points::{size_label as label_n, Input};
use crate::table::{load_average, median, Table};
use crate::{Engine, InputResult};

/// Start marker of this section.
pub const START: &str = "<!-- bench-rust:start -->";
/// End marker of this section.
pub const END: &str = "<!-- bench-rust:end -->";

/// Machine, OS and versions.
#[derive(Debug, Default)]
pub struct Environment {
    pub cpu: String,
    pub cpus: String,
    pub memory: String,
    pub os: String,
    pub rustc: String,
    pub tingrow_commit: String,
    pub tingrow_dirty: String,
    pub spade_version: String,
    pub delaunator_version: String,
    pub cgal_version: String,
    pub cgal_build: String,
    pub date: String,
    pub load_start: String,
    pub command: String,
}

fn output(cmd: &str, args: &[&str], dir: &Path) -> Option<String> {
    let out = Command::new(cmd)
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The version of `name` in the workspace's Cargo.lock (the one this binary was built with),
/// read with a TOML parser: the lock file's `[[package]]` tables.
fn locked_version(root: &Path, name: &str) -> String {
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).unwrap_or_default();
    let Ok(lock) = lock.parse::<toml::Table>() else {
        return "?".into();
    };
    lock.get("package")
        .and_then(|p| p.as_array())
        .into_iter()
        .flatten()
        .filter_map(|p| p.as_table())
        .find(|p| p.get("name").and_then(|n| n.as_str()) == Some(name))
        .and_then(|p| p.get("version")?.as_str().map(String::from))
        .unwrap_or_else(|| "?".into())
}

impl Environment {
    /// Reads the machine and the versions (the CGAL adapter is asked with `--version`).
    pub fn collect(root: &Path, cgal: Option<&Path>) -> Result<Environment, String> {
        let lscpu = output("lscpu", &[], root).unwrap_or_default();
        let field = |k: &str| {
            lscpu.lines().find_map(|l| {
                l.strip_prefix(k)
                    .map(|r| r.trim_start_matches(':').trim().to_string())
            })
        };
        let num = |k: &str| field(k).and_then(|v| v.parse::<usize>().ok());
        let cpus = match (num("Core(s) per socket"), num("Socket(s)"), num("CPU(s)")) {
            (Some(c), Some(s), Some(l)) => format!("{} cores ({l} logical CPUs)", c * s),
            _ => format!(
                "{} logical CPUs",
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(0)
            ),
        };
        let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
        let mem_kb: f64 = meminfo
            .lines()
            .find_map(|l| {
                l.strip_prefix("MemTotal:")?
                    .split_whitespace()
                    .next()?
                    .parse()
                    .ok()
            })
            .unwrap_or(0.0);
        let os_release = std::fs::read_to_string("/etc/os-release").unwrap_or_default();
        let pretty = os_release
            .lines()
            .find_map(|l| l.strip_prefix("PRETTY_NAME="))
            .map(|s| s.trim_matches('"').to_string())
            .unwrap_or_else(|| "unknown OS".into());
        let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").unwrap_or_default();
        let commit =
            output("git", &["rev-parse", "HEAD"], root).unwrap_or_else(|| "unknown".into());
        let dirty = output(
            "git",
            &[
                "status",
                "--porcelain",
                "--",
                "crates/tingrow",
                "crates/tingrow-gen",
                "bench",
            ],
            root,
        )
        .unwrap_or_default();
        let (cgal_version, cgal_build) = match cgal {
            None => ("(not run)".to_string(), String::new()),
            Some(bin) => {
                let v = Command::new(bin)
                    .arg("--version")
                    .output()
                    .map_err(|e| format!("cannot run the CGAL adapter {}: {e}", bin.display()))?;
                let text = String::from_utf8_lossy(&v.stdout).trim().to_string();
                // "CGAL 5.5.1|g++ 12.2.0 ..."
                let (ver, build) = text.split_once('|').unwrap_or((&text, ""));
                (
                    ver.trim_start_matches("CGAL ").to_string(),
                    build.to_string(),
                )
            }
        };
        Ok(Environment {
            cpu: field("Model name").unwrap_or_else(|| "unknown CPU".into()),
            cpus,
            memory: format!("{:.1} GiB", mem_kb / (1024.0 * 1024.0)),
            os: format!("{pretty}, Linux {}", kernel.trim()),
            rustc: env!("TINGROW_BENCH_RUSTC").to_string(),
            tingrow_commit: commit,
            tingrow_dirty: if dirty.is_empty() {
                String::new()
            } else {
                " (with uncommitted changes in crates/tingrow, crates/tingrow-gen or bench)".into()
            },
            spade_version: locked_version(root, "spade"),
            delaunator_version: locked_version(root, "delaunator"),
            cgal_version,
            cgal_build,
            date: output("date", &["-u", "+%Y-%m-%d %H:%M UTC"], root).unwrap_or_default(),
            load_start: load_average(),
            command: std::env::var("TINGROW_BENCH_COMMAND")
                .unwrap_or_else(|_| std::env::args().collect::<Vec<_>>().join(" ")),
        })
    }
}

/// What the report is made from.
pub struct Run<'a> {
    pub env: &'a Environment,
    pub engines: &'a [Engine],
    pub results: &'a [(Input, InputResult)],
    pub quick: bool,
    /// A shapes run (`--shapes N`): its own title and markers.
    pub shapes: bool,
    pub elapsed: Duration,
    pub validated: bool,
}

fn med_seconds(r: &InputResult, key: &str) -> Option<f64> {
    r.samples
        .get(key)
        .filter(|s| !s.is_empty())
        .map(|s| median(s.iter().map(|x| x.seconds).collect()))
}

fn med_cpu(r: &InputResult, key: &str) -> Option<f64> {
    r.samples
        .get(key)
        .filter(|s| !s.is_empty())
        .map(|s| median(s.iter().map(|x| x.cpu_seconds).collect()))
        .filter(|&c| c > 0.0)
}

/// Whether an engine's output on this input passed the check (or was not checked).
fn valid(r: &InputResult, key: &str) -> bool {
    r.verdicts.get(key).is_none_or(|v| v.valid)
}

/// The fastest peer whose output is valid on this input.
fn fastest_peer(run: &Run, r: &InputResult) -> Option<(f64, &'static str)> {
    run.engines
        .iter()
        .filter(|e| e.peer && valid(r, e.key))
        .filter_map(|e| med_seconds(r, e.key).map(|s| (s, e.key)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// A table with a column per engine between the `first` and `last` columns.
fn engine_table(first: &[&str], engines: &[Engine], last: &[&str]) -> Table {
    Table::new(
        first
            .iter()
            .map(|s| s.to_string())
            .chain(engines.iter().map(|e| e.label.clone()))
            .chain(last.iter().map(|s| s.to_string())),
    )
}

/// One cell per engine: `cell` of its samples, or "failed" if it has none.
fn engine_cells(
    run: &Run,
    r: &InputResult,
    cell: impl Fn(&Engine, &[Sample]) -> String,
) -> Vec<String> {
    run.engines
        .iter()
        .map(|e| match r.samples.get(e.key).filter(|v| !v.is_empty()) {
            Some(v) => cell(e, v),
            None => "failed".into(),
        })
        .collect()
}

/// The Markdown section, markers included.
pub fn section(run: &Run) -> String {
    let mut s = String::new();
    let (start, end) = markers(run.shapes);
    let _ = writeln!(s, "{start}");
    s.push_str(&preamble(run));
    s.push_str(&inputs_table(run));
    s.push_str(&time_table(run));
    s.push_str(&raw_table(run));
    s.push_str(&cpu_table(run));
    s.push_str(&memory_table(run));
    if run.validated {
        s.push_str(&validity_table(run));
    }
    s.push_str(&linear_table(run));
    s.push_str(&counters_table(run));
    let _ = writeln!(s, "{end}");
    s
}

/// The section's markers: the peer run's, or the shapes run's.
fn markers(shapes: bool) -> (&'static str, &'static str) {
    if shapes {
        (SHAPES_START, SHAPES_END)
    } else {
        (START, END)
    }
}

/// The markers of the shapes run's section.
pub const SHAPES_START: &str = "<!-- bench-shapes:start -->";
pub const SHAPES_END: &str = "<!-- bench-shapes:end -->";

/// The title, the machine, the engines and the method.
fn preamble(run: &Run) -> String {
    let env = run.env;
    let mut s = String::new();
    if run.shapes {
        let _ = writeln!(
            s,
            "## Shapes: tingrow vs CGAL, spade and delaunator on every family of `tingrow_gen::shapes` (one thread)\n"
        );
    } else if run.quick {
        let _ = writeln!(s, "## Rust peers — SMOKE RUN (`--quick`: small inputs, 1 repetition; not a measurement)\n");
    } else {
        let _ = writeln!(
            s,
            "## Rust peers: tingrow vs CGAL, spade and delaunator (one thread)\n"
        );
    }
    let _ = writeln!(
        s,
        "Written by `{}` (`make bench` runs `bash bench/run.sh`) on {}; the measuring run, builds excluded, took \
         {:.1} min. Every number in this section comes from that one run.\n",
        env.command,
        env.date,
        run.elapsed.as_secs_f64() / 60.0
    );
    let _ = writeln!(
        s,
        "- **Machine**: {}, {}, {} memory; {}.",
        env.cpu, env.cpus, env.memory, env.os
    );
    let _ = writeln!(
        s,
        "  The machine is shared and noisy (other work runs on its two cores; load average {} at the start, \
         {} at the end): engines are interleaved and medians are reported to keep that noise from favouring one engine.",
        env.load_start,
        load_average()
    );
    let _ = writeln!(
        s,
        "- **tingrow** commit `{}`{}: `Triangulation::builder().algorithm(Algorithm::Growth).threads(1).build(&points)`, \
         the tested build (exact predicates, symbolic perturbation, duplicate merging; no flags), {}, release profile of the \
         workspace (`codegen-units = 1`, thin LTO).",
        env.tingrow_commit, env.tingrow_dirty, env.rustc
    );
    let _ = writeln!(
        s,
        "- **CGAL {}**: `CGAL::Delaunay_triangulation_2<Exact_predicates_inexact_constructions_kernel>`, range insertion \
         `insert(begin, end)` (spatial sort), Debian's `libcgal-dev`; adapter `bench/cgal/cgal_adapter.cpp`, {}.",
        env.cgal_version, env.cgal_build
    );
    let _ = writeln!(
        s,
        "- **spade {}**: `DelaunayTriangulation::<Point2<f64>>::bulk_load`. **delaunator {}**: `delaunator::triangulate`.",
        env.spade_version, env.delaunator_version
    );
    let _ = writeln!(
        s,
        "- **Method**: each input is made once (generators of `tingrow-gen`, fixed seeds) and written to a binary file. \
         Each measurement is a fresh child process that loads the points into its engine's own point type, then makes \
         the one timed call (timed inside the child; output conversion and freeing are not timed). Per input, every \
         repetition runs each engine once, round-robin, the order rotated every repetition; {} repetitions ({} for \
         inputs of 2M points or more); the median is reported. Peak memory is read from outside: `VmRSS` of \
         `/proc/<pid>/status` after loading, the peak counter reset (`clear_refs`), then `VmHWM` when the call has \
         returned with its result alive: *peak RSS minus RSS after loading*, output included.",
        run.results.iter().map(|(_, r)| r.reps).min().unwrap_or(0),
        run.results.iter().map(|(_, r)| r.reps).max().unwrap_or(0)
    );
    if run.validated {
        let _ = writeln!(
            s,
            "- **Validity**: the first repetition's output of each engine is checked with `tingrow::check` (exact: CCW, \
             no overlap, hull edges exactly the convex hull with collinear points, every distinct point a vertex, \
             every interior edge locally Delaunay). delaunator's triangles are reoriented to CCW (its convention, taken \
             from its first non-degenerate triangle); spade's and CGAL's own vertex tables must equal the distinct \
             input points."
        );
    }
    s.push('\n');
    s
}

fn inputs_table(run: &Run) -> String {
    let mut t = Table::new(["input", "points", "distinct", "made by"]).left(&[3]);
    for (input, r) in run.results {
        t.row([
            input.name.clone(),
            r.n.to_string(),
            r.distinct.to_string(),
            input.recipe.clone(),
        ]);
    }
    format!(
        "### Inputs (generators of `tingrow-gen`, with their seeds)\n\n{}\n",
        t.render()
    )
}

fn time_table(run: &Run) -> String {
    let mut t = engine_table(
        &["input", "points"],
        run.engines,
        &["fastest valid peer", "tingrow ÷ fastest valid peer"],
    );
    let label = |k: &str| {
        run.engines
            .iter()
            .find(|e| e.key == k)
            .map(|e| e.label.clone())
            .unwrap_or_default()
    };
    for (input, r) in run.results {
        let fastest = fastest_peer(run, r);
        let best_overall = run
            .engines
            .iter()
            .filter_map(|e| med_seconds(r, e.key))
            .min_by(f64::total_cmp)
            .unwrap_or(f64::NAN);
        let mut row = vec![input.name.clone(), r.n.to_string()];
        for e in run.engines {
            row.push(match (med_seconds(r, e.key), fastest) {
                (Some(t), Some((f, _))) => {
                    let ns = t * 1e9 / r.n as f64;
                    let cell = format!("{ns:.0} ({:.2}×)", t / f);
                    if t == best_overall {
                        format!("**{cell}**")
                    } else {
                        cell
                    }
                }
                (Some(t), None) => format!("{:.0}", t * 1e9 / r.n as f64),
                _ => "failed".into(),
            });
        }
        row.push(fastest.map(|(_, k)| label(k)).unwrap_or_else(|| "—".into()));
        row.push(match (med_seconds(r, "tingrow"), fastest) {
            (Some(t), Some((f, _))) => format!("{:.2}", t / f),
            _ => "—".into(),
        });
        t.row(row);
    }
    format!(
        "### Time: ns per point (median), and ratio to the fastest valid peer\n\n{}\n\
         Bold: the fastest engine on that input. Ratios below 1 are faster than the fastest peer whose output \
         passed the check on that input (an invalid output does not count as the fastest).\n\n",
        t.render()
    )
}

fn raw_table(run: &Run) -> String {
    let mut t = engine_table(&["input", "reps"], run.engines, &[]);
    for (input, r) in run.results {
        let mut row = vec![input.name.clone(), r.reps.to_string()];
        row.extend(engine_cells(run, r, |_, v| {
            let t: Vec<f64> = v.iter().map(|x| x.seconds).collect();
            let (lo, hi) = t
                .iter()
                .fold((f64::INFINITY, 0f64), |(a, b), &x| (a.min(x), b.max(x)));
            format!("{:.4} ({:.4}–{:.4})", median(t), lo, hi)
        }));
        t.row(row);
    }
    format!(
        "### Raw medians: seconds per call (min–max over the repetitions)\n\n{}\n",
        t.render()
    )
}

fn cpu_table(run: &Run) -> String {
    let mut t = engine_table(
        &["input"],
        run.engines,
        &["tingrow ÷ fastest valid peer, CPU"],
    );
    for (input, r) in run.results {
        let fastest_cpu = run
            .engines
            .iter()
            .filter(|e| e.peer && valid(r, e.key))
            .filter_map(|e| med_cpu(r, e.key))
            .min_by(f64::total_cmp);
        let mut row = vec![input.name.clone()];
        row.extend(engine_cells(run, r, |_, v| {
            let cpu = median(v.iter().map(|x| x.cpu_seconds).collect());
            let wall = median(v.iter().map(|x| x.seconds).collect());
            if cpu > 0.0 {
                format!("{:.0} ({:.2})", cpu * 1e9 / r.n as f64, wall / cpu)
            } else {
                "—".into()
            }
        }));
        row.push(match (med_cpu(r, "tingrow"), fastest_cpu) {
            (Some(t), Some(f)) => format!("{:.2}", t / f),
            _ => "—".into(),
        });
        t.row(row);
    }
    format!(
        "### CPU time of the call: ns per point (median), and wall ÷ CPU of the same runs\n\n{}\n\
         Read by the parent around the call from `/proc/<pid>/task/*/schedstat` (nanoseconds on a CPU, all threads). \
         A wall ÷ CPU ratio well \
         above 1 means the engine waited for a core taken by other work on the machine; the CPU time is then the \
         better guide, though cache and memory-bandwidth contention still inflate both.\n\n",
        t.render()
    )
}

fn memory_table(run: &Run) -> String {
    let all_reset = run
        .results
        .iter()
        .all(|(_, r)| r.samples.values().flatten().all(|x| x.peak_reset));
    let mut t = engine_table(&["input"], run.engines, &[]);
    for (input, r) in run.results {
        let mut row = vec![input.name.clone()];
        row.extend(engine_cells(run, r, |_, v| {
            format!(
                "{:.0}",
                median(v.iter().map(|x| x.peak_bytes as f64 / r.n as f64).collect())
            )
        }));
        t.row(row);
    }
    format!(
        "### Peak memory: bytes per point beyond the loaded input, output included (median)\n\n{}\n\
         The core's target is at most 80 B/pt. The loaded input itself (16 B/pt) is not counted; an engine's own \
         copy of it is.{}\n\n",
        t.render(),
        if all_reset { "" } else { " (The peak counter could not be reset on some runs: their peak includes loading.)" }
    )
}

fn validity_table(run: &Run) -> String {
    let mut t = engine_table(&["input"], run.engines, &[]);
    for (input, r) in run.results {
        let mut row = vec![input.name.clone()];
        for e in run.engines {
            row.push(match (r.verdicts.get(e.key), r.errors.get(e.key)) {
                (_, Some(err)) => format!("**failed**: {}", err.replace('|', "/")),
                (Some(v), None) => v.summary.clone(),
                (None, None) => "—".into(),
            });
        }
        t.row(row);
    }
    format!(
        "### Validity of the output (`tingrow::check`)\n\n{}\n",
        t.render()
    )
}

fn linear_table(run: &Run) -> String {
    let uniform: Vec<&(Input, InputResult)> =
        run.results.iter().filter(|(i, _)| i.uniform).collect();
    let (Some(first), Some(last)) = (uniform.first(), uniform.last()) else {
        return String::new();
    };
    if uniform.len() < 2 {
        return String::new();
    }
    let mut t = Table::new(
        std::iter::once("engine".to_string())
            .chain(uniform.iter().map(|(_, r)| label_n(r.n)))
            .chain([format!("{} ÷ {}", label_n(last.1.n), label_n(first.1.n))]),
    );
    type Pick = fn(&InputResult, &str) -> Option<f64>;
    let kinds: [(&str, Pick); 2] = [("wall", med_seconds), ("CPU", med_cpu)];
    for (kind, pick) in kinds {
        for e in run.engines {
            let ns: Vec<Option<f64>> = uniform
                .iter()
                .map(|(_, r)| pick(r, e.key).map(|t| t * 1e9 / r.n as f64))
                .collect();
            let mut row = vec![format!("{} ({kind})", e.label)];
            row.extend(ns.iter().map(|v| {
                v.map(|x| format!("{x:.0}"))
                    .unwrap_or_else(|| "failed".into())
            }));
            row.push(
                match (ns.first().copied().flatten(), ns.last().copied().flatten()) {
                    (Some(a), Some(b)) => format!("{:.2}", b / a),
                    _ => "—".into(),
                },
            );
            t.row(row);
        }
    }
    format!(
        "### Linear cost: ns per point on uniform points\n\n{}\n",
        t.render()
    )
}

fn counters_table(run: &Run) -> String {
    let mut t = Table::new([
        "input",
        "index s",
        "hull s",
        "growth s",
        "output s",
        "cells / triangle",
        "cells bounded / triangle",
        "points evaluated / triangle",
        "exact share",
        "engine B/pt",
    ]);
    for (input, r) in run.results {
        let Some(v) = r.samples.get("tingrow").filter(|v| !v.is_empty()) else {
            continue;
        };
        let m = median(v.iter().map(|x| x.seconds).collect());
        let Some(pick) = v
            .iter()
            .min_by(|a, b| (a.seconds - m).abs().total_cmp(&(b.seconds - m).abs()))
        else {
            continue;
        };
        let get = |k: &str| {
            pick.extras
                .iter()
                .find(|(a, _)| a == k)
                .map(|(_, b)| b.clone())
                .unwrap_or_else(|| "?".into())
        };
        let secs = |k: &str| {
            let v = get(k);
            v.parse::<f64>().map(|x| format!("{x:.3}")).unwrap_or(v)
        };
        let share = get("exact_share")
            .parse::<f64>()
            .map(|x| format!("{:.3}%", 100.0 * x))
            .unwrap_or_else(|_| "?".into());
        t.row([
            input.name.clone(),
            secs("index"),
            secs("hull"),
            secs("growth"),
            secs("output"),
            get("cells_per_tri"),
            get("bounded_per_tri"),
            get("evals_per_tri"),
            share,
            get("engine_bytes_per_pt"),
        ]);
    }
    format!(
        "### tingrow's own counters (the run with the median time)\n\n{}",
        t.render()
    )
}

/// Replaces (or appends) this section in `path`, leaving the rest of the file as it was.
pub fn write_section(path: &Path, section: &str, shapes: bool) -> std::io::Result<()> {
    let (start, end) = markers(shapes);
    write_marked(path, section, start, end)
}

/// Replaces the part of `path` from `start` to `end` (markers included) by `section`, or
/// appends `section` if the markers are missing; the rest of the file is left as it was. The
/// new file is written to a temporary name in the same folder and renamed into place.
pub fn write_marked(path: &Path, section: &str, start: &str, end: &str) -> std::io::Result<()> {
    let old = match std::fs::read_to_string(path) {
        Ok(s) => s,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => "# Benchmarks\n".to_string(),
        Err(e) => return Err(e),
    };
    let section = section.trim_end();
    let new = match (old.find(start), old.find(end)) {
        (Some(a), Some(b)) if b > a => format!("{}{}{}", &old[..a], section, &old[b + end.len()..]),
        _ => format!("{}\n\n{}\n", old.trim_end(), section),
    };
    let tmp = path.with_extension(format!("md.tmp-{}", std::process::id()));
    std::fs::write(&tmp, new)?;
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locked_versions_come_from_the_lock_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let spade = locked_version(&root, "spade");
        assert!(spade.starts_with("2."), "{spade}");
        assert_eq!(locked_version(&root, "no-such-crate"), "?");
    }

    #[test]
    fn write_section_replaces_only_its_own_part() {
        let dir = std::env::temp_dir().join(format!("tingrow-bench-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("B.md");
        std::fs::write(
            &path,
            "# Benchmarks\n\nintro\n\n<!-- bench-python:start -->\npy\n<!-- bench-python:end -->\n",
        )
        .unwrap();
        write_section(&path, &format!("{START}\nfirst\n{END}\n"), false).unwrap();
        write_section(&path, &format!("{START}\nsecond\n{END}\n"), false).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("intro") && text.contains("<!-- bench-python:start -->\npy\n"));
        assert!(text.contains("second") && !text.contains("first"));
        assert_eq!(text.matches(START).count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
