use std::collections::BTreeSet;
fn canon(t: &tingrow::Triangulation) -> BTreeSet<[u32; 3]> {
    t.triangle_iter()
        .map(|mut x| {
            let m = (0..3).min_by_key(|&k| x[k]).unwrap();
            x.rotate_left(m);
            x
        })
        .collect()
}
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20000);
    let pts = tingrow_gen::uniform(n, 1);
    let single = tingrow::triangulate(&pts).unwrap();
    let par = tingrow::Triangulation::builder()
        .threads(2)
        .tiles_per_thread(4)
        .build(&pts)
        .unwrap();
    println!("par valid: {}", tingrow::check_flat(&pts, &par.triangles));
    let (a, b) = (canon(&single), canon(&par));
    let extra: Vec<_> = b.difference(&a).collect();
    let missing: Vec<_> = a.difference(&b).collect();
    println!(
        "extra {} missing {} ; {:?} {:?}",
        extra.len(),
        missing.len(),
        &extra[..extra.len().min(3)],
        &missing[..missing.len().min(3)]
    );
    for t in extra.iter().take(5) {
        let [a, b, c] = t.map(|v| pts[v as usize]);
        let inside: Vec<usize> = (0..pts.len())
            .filter(|&i| tingrow::predicates::incircle(a, b, c, pts[i]) > 0.0)
            .collect();
        let (cx, cy, r) = circ(a, b, c);
        println!(
            "{:?} center ({cx}, {cy}) r {r}; inside: {:?}",
            t,
            inside
                .iter()
                .map(|&i| (i, pts[i], ((pts[i][0] - cx).hypot(pts[i][1] - cy))))
                .collect::<Vec<_>>()
        );
    }
}
fn circ(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> (f64, f64, f64) {
    let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
    let d = 2.0 * (bx * cy - by * cx);
    let ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d;
    let uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d;
    (a[0] + ux, a[1] + uy, ux.hypot(uy))
}
