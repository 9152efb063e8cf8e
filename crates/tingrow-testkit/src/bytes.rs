//! Decoding arbitrary bytes into small point sets with degenerate structure.
//!
//! The cargo-fuzz target of the core (`fuzz/fuzz_targets/triangulate.rs`) feeds the fuzzer's
//! bytes through [`decode`]; the regression tests of the core keep the decoded points of every
//! crash it found. The format is a byte-code, so that mutating a byte changes the set locally
//! and most byte strings decode to interesting sets:
//!
//! * byte 0, the header: bits 0–1 pick the duplicate policy (`first`, `last`, `highest`,
//!   `lowest`), bits 2–4 the scale (see [`Scale`]), bits 5–6 the coordinate unit (integers,
//!   wide integers, 1/256ths, sevenths — the last are inexact, so nearly degenerate);
//! * byte 1: the algorithm, `growth`, `paper-a`, `-b`, `-c` for byte values 0, 1, 2, 3 mod 4
//!   (sets of more than 64 points always use `growth`: the paper's algorithms are brute force);
//! * then records, each an op byte and its operands: a point; an exact copy of an earlier
//!   point; a collinear run from the last point; a small grid block; a subset of an exactly
//!   cocircular integer circle; a copy of an earlier point with its zeros negated (`-0.0` is
//!   an exact duplicate of `0.0`); a non-finite point (rare). The op byte's top bits give the
//!   z value of the points it makes (four levels, so z ties are common).
//!
//! Everything is deterministic and bounded: at most [`MAX_POINTS`] points.

/// Most points a decoded case has (keeps a fuzz iteration fast).
pub const MAX_POINTS: usize = 400;

/// How the decoded integer coordinates are finally scaled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// As decoded.
    None,
    /// Times `2^−1000` (≈ 1e−301), exact.
    Tiny,
    /// Times `2^+990` (≈ 1e+298), exact.
    Huge,
    /// Times `1e−300`, rounded (the geometry changes slightly).
    TinyRounded,
    /// Times `1e+300`, rounded.
    HugeRounded,
    /// Times `2^−1066`: subnormal coordinates, exact for small integers.
    Subnormal,
    /// Millimetres at a LiDAR-like offset: `85 000 + x·0.001`, `447 000 + y·0.001`.
    LidarOffset,
    /// Each point's coordinates times its own power of two `2^(−45·k)`, `k < 8`: spreads up to
    /// 315 bits, across the supported limit of 300 (so some cases must be refused).
    Mixed,
}

impl Scale {
    fn from_bits(b: u8) -> Scale {
        match b & 7 {
            0 => Scale::None,
            1 => Scale::Tiny,
            2 => Scale::Huge,
            3 => Scale::TinyRounded,
            4 => Scale::HugeRounded,
            5 => Scale::Subnormal,
            6 => Scale::LidarOffset,
            _ => Scale::Mixed,
        }
    }
}

/// One decoded case.
#[derive(Clone, Debug, PartialEq)]
pub struct FuzzCase {
    /// The points (may contain duplicates, `-0.0`, and rarely NaN or infinity).
    pub points: Vec<[f64; 2]>,
    /// One z per point, from four levels.
    pub z: Vec<f64>,
    /// Duplicate policy as an index into `first, last, highest, lowest`.
    pub policy: usize,
    /// Algorithm as an index into `growth, paper-a, paper-b, paper-c`.
    pub algorithm: usize,
    /// The scale that was applied.
    pub scale: Scale,
}

/// Radii with many integer points on their circle.
const RADII: [i64; 6] = [5, 25, 65, 85, 125, 5];

fn pow2(v: f64, e: i32) -> f64 {
    let (mut v, mut e) = (v, e);
    while e != 0 {
        let s = e.clamp(-500, 500);
        v *= 2f64.powi(s);
        e -= s;
    }
    v
}

/// Decodes `data` into a case. Never panics; any byte string is a valid encoding.
pub fn decode(data: &[u8]) -> FuzzCase {
    let mut it = data.iter().copied();
    let header = it.next().unwrap_or(0);
    let algo_byte = it.next().unwrap_or(0);
    let policy = (header & 3) as usize;
    let scale = Scale::from_bits(header >> 2);
    let unit_mode = (header >> 5) & 3;
    // Integer lattice coordinates (as i64) first; the unit and scale are applied at the end.
    let mut ints: Vec<([i64; 2], u8)> = Vec::new(); // (coordinates, exponent group for Mixed)
    let mut z: Vec<f64> = Vec::new();
    let mut special: Vec<(usize, [f64; 2])> = Vec::new(); // points replaced at the end
    let coord = |b: u8| -> i64 {
        if unit_mode == 1 {
            (b as i8) as i64 * 37
        } else {
            (b as i8) as i64 >> 3
        }
    };
    while ints.len() < MAX_POINTS {
        let Some(op) = it.next() else { break };
        let zval = ((op >> 6) & 3) as f64;
        let group = (op >> 3) & 7;
        let last = ints.last().map(|p| p.0).unwrap_or([0, 0]);
        let push = |p: [i64; 2], ints: &mut Vec<([i64; 2], u8)>, z: &mut Vec<f64>| {
            if ints.len() < MAX_POINTS {
                ints.push((p, group));
                z.push(zval);
            }
        };
        match op & 7 {
            0..=2 => {
                let (Some(x), Some(y)) = (it.next(), it.next()) else {
                    break;
                };
                push([coord(x), coord(y)], &mut ints, &mut z);
            }
            3 => {
                let Some(k) = it.next() else { break };
                if !ints.is_empty() {
                    let p = ints[k as usize % ints.len()].0;
                    push(p, &mut ints, &mut z);
                }
            }
            4 => {
                let (Some(d), Some(c)) = (it.next(), it.next()) else {
                    break;
                };
                let (dx, dy) = (((d & 15) as i64) - 8, ((d >> 4) as i64) - 8);
                for k in 1..=(c % 16) as i64 + 1 {
                    push([last[0] + k * dx, last[1] + k * dy], &mut ints, &mut z);
                }
            }
            5 => {
                let Some(wh) = it.next() else { break };
                let (w, h) = ((wh & 7) as i64 + 1, ((wh >> 3) & 7) as i64 + 1);
                for j in 0..h {
                    for i in 0..w {
                        push([last[0] + i, last[1] + j], &mut ints, &mut z);
                    }
                }
            }
            6 => {
                let (Some(r), Some(mask)) = (it.next(), it.next()) else {
                    break;
                };
                let radius = RADII[r as usize % RADII.len()];
                let mut k = 0usize;
                for x in -radius..=radius {
                    let y2 = radius * radius - x * x;
                    let y = (y2 as f64).sqrt().round() as i64;
                    if y * y != y2 {
                        continue;
                    }
                    for yy in if y == 0 { vec![0] } else { vec![y, -y] } {
                        if mask & (1 << (k % 8)) != 0 {
                            push([last[0] + x, last[1] + yy], &mut ints, &mut z);
                        }
                        k += 1;
                    }
                }
                if mask == 0xff {
                    push(last, &mut ints, &mut z); // the centre
                }
            }
            _ => {
                let Some(k) = it.next() else { break };
                if ints.is_empty() {
                    continue;
                }
                let src = k as usize % ints.len();
                let p = ints[src].0;
                let at = ints.len();
                push(p, &mut ints, &mut z);
                // Rarely a non-finite point; otherwise a signed-zero copy of `src`.
                let v = match k % 61 {
                    0 => [f64::NAN, 0.0],
                    1 => [0.0, f64::INFINITY],
                    2 => [f64::NEG_INFINITY, 1.0],
                    _ => [-0.0, -0.0], // marker: negate zeros of the copy
                };
                if at < ints.len() {
                    special.push((at, v));
                }
            }
        }
    }
    let unit = |v: i64| -> f64 {
        match unit_mode {
            2 => v as f64 / 256.0,
            3 => v as f64 / 7.0,
            _ => v as f64,
        }
    };
    let mut points: Vec<[f64; 2]> = ints
        .iter()
        .map(|&(p, group)| {
            let (x, y) = (unit(p[0]), unit(p[1]));
            match scale {
                Scale::None => [x, y],
                Scale::Tiny => [pow2(x, -1000), pow2(y, -1000)],
                Scale::Huge => [pow2(x, 990), pow2(y, 990)],
                Scale::TinyRounded => [x * 1e-300, y * 1e-300],
                Scale::HugeRounded => [x * 1e300, y * 1e300],
                Scale::Subnormal => [pow2(x, -1066), pow2(y, -1066)],
                Scale::LidarOffset => [85_000.0 + x * 0.001, 447_000.0 + y * 0.001],
                Scale::Mixed => {
                    let e = -45 * group as i32;
                    [pow2(x, e), pow2(y, e)]
                }
            }
        })
        .collect();
    for (at, v) in special {
        if v[0].is_nan() || v[0].is_infinite() || v[1].is_infinite() {
            points[at] = v;
        } else {
            let neg = |c: f64| if c == 0.0 { -0.0 } else { c };
            points[at] = [neg(points[at][0]), neg(points[at][1])];
        }
    }
    let paper_ok = points.len() <= 64;
    // Every algorithm equally often (the paper's only on sets they finish quickly). `% 4` keeps
    // the meaning of the bytes 5, 6, 7 (mod 8) that chose paper-a, -b, -c before it was even.
    let algorithm = if paper_ok {
        (algo_byte % 4) as usize
    } else {
        0
    };
    FuzzCase {
        points,
        z,
        policy,
        algorithm,
        scale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoding_is_total_and_bounded() {
        assert!(decode(&[]).points.is_empty());
        let mut data: Vec<u8> = (0..=255u8).collect();
        data.extend((0..=255u8).rev());
        for cut in 0..data.len() {
            let case = decode(&data[cut..]);
            assert!(case.points.len() <= MAX_POINTS);
            assert_eq!(case.points.len(), case.z.len());
            assert!(case.policy < 4 && case.algorithm < 4);
        }
    }

    #[test]
    fn records_make_the_documented_structures() {
        // header 0: first, no scale, integer unit; the point (8, 0), a copy of it, and a run of
        // 3 from the last point along +x (0x89: dx = 9 − 8, dy = 8 − 8; count 2 + 1).
        let case = decode(&[0, 0, 0, 8 << 3, 0, 3, 0, 4, 0x89, 2]);
        assert_eq!(
            case.points,
            [[8.0, 0.0], [8.0, 0.0], [9.0, 0.0], [10.0, 0.0], [11.0, 0.0]]
        );
        // A circle of radius 5 around the origin, all 12 points, plus its centre.
        let case = decode(&[0, 0, 6, 0, 0xff]);
        assert_eq!(case.points.len(), 13);
        assert!(case.points[..12]
            .iter()
            .all(|q| q[0] * q[0] + q[1] * q[1] == 25.0));
    }
}
