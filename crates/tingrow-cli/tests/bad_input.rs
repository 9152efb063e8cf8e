//! Bad input, one test each: a one-line message naming the problem, exit code 1, no panic,
//! and no output file (not even a partial or temporary one).

mod common;

use std::path::{Path, PathBuf};

use common::{listing, s, sample, tingrow};

/// A fresh folder with an `out/` subfolder that must stay empty.
fn setup() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    (dir, out)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

/// Triangulates `input` into out/tin.ply, expecting failure with `needle`, and an empty out/.
fn rejects(input: &Path, out: &Path, needle: &str) {
    let target = out.join("tin.ply");
    tingrow(&["triangulate", s(input), "-o", s(&target)]).fails_with(needle);
    assert!(listing(out).is_empty(), "left behind: {:?}", listing(out));
}

/// A LAS file of `n` generated points (written by the tool itself).
fn las_file(dir: &Path, name: &str, n: usize) -> PathBuf {
    let p = dir.join(name);
    tingrow(&["generate", "-o", s(&p), "--n", &n.to_string(), "-q"]).ok();
    p
}

#[test]
fn missing_file() {
    let (dir, out) = setup();
    let missing = dir.path().join("nope.laz");
    rejects(&missing, &out, "nope.laz: no such file");
}

#[test]
fn unknown_input_extension() {
    let (dir, out) = setup();
    let p = write(dir.path(), "points.dat", "0 0 0\n1 0 0\n0 1 0\n");
    rejects(&p, &out, "unknown file extension '.dat'");
}

#[test]
fn unknown_output_extension() {
    let (_dir, out) = setup();
    let target = out.join("tin.xyz2");
    tingrow(&[
        "triangulate",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "-o",
        s(&target),
    ])
    .fails_with("unknown output extension '.xyz2'");
    assert!(listing(&out).is_empty());
}

#[test]
fn truncated_las() {
    let (dir, out) = setup();
    let las = las_file(dir.path(), "full.las", 5000);
    let bytes = std::fs::read(&las).expect("read");
    let cut = write_bytes(dir.path(), "cut.las", &bytes[..bytes.len() / 2]);
    rejects(&cut, &out, "announces 5000 points");
}

#[test]
fn truncated_laz() {
    let (dir, out) = setup();
    let laz = las_file(dir.path(), "full.laz", 20_000);
    let bytes = std::fs::read(&laz).expect("read");
    let cut = write_bytes(dir.path(), "cut.laz", &bytes[..bytes.len() * 2 / 3]);
    let target = out.join("tin.ply");
    tingrow(&["triangulate", s(&cut), "-o", s(&target)]).fails_with("cut.laz: the file ends early");
    assert!(listing(&out).is_empty());
}

#[test]
fn las_with_bad_signature() {
    let (dir, out) = setup();
    let las = las_file(dir.path(), "full.las", 100);
    let mut bytes = std::fs::read(&las).expect("read");
    bytes[..4].copy_from_slice(b"XXXX");
    let bad = write_bytes(dir.path(), "bad.las", &bytes);
    rejects(&bad, &out, "not a LAS file");
}

#[test]
fn las_points_outside_the_header_bounding_box() {
    // Shrink the header's max x (offset 179 in every LAS 1.x header): the points now lie
    // outside it, which is how silently corrupt point data shows.
    let (dir, out) = setup();
    let las = las_file(dir.path(), "full.las", 1000);
    let mut bytes = std::fs::read(&las).expect("read");
    let max_x = f64::from_le_bytes(bytes[179..187].try_into().expect("8 bytes"));
    bytes[179..187].copy_from_slice(&(max_x - 100.0).to_le_bytes());
    let bad = write_bytes(dir.path(), "bad.las", &bytes);
    rejects(&bad, &out, "outside the header's bounding box");
}

#[test]
fn corrupt_laz_chunks_never_panic_and_never_leave_output() {
    // Overwrite a stretch of compressed point data at several places. The LAZ decoder has
    // panicked or decoded garbage on such input; either must end in a one-line error (or, if
    // the damage hit only attributes we do not check, a valid run) and never in a panic.
    let (dir, out) = setup();
    let laz = las_file(dir.path(), "full.laz", 30_000);
    let bytes = std::fs::read(&laz).expect("read");
    let header_end = 1200; // past the header and VLRs
    let mut failures = 0;
    for k in 1..=8 {
        let mut b = bytes.clone();
        let at = header_end + (b.len() - header_end) * k / 10;
        for (i, byte) in b[at..at + 64].iter_mut().enumerate() {
            *byte ^= 0x5a ^ (i as u8);
        }
        let bad = write_bytes(dir.path(), &format!("bad{k}.laz"), &b);
        let target = out.join(format!("tin{k}.ply"));
        let run = tingrow(&["triangulate", s(&bad), "-o", s(&target), "-q"]);
        assert!(
            !run.stderr.contains("panicked") && !run.stderr.contains("internal error"),
            "{}",
            run.stderr
        );
        if run.code != 0 {
            failures += 1;
            run.fails_with(&format!("bad{k}.laz"));
            assert!(!target.exists());
        }
    }
    assert!(
        failures >= 6,
        "only {failures} of 8 corruptions were detected"
    );
    assert!(
        listing(&out).iter().all(|n| !n.starts_with('.')),
        "temporary files left: {:?}",
        listing(&out)
    );
}

#[test]
fn truncated_binary_ply() {
    let (dir, out) = setup();
    let ply = dir.path().join("mesh.ply");
    tingrow(&[
        "triangulate",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "-o",
        s(&ply),
        "-q",
    ])
    .ok();
    let bytes = std::fs::read(&ply).expect("read");
    let header_len = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("header")
        + 11;
    // Cut in the vertices: the header promises more records than the bytes can hold.
    let cut = write_bytes(dir.path(), "cut.ply", &bytes[..header_len + 100]);
    rejects(
        &cut,
        &out,
        "cut.ply: the header announces 867 'vertex' records, more than the file can hold",
    );
    // Cut in the faces: reading it as a mesh runs into the end (as points it is complete).
    let vertex_bytes = 867 * 24;
    let cut = write_bytes(
        dir.path(),
        "cut2.ply",
        &bytes[..header_len + vertex_bytes + 100],
    );
    tingrow(&["render", s(&cut), "-o", s(&out.join("tin.png"))])
        .fails_with("cut2.ply: face 7: the file ends inside the 'face' element");
    assert!(listing(&out).is_empty());
}

#[test]
fn corrupt_ply_header() {
    let (dir, out) = setup();
    let p = write(dir.path(), "bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty wrongtype y\nend_header\n");
    rejects(&p, &out, "bad property line");
    let p = write(
        dir.path(),
        "notply.ply",
        "solid ascii\nfacet normal 0 0 1\n",
    );
    rejects(&p, &out, "not a PLY file");
}

#[test]
fn ascii_ply_with_non_numeric_value() {
    let (dir, out) = setup();
    let p = write(
        dir.path(),
        "bad.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nend_header\n0 0\n1 zero\n0 1\n",
    );
    rejects(&p, &out, "bad.ply: line 8: 'zero' for 'y' is not a number");
}

#[test]
fn csv_with_non_numeric_value_names_the_line() {
    let (dir, out) = setup();
    let p = write(
        dir.path(),
        "pts.csv",
        "x,y,z\n0,0,1\n1,0,2\n0,abc,3\n1,1,4\n",
    );
    rejects(
        &p,
        &out,
        "pts.csv: line 4: 'abc' in column 2 (y) is not a number",
    );
}

#[test]
fn csv_with_missing_value_names_the_line() {
    let (dir, out) = setup();
    let p = write(dir.path(), "pts.csv", "x,y,z\n0,0,1\n1,0,2\n0,1\n1,1,4\n");
    rejects(&p, &out, "pts.csv: line 4: missing value for column 3 (z)");
    let p = write(dir.path(), "empty_field.csv", "x,y,z\n0,0,1\n1,,2\n0,1,3\n");
    rejects(
        &p,
        &out,
        "empty_field.csv: line 3: missing value in column 2 (y)",
    );
}

#[test]
fn nan_coordinate() {
    let (dir, out) = setup();
    let p = write(dir.path(), "nan.xyz", "0 0 0\n1 0 0\nnan 1 0\n1 1 1\n");
    rejects(
        &p,
        &out,
        "nan.xyz: line 3: 'nan' in column 1 is not a finite number",
    );
    let p = write(dir.path(), "inf.csv", "x,y\n0,0\n1,0\n0,inf\n");
    rejects(
        &p,
        &out,
        "inf.csv: line 4: 'inf' in column 2 (y) is not a finite number",
    );
}

#[test]
fn fewer_than_three_distinct_points() {
    let (dir, out) = setup();
    let p = write(dir.path(), "two.csv", "x,y\n0,0\n1,1\n1,1\n0,0\n");
    rejects(
        &p,
        &out,
        "two.csv: a triangulation needs at least 3 distinct points, got 2",
    );
}

#[test]
fn all_collinear() {
    let (dir, out) = setup();
    let p = write(dir.path(), "line.csv", "x,y\n0,0\n1,1\n2,2\n3,3\n");
    rejects(&p, &out, "line.csv: all 4 distinct points lie on one line");
}

#[test]
fn output_in_a_missing_folder() {
    let (dir, _out) = setup();
    let target = dir.path().join("no/such/dir/tin.ply");
    tingrow(&[
        "triangulate",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "-o",
        s(&target),
    ])
    .fails_with("does not exist");
    assert!(!dir.path().join("no").exists());
}

#[test]
fn output_under_a_regular_file() {
    let (dir, _out) = setup();
    let file = write(dir.path(), "afile", "x");
    let target = file.join("tin.ply");
    tingrow(&[
        "triangulate",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "-o",
        s(&target),
    ])
    .fails_with("is a file, not a folder");
    assert_eq!(std::fs::read_to_string(&file).expect("read"), "x");
}

#[test]
fn class_filter_on_a_file_without_classes() {
    let (_dir, out) = setup();
    let target = out.join("tin.ply");
    tingrow(&[
        "triangulate",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "--class",
        "2",
        "-o",
        s(&target),
    ])
    .fails_with("a class filter was given but the file has no classification");
}

#[test]
fn render_and_check_reject_bad_files_too() {
    let (dir, out) = setup();
    let p = write(dir.path(), "broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    tingrow(&["render", s(&p), "-o", s(&out.join("x.png"))]).fails_with("broken.off");
    tingrow(&[
        "check",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        s(&p),
    ])
    .fails_with("broken.off");
    tingrow(&[
        "render",
        s(&sample("delaunator_fixtures/ukraine.csv")),
        "-o",
        s(&out.join("x.gif")),
    ])
    .fails_with("unknown picture extension '.gif'");
    assert!(listing(&out).is_empty());
}

fn write_bytes(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}
