//! Prints what `read_points` finds in a point file: `cargo run -p tingrow-io --example read_info -- FILE`.
fn main() {
    let path = std::env::args().nth(1).expect("usage: read_info FILE");
    match tingrow_io::read_points(path.as_ref(), &tingrow_io::ReadOptions::default()) {
        Ok(c) => println!(
            "{} points, bbox {:?}, z {:?}, classes: {}, crs: {}",
            c.len(),
            c.bbox(),
            c.z_range(),
            c.classification.is_some(),
            c.crs.map(|c| c.to_string()).unwrap_or_default()
        ),
        Err(e) => {
            eprintln!("{} ({})", e, e.kind());
            std::process::exit(1);
        }
    }
}
