//! `tingrow experiment`: the paper's Table 1 (You, Tang & Song 2016) measured on this machine.
//! For each n it runs the paper's algorithms A, B and C and the production engine on the same
//! points, reports the triangle count, the longest pending-edge list k and the time of each,
//! and Rate = t(C)/t(A). Every result is validated exactly and compared across algorithms
//! (untimed); nothing is tuned towards the paper's numbers.

use std::path::PathBuf;
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde_json::json;
use tingrow::{Algorithm, Triangulation};

use crate::context::{thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load_inputs, PointOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow experiment                                  n = 5000, 10000, 15000, 20000 uniform points
  tingrow experiment --n 1000,2000 --repeat 5 --format csv
  tingrow experiment --input tile.laz --n 10000,20000 (random subsets of a real point cloud)
  tingrow experiment --format json > table1.json

Columns: n, triangles, k (the longest pending-edge list) and time t of the paper's algorithms
A, B and C, Rate = t(C)/t(A) as in the paper's Table 1, and the time of the production engine
(growth). Times are medians of --repeat runs of the triangulation call, in milliseconds.
The CSV header is exactly: n,n_tri,k_a,t_a_ms,k_b,t_b_ms,k_c,t_c_ms,rate,t_fast_ms";

/// Options of `experiment`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point counts, comma-separated.
    #[arg(
        long,
        value_name = "N,...",
        value_delimiter = ',',
        default_value = "5000,10000,15000,20000"
    )]
    pub n: Vec<usize>,

    /// Take random subsets of the points of these files (read in this order) instead of generating uniform points.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub input: Vec<PathBuf>,

    #[command(flatten)]
    pub points: PointOptions,

    /// Output table format: markdown, csv, json.
    #[arg(long, value_name = "FORMAT", default_value = "markdown", value_parser = PossibleValuesParser::new(["markdown", "csv", "json"]))]
    pub format: String,

    /// Runs per algorithm and n; the median time is reported.
    #[arg(long, value_name = "R", default_value_t = 1)]
    pub repeat: usize,

    /// Seed of the generated points (or of the subset choice).
    #[arg(long, default_value_t = 2016)]
    pub seed: u64,
}

/// One row of Table 1.
#[derive(Clone, Debug)]
pub struct Row {
    pub n: usize,
    pub n_tri: usize,
    pub k: [u64; 3],
    pub t_ms: [f64; 3],
    pub t_fast_ms: f64,
}

impl Row {
    pub fn rate(&self) -> f64 {
        self.t_ms[2] / self.t_ms[0]
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Sorted, rotation-normalised triangles: equal for equal triangle sets.
fn canonical(triangles: &[u32]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = triangles
        .chunks_exact(3)
        .map(|t| {
            let m = (0..3).min_by_key(|&k| t[k]).expect("3 vertices");
            [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
        })
        .collect();
    v.sort_unstable();
    v
}

/// Runs the experiment on one point set.
pub fn measure(ctx: &Context, points: &[[f64; 2]], repeat: usize) -> Result<Row, CliError> {
    let algorithms = [
        Algorithm::PaperA,
        Algorithm::PaperB,
        Algorithm::PaperC,
        Algorithm::Growth,
    ];
    let mut times = [0.0f64; 4];
    let mut ks = [0u64; 4];
    let mut reference: Option<Vec<[u32; 3]>> = None;
    let mut n_tri = 0;
    for (a, algorithm) in algorithms.iter().enumerate() {
        let mut samples = Vec::with_capacity(repeat);
        for r in 0..repeat {
            if ctx.is_interrupted() {
                return Err(CliError::new("interrupted"));
            }
            let t = Instant::now();
            let tri = Triangulation::builder()
                .algorithm(*algorithm)
                .control(&*ctx.interrupted)
                .build(points)
                .map_err(|e| {
                    CliError::core_at(
                        format_args!("{} on {} points", algorithm.name(), points.len()),
                        e,
                    )
                })?;
            samples.push(t.elapsed().as_secs_f64() * 1e3);
            if r == 0 {
                ks[a] = tri.stats.pending_peak;
                let report = tingrow::check_flat(points, &tri.triangles);
                if !report.is_valid() {
                    return Err(CliError::new(format!(
                        "{} on {} points: {report}",
                        algorithm.name(),
                        points.len()
                    )));
                }
                let c = canonical(&tri.triangles);
                match &reference {
                    None => {
                        n_tri = c.len();
                        reference = Some(c);
                    }
                    Some(first) if *first != c => {
                        return Err(CliError::new(format!(
                            "{} and paper-a made different triangulations of {} points",
                            algorithm.name(),
                            points.len()
                        )))
                    }
                    Some(_) => {}
                }
            }
        }
        times[a] = median(samples);
    }
    Ok(Row {
        n: points.len(),
        n_tri,
        k: [ks[0], ks[1], ks[2]],
        t_ms: [times[0], times[1], times[2]],
        t_fast_ms: times[3],
    })
}

pub const CSV_HEADER: &str = "n,n_tri,k_a,t_a_ms,k_b,t_b_ms,k_c,t_c_ms,rate,t_fast_ms";

pub fn print(rows: &[Row], format: &str, source: &str, repeat: usize, seed: u64) {
    match format {
        "csv" => {
            println!("{CSV_HEADER}");
            for r in rows {
                println!(
                    "{},{},{},{:.3},{},{:.3},{},{:.3},{:.4},{:.3}",
                    r.n,
                    r.n_tri,
                    r.k[0],
                    r.t_ms[0],
                    r.k[1],
                    r.t_ms[1],
                    r.k[2],
                    r.t_ms[2],
                    r.rate(),
                    r.t_fast_ms
                );
            }
        }
        "json" => {
            let value = json!({
                "source": source,
                "repeat": repeat,
                "seed": seed,
                "rows": rows.iter().map(|r| json!({
                    "n": r.n, "n_tri": r.n_tri,
                    "k_a": r.k[0], "t_a_ms": r.t_ms[0],
                    "k_b": r.k[1], "t_b_ms": r.t_ms[1],
                    "k_c": r.k[2], "t_c_ms": r.t_ms[2],
                    "rate": r.rate(), "t_fast_ms": r.t_fast_ms,
                })).collect::<Vec<_>>(),
            });
            println!(
                "{}",
                serde_json::to_string_pretty(&value).expect("JSON of plain values")
            );
        }
        _ => {
            println!("| n | triangles | k (A) | t (A) ms | k (B) | t (B) ms | k (C) | t (C) ms | Rate t(C)/t(A) | growth ms |");
            println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
            for r in rows {
                println!(
                    "| {} | {} | {} | {:.1} | {} | {:.1} | {} | {:.1} | {:.3} | {:.2} |",
                    r.n,
                    r.n_tri,
                    r.k[0],
                    r.t_ms[0],
                    r.k[1],
                    r.t_ms[1],
                    r.k[2],
                    r.t_ms[2],
                    r.rate(),
                    r.t_fast_ms
                );
            }
        }
    }
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    if args.n.is_empty() || args.n.iter().any(|&n| n < 3) {
        return Err(CliError::new("--n: every size must be at least 3"));
    }
    if args.repeat == 0 {
        return Err(CliError::new("--repeat: must be at least 1"));
    }
    let input = match args.input.is_empty() {
        false => Some(load_inputs(ctx, &args.input, &args.points, 0)?),
        true => None,
    };
    let cloud = input.as_ref().map(|i| &i.cloud);
    let source = match &input {
        Some(i) => format!("random subsets of {}", i.label),
        None => format!(
            "uniform random points in the unit square (seed {})",
            args.seed
        ),
    };
    let started = Instant::now();
    let mut rows = Vec::new();
    for &n in &args.n {
        let points: Vec<[f64; 2]> = match &cloud {
            Some(c) => {
                if n > c.len() {
                    return Err(CliError::new(format!(
                        "--n {n}: the point file has only {} points",
                        c.len()
                    )));
                }
                let mut rng = StdRng::seed_from_u64(args.seed ^ n as u64);
                let mut idx = rand::seq::index::sample(&mut rng, c.len(), n).into_vec();
                idx.sort_unstable();
                idx.into_iter().map(|i| c.xy[i]).collect()
            }
            None => tingrow_gen::uniform(n, args.seed ^ n as u64),
        };
        rows.push(measure(ctx, &points, args.repeat)?);
    }
    print(&rows, &args.format, &source, args.repeat, args.seed);
    ctx.summary(&format!(
        "experiment: {} sizes up to {} points, {source}, median of {} runs; every result validated exactly and identical across the four algorithms ({:.1} s)",
        rows.len(),
        thousands(*args.n.iter().max().unwrap_or(&0) as u64),
        args.repeat,
        started.elapsed().as_secs_f64()
    ));
    Ok(0)
}
