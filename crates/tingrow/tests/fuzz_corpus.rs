//! Replays the committed fuzz corpus through the fuzz target's own check
//! (`tingrow_testkit::fuzz_case::check_bytes`, the file `fuzz/fuzz_targets/triangulate.rs` includes):
//! every input that ever crashed the target (`fuzz/regressions/`, named after the bug) and a
//! corpus minimised with `cargo fuzz cmin` (`fuzz/corpus-min/`, a few hundred small inputs that
//! keep the coverage of long fuzz runs). So `make test` fails when an earlier crash comes back,
//! without nightly or cargo-fuzz. `fuzz/seeds/` are replayed by `tests/fuzz_bytes.rs`.

use std::path::{Path, PathBuf};
use tingrow_testkit::fuzz_case;

/// The files of `fuzz/<dir>`, sorted; panics (fails) if the folder is missing or has fewer
/// than `at_least` files: a missing corpus never passes silently.
fn inputs(dir: &str, at_least: usize) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(
        files.len() >= at_least,
        "{}: {} files, expected at least {at_least}",
        dir.display(),
        files.len()
    );
    files
}

/// Runs the fuzz check on each file, naming the file when it fails.
fn replay(files: &[PathBuf]) {
    for path in files {
        let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if let Err(cause) = std::panic::catch_unwind(|| fuzz_case::check_bytes(&data)) {
            let msg = cause
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| cause.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("fuzz input {} fails the fuzz check: {msg}", path.display());
        }
    }
}

#[test]
fn every_earlier_crash_passes_the_fuzz_check() {
    replay(&inputs("regressions", 8));
}

#[test]
fn the_minimised_corpus_passes_the_fuzz_check() {
    replay(&inputs("corpus-min", 50));
}
