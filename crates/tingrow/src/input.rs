//! The engine's own working copy of the input: validated and rescaled by one power of two.
//!
//! Shewchuk's predicates are exact only while no intermediate product underflows or overflows
//! (products of up to four coordinate differences occur). Every finite `f64` is an integer
//! multiple of its lowest set bit, so a set whose coordinates lie between `2^L` (lowest set
//! bit) and `2^H` (highest) can be multiplied by `2^m` — exactly — to bring `H + m ≤ 100` and
//! `L + m ≥ −200`. Then all degree-4 products stay between `2^−800` and `2^400`, far from
//! `f64`'s limits, and the crate's own float bounds (degree ≤ 3) stay normal too. A set with
//! `H − L` above [`MAX_SPREAD_BITS`] cannot be brought into range and is refused with
//! [`Error::CoordinateSpread`]. Scaling by a power of two preserves every predicate sign and
//! the lexicographic order, so the triangulation is that of the original coordinates.

use crate::error::Error;
use crate::geometry::Rect;
use crate::predicates::Point;

/// Largest supported spread, in bits, between the highest and lowest set bit of all
/// coordinates (for example 1e−40 and 1e+40 in one set). See the module docs.
pub const MAX_SPREAD_BITS: u32 = 300;

/// Most points a triangulation can have: half-edge ids are `u32` with `u32::MAX` reserved as
/// the hull sentinel, and a triangulation of `n` points has at most `2n − 5` triangles.
pub const MAX_POINTS: usize = ((u32::MAX as usize) - 1 + 15) / 6;

/// Highest set bit a working coordinate may have (`H + m ≤ 100` in the module docs): degree-4
/// products stay below about `2^400`.
const TOP_LIMIT: i32 = 100;
/// Lowest set bit a working coordinate may have (`L + m ≥ −200`): degree-4 products stay above
/// about `2^−800`.
const BOTTOM_LIMIT: i32 = -200;
/// The fast pass's smallest nonzero magnitude, `2^(BOTTOM_LIMIT + 53)`: a double at least this
/// large has its lowest set bit at or above `2^(BOTTOM_LIMIT + 1)` (53 significand bits).
const FAST_SMALLEST_EXP: i32 = BOTTOM_LIMIT + 53;
/// Largest power-of-two step of one multiplication in [`scale`]: `2^1000` is finite.
const STEP_MAX: i32 = 1000;

/// A validated, rescaled, owned copy of the input points (and z, when given), ready to be
/// triangulated. Building one is the only step that reads the caller's memory.
#[derive(Clone, Debug)]
pub struct PointSet {
    pub(crate) coords: Vec<Point>,
    pub(crate) z: Option<Vec<f64>>,
    pub(crate) scale_exponent: i32,
    pub(crate) bbox: Rect,
}

impl PointSet {
    /// Copies and validates `points`.
    pub fn new(points: &[[f64; 2]]) -> Result<PointSet, Error> {
        PointSet::from_fn(points.len(), |i| points[i])
    }

    /// Builds the working copy from a function giving the `i`-th point, `0 ≤ i < n` (each
    /// called once, in order). This is how callers with strided or foreign memory make the one
    /// copy the engine needs.
    pub fn from_fn(n: usize, mut point: impl FnMut(usize) -> [f64; 2]) -> Result<PointSet, Error> {
        if n > u32::MAX as usize - 1 {
            return Err(Error::TooManyPoints {
                count: n,
                max: MAX_POINTS,
            });
        }
        let mut coords = Vec::with_capacity(n);
        // Fast pass: the largest magnitude and the smallest nonzero one. Inside
        // [2^FAST_SMALLEST_EXP, 2^TOP_LIMIT] every lowest set bit is at least 2^(-147-52) ≥
        // 2^BOTTOM_LIMIT and every highest at most 2^TOP_LIMIT, so no rescaling is needed and the
        // exact bit range is skipped.
        let (mut largest, mut smallest) = (0.0f64, f64::INFINITY);
        for i in 0..n {
            let p = point(i);
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(Error::NonFinite { index: i });
            }
            // `-0.0 + 0.0 == +0.0`: one zero, so that ordering by bit pattern (sorting) and by
            // IEEE comparison (the predicates) agree.
            let p = [p[0] + 0.0, p[1] + 0.0];
            for v in p {
                let a = v.abs();
                largest = largest.max(a);
                if a != 0.0 {
                    smallest = smallest.min(a);
                }
            }
            coords.push(p);
        }
        let in_range = largest <= 2f64.powi(TOP_LIMIT)
            && (smallest == f64::INFINITY || smallest >= 2f64.powi(FAST_SMALLEST_EXP));
        let scale_exponent = if in_range {
            0
        } else {
            let mut bits = BitRange::default();
            for p in &coords {
                bits.add(p[0]);
                bits.add(p[1]);
            }
            bits.scale_exponent()?
        };
        if scale_exponent != 0 {
            for p in coords.iter_mut() {
                *p = [scale(p[0], scale_exponent), scale(p[1], scale_exponent)];
            }
        }
        let bbox = Rect::of_points(&coords);
        Ok(PointSet {
            coords,
            z: None,
            scale_exponent,
            bbox,
        })
    }

    /// Attaches one z value per point (carried for duplicate policies that compare z).
    pub fn with_z(mut self, z: Vec<f64>) -> Result<PointSet, Error> {
        if z.len() != self.coords.len() {
            return Err(Error::LengthMismatch {
                points: self.coords.len(),
                z: z.len(),
            });
        }
        if let Some(index) = z.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { index });
        }
        self.z = Some(z);
        Ok(self)
    }

    /// Number of points (duplicates included).
    pub fn len(&self) -> usize {
        self.coords.len()
    }

    /// True if there are no points.
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// The power of two the coordinates were multiplied by (`0` for almost all inputs).
    pub fn scale_exponent(&self) -> i32 {
        self.scale_exponent
    }

    /// The `i`-th point in the original units.
    pub fn point(&self, i: usize) -> [f64; 2] {
        let p = self.coords[i];
        [
            scale(p[0], -self.scale_exponent),
            scale(p[1], -self.scale_exponent),
        ]
    }

    /// The points in the engine's working (rescaled) units.
    pub fn working_coords(&self) -> &[Point] {
        &self.coords
    }
}

/// `v · 2^e`, exactly (callers guarantee no overflow or underflow).
pub(crate) fn scale(v: f64, e: i32) -> f64 {
    let mut v = v;
    let mut e = e;
    while e != 0 {
        let step = e.clamp(-STEP_MAX, STEP_MAX);
        v *= f64::powi(2.0, step);
        e -= step;
    }
    v
}

/// Highest and lowest set bit over a set of doubles.
#[derive(Default)]
struct BitRange {
    top: Option<i32>,
    bottom: Option<i32>,
}

impl BitRange {
    fn add(&mut self, v: f64) {
        if v == 0.0 {
            return;
        }
        let bits = v.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i32;
        let frac = bits & ((1u64 << 52) - 1);
        let (mantissa, e0) = if exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), exp - 1075)
        };
        let top = 63 - mantissa.leading_zeros() as i32 + e0;
        let bottom = mantissa.trailing_zeros() as i32 + e0;
        self.top = Some(self.top.map_or(top, |t| t.max(top)));
        self.bottom = Some(self.bottom.map_or(bottom, |b| b.min(bottom)));
    }

    fn scale_exponent(&self) -> Result<i32, Error> {
        let (Some(top), Some(bottom)) = (self.top, self.bottom) else {
            return Ok(0);
        };
        let spread = (top - bottom) as u32;
        if top <= TOP_LIMIT && bottom >= BOTTOM_LIMIT {
            return Ok(0);
        }
        if spread > MAX_SPREAD_BITS {
            return Err(Error::CoordinateSpread {
                bits: spread,
                max: MAX_SPREAD_BITS,
            });
        }
        Ok(if top > TOP_LIMIT {
            TOP_LIMIT - top
        } else {
            BOTTOM_LIMIT - bottom
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_coordinates_are_not_rescaled() {
        let s = PointSet::new(&[[85_699.665, 447_195.328], [0.0, 1.0], [-3.5, 2.25]]).unwrap();
        assert_eq!(s.scale_exponent(), 0);
        assert_eq!(s.point(0), [85_699.665, 447_195.328]);
    }

    #[test]
    fn huge_and_tiny_sets_are_rescaled_exactly() {
        for factor in [1e300, 1e-300, 1e-310] {
            let pts = [
                [factor, 2.0 * factor],
                [3.5 * factor, -factor],
                [0.0, 7.0 * factor],
            ];
            let s = PointSet::new(&pts).unwrap();
            assert_ne!(s.scale_exponent(), 0);
            for (i, p) in pts.iter().enumerate() {
                assert_eq!(s.point(i), *p, "round trip must be exact");
                let w = s.working_coords()[i];
                assert!(w[0].abs() < 2f64.powi(101) && w[1].abs() < 2f64.powi(101));
            }
        }
    }

    #[test]
    fn unrepresentable_spread_is_a_typed_error() {
        let e = PointSet::new(&[[1.0, 0.0], [0.0, 1e-300], [1.0, 1.0]]).unwrap_err();
        assert_eq!(e.kind(), "coordinate-spread");
    }

    #[test]
    fn non_finite_names_the_point() {
        let e = PointSet::new(&[[1.0, 0.0], [0.0, 1.0], [f64::NAN, 1.0]]).unwrap_err();
        assert_eq!(e, Error::NonFinite { index: 2 });
        let e = PointSet::new(&[[1.0, f64::INFINITY]]).unwrap_err();
        assert_eq!(e, Error::NonFinite { index: 0 });
    }

    #[test]
    fn max_points_matches_the_half_edge_limit() {
        // 3 half-edges per triangle, at most 2n − 5 triangles, ids below u32::MAX.
        assert!(3 * (2 * MAX_POINTS - 5) < u32::MAX as usize);
        assert!(3 * (2 * (MAX_POINTS + 1) - 5) >= u32::MAX as usize);
    }
}
