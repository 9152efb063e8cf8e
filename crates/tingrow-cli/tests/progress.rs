//! The progress bar appears on a terminal and never in pipes or logs. A pseudo-terminal comes
//! from util-linux `script`; the hidden `TINGROW_PROGRESS_AFTER_MS` threshold makes the bar
//! appear at once instead of after a second, so the test needs no sleeps or slow inputs.

mod common;

use std::process::Command;

use common::{bin, s, tingrow};

fn points(dir: &std::path::Path) -> std::path::PathBuf {
    // 400k points: several progress callbacks in reading (per 262k points) and growth (per 65k triangles).
    let p = dir.join("pts.laz");
    tingrow(&["generate", "-o", s(&p), "--n", "400000", "-q"]).ok();
    p
}

#[test]
fn bar_is_drawn_on_a_terminal() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = points(dir.path());
    let out = dir.path().join("tin.ply");
    let cmd = format!(
        "{} triangulate {} -o {}",
        bin().display(),
        input.display(),
        out.display()
    );
    let run = Command::new("script")
        .args(["-q", "-e", "-c", &cmd, "/dev/null"])
        .env("TINGROW_PROGRESS_AFTER_MS", "0")
        .output()
        .expect("util-linux `script` provides the pseudo-terminal");
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{text}");
    assert!(
        text.contains("triangulating") && text.contains('%'),
        "no progress bar on the terminal:\n{text:?}"
    );
    assert!(text.contains("tingrow: "), "the summary is there too");
    assert!(out.is_file());
}

#[test]
fn no_bar_in_pipes_even_with_a_zero_threshold() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = points(dir.path());
    let out = dir.path().join("tin.ply");
    let run = Command::new(bin())
        .args(["triangulate", s(&input), "-o", s(&out)])
        .env("TINGROW_PROGRESS_AFTER_MS", "0")
        .output()
        .expect("run");
    assert!(run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(
        !err.contains('\r') && !err.contains('\u{1b}') && !err.contains('%'),
        "control characters in a pipe: {err:?}"
    );
}

#[test]
fn no_bar_on_a_terminal_for_short_work_or_quiet() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = points(dir.path());
    let out = dir.path().join("tin.ply");
    for (threshold, quiet) in [("600000", ""), ("0", " -q")] {
        let cmd = format!(
            "{} triangulate {} -o {}{quiet}",
            bin().display(),
            input.display(),
            out.display()
        );
        let run = Command::new("script")
            .args(["-q", "-e", "-c", &cmd, "/dev/null"])
            .env("TINGROW_PROGRESS_AFTER_MS", threshold)
            .output()
            .expect("script");
        let text = String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{text}");
        assert!(
            !text.contains("triangulating"),
            "threshold {threshold}{quiet}: unexpected bar:\n{text:?}"
        );
    }
}
