//! Shared helpers of the end-to-end tests: run the real `tingrow` binary, find the repository's
//! sample data (a missing sample fails the test), and the project's Python for interop checks.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

/// A file of the repository's `data/` folder; panics (fails the test) when it is missing.
pub fn sample(rel: &str) -> PathBuf {
    let p = workspace().join("data").join(rel);
    assert!(p.is_file(), "missing test fixture {}", p.display());
    p
}

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_tingrow"))
}

/// Result of one run.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    fn from(out: Output) -> Run {
        Run {
            code: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }

    /// Asserts success and returns self.
    pub fn ok(self) -> Run {
        assert_eq!(
            self.code, 0,
            "expected success\nstdout:\n{}\nstderr:\n{}",
            self.stdout, self.stderr
        );
        self
    }

    /// Asserts a clean failure: exit code 1, exactly one stderr line starting with
    /// `tingrow: error:` that contains `needle`, and no panic.
    pub fn fails_with(self, needle: &str) -> Run {
        assert_eq!(
            self.code, 1,
            "expected exit 1\nstdout:\n{}\nstderr:\n{}",
            self.stdout, self.stderr
        );
        let lines: Vec<&str> = self.stderr.lines().collect();
        assert_eq!(
            lines.len(),
            1,
            "expected one stderr line, got:\n{}",
            self.stderr
        );
        assert!(lines[0].starts_with("tingrow: error: "), "{}", lines[0]);
        assert!(
            lines[0].contains(needle),
            "expected {needle:?} in: {}",
            lines[0]
        );
        assert!(
            !self.stderr.contains("panicked") && !self.stderr.contains("internal error"),
            "{}",
            self.stderr
        );
        self
    }
}

pub fn tingrow(args: &[&str]) -> Run {
    Run::from(
        Command::new(bin())
            .args(args)
            .output()
            .expect("run tingrow"),
    )
}

/// Runs a command with `--stats json -q` added, which must succeed; its statistics.
pub fn stats_json(args: &[&str]) -> serde_json::Value {
    let args: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--stats", "json", "-q"])
        .collect();
    let run = tingrow(&args).ok();
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("--stats json is not JSON ({e}):\n{}", run.stdout))
}

pub fn tingrow_in(dir: &Path, args: &[&str]) -> Run {
    Run::from(
        Command::new(bin())
            .current_dir(dir)
            .args(args)
            .output()
            .expect("run tingrow"),
    )
}

pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Files in `dir` (names), sorted: to assert that nothing partial was left behind.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The project's Python (`.venv/bin/python`), created with `scripts/venv.sh` when missing
/// (once per test binary, whatever the number of test threads).
pub fn python() -> PathBuf {
    static PYTHON: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PYTHON.get_or_init(make_python).clone()
}

fn make_python() -> PathBuf {
    let root = workspace();
    let py = root.join(".venv/bin/python");
    let ready = py.is_file()
        && Command::new(&py)
            .args([
                "-c",
                "import laspy, lazrs, plyfile, trimesh, shapely, triangle",
            ])
            .status()
            .is_ok_and(|s| s.success());
    if !ready {
        let status = Command::new("bash")
            .arg(root.join("scripts/venv.sh"))
            .current_dir(&root)
            .status()
            .expect("run scripts/venv.sh");
        assert!(status.success(), "scripts/venv.sh failed");
    }
    assert!(py.is_file(), "no {} after scripts/venv.sh", py.display());
    py
}

/// Runs an interop checker script of tests/interop/ with the project's Python; asserts success.
pub fn interop(script: &str, args: &[&str]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/interop")
        .join(script);
    let out = Command::new(python())
        .arg(&path)
        .args(args)
        .output()
        .expect("run python");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{script} {args:?} failed\nstdout:\n{stdout}\nstderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}
