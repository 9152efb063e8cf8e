//! The `tingrow` binary: parses the command line, runs one command, and turns every failure
//! into one line on stderr and a non-zero exit code (never a panic backtrace). Each command
//! lives in its own module under `commands/`.

mod breaklines;
mod commands;
mod context;
mod error;
mod input;
mod options;
mod progress;
mod render;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::Parser;

use crate::commands::Command;
use crate::context::Context;

const AFTER_HELP: &str = "\
Examples:
  tingrow demo --out demo-out                      triangulate the bundled LiDAR sample, render it
  tingrow triangulate tile.laz -o tin.ply          all points, binary PLY with double coordinates
  tingrow triangulate tile.laz --class 2 -o dtm.geojson --max-edge 5
  tingrow dem tile.laz --class 2 --resolution 0.5 -o dtm.tif    DEM GeoTIFF (linear; --method natural|nearest)
  tingrow check tile.laz tin.ply                   exit 0 only for a Delaunay triangulation
  tingrow render tin.ply -o tin.png                hillshade + colour by z, legend, scale bar
  tingrow experiment --format markdown             the paper's Table 1 on this machine

Exit codes: 0 success, 1 error (bad input, unwritable output, ...), 2 usage error,
3 `check` found the mesh is not a Delaunay triangulation, 70 internal error.";

/// Exact Delaunay TINs from point clouds (LAS/LAZ, CSV, PLY), by priority-point triangulation growth.
#[derive(Parser)]
#[command(
    name = "tingrow",
    version,
    about = "Exact Delaunay TINs from point clouds (LAS/LAZ, CSV, PLY), by priority-point triangulation growth.",
    after_help = AFTER_HELP,
    propagate_version = true
)]
struct Cli {
    /// No summary on stderr (errors are still reported).
    #[arg(short, long, global = true)]
    quiet: bool,

    #[command(subcommand)]
    command: Command,
}

/// The last panic's message, recorded by the hook instead of printed.
static PANIC_MESSAGE: Mutex<Option<String>> = Mutex::new(None);

fn main() -> ExitCode {
    // Panics are either contained (decoders of corrupt files) or bugs reported as one line.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut slot) = PANIC_MESSAGE.lock() {
            *slot = Some(format!("{msg}{place}"));
        }
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let ctx = Context::new(cli.quiet);
    let outcome = catch_unwind(AssertUnwindSafe(|| cli.command.run(&ctx)));
    match outcome {
        Ok(Ok(code)) => ExitCode::from(code),
        Ok(Err(e)) => {
            eprintln!("tingrow: error: {}", e.message);
            ExitCode::from(e.code)
        }
        Err(_) => {
            let msg = PANIC_MESSAGE
                .lock()
                .ok()
                .and_then(|m| m.clone())
                .unwrap_or_default();
            eprintln!("tingrow: internal error: {msg} (this is a bug; please report it)");
            ExitCode::from(error::EXIT_INTERNAL)
        }
    }
}
