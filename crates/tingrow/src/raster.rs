//! Raster grids for DEMs: the extent rule and cell centres, filled row block by row block.
//!
//! * **Extent**: the data's box, or the bounds given, snapped *outward* to multiples of the
//!   resolution `R` (GDAL's `-tap`: `x_min = ⌊x₀ / R⌋·R`, `x_max = ⌈x₁ / R⌉·R`, alike in y),
//!   with at least one cell each way.
//! * **Rows are north-up**: row 0 is the top (largest y). Cell `(col, row)` has its centre at
//!   `(x_min + (col + ½)·R, y_max − (row + ½)·R)`; the value of a cell is the interpolation at
//!   its centre.
//! * **Limit**: grids of more than [`MAX_CELLS`] cells are refused ([`GridError::TooLarge`])
//!   before anything is allocated.

use std::fmt;

use crate::interpolate::{Interpolator, Method};

/// The most cells a raster may have: 2³² (16 GiB of `float32`).
pub const MAX_CELLS: u64 = 1 << 32;

/// A north-up raster grid with square cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterGrid {
    /// x of the left edge.
    pub x_min: f64,
    /// y of the top edge.
    pub y_max: f64,
    /// Cell width and height.
    pub cell_size: f64,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

/// Why a raster grid cannot be made. Kinds: `invalid-resolution`, `invalid-bounds`,
/// `bounds-outside-data`, `raster-too-large`.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum GridError {
    /// The resolution is not a positive finite number.
    InvalidResolution {
        /// The value given.
        value: f64,
    },
    /// The bounds are not finite or not `xmin < xmax`, `ymin < ymax`.
    InvalidBounds {
        /// The bounds given.
        bounds: [f64; 4],
    },
    /// The bounds do not meet the data's box.
    BoundsOutsideData {
        /// The bounds given.
        bounds: [f64; 4],
        /// The data's box.
        data: [f64; 4],
    },
    /// More cells than [`MAX_CELLS`].
    TooLarge {
        /// Columns the grid would have.
        width: u64,
        /// Rows the grid would have.
        height: u64,
        /// The limit.
        max: u64,
    },
}

impl GridError {
    /// Stable kebab-case name.
    pub fn kind(&self) -> &'static str {
        match self {
            GridError::InvalidResolution { .. } => "invalid-resolution",
            GridError::InvalidBounds { .. } => "invalid-bounds",
            GridError::BoundsOutsideData { .. } => "bounds-outside-data",
            GridError::TooLarge { .. } => "raster-too-large",
        }
    }
}

fn fmt_box(b: &[f64; 4]) -> String {
    format!("{},{},{},{}", b[0], b[1], b[2], b[3])
}

impl fmt::Display for GridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GridError::InvalidResolution { value } => {
                write!(f, "the resolution must be a positive number, got {value}")
            }
            GridError::InvalidBounds { bounds } => write!(
                f,
                "bounds {} are not xmin,ymin,xmax,ymax with xmin < xmax and ymin < ymax",
                fmt_box(bounds)
            ),
            GridError::BoundsOutsideData { bounds, data } => write!(
                f,
                "bounds {} do not meet the data, which spans {}",
                fmt_box(bounds),
                fmt_box(data)
            ),
            GridError::TooLarge { width, height, max } => write!(
                f,
                "a {width} × {height} raster has more than the {max} cells allowed; use a coarser resolution or smaller bounds"
            ),
        }
    }
}

impl std::error::Error for GridError {}

impl RasterGrid {
    /// The grid over `bounds` (or `data` when `None`), snapped outward to multiples of
    /// `resolution`. `data` is the points' box `[xmin, ymin, xmax, ymax]`.
    pub fn new(
        data: [f64; 4],
        bounds: Option<[f64; 4]>,
        resolution: f64,
    ) -> Result<RasterGrid, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::InvalidResolution { value: resolution });
        }
        let b = match bounds {
            Some(b) => {
                if !(b.iter().all(|v| v.is_finite()) && b[0] < b[2] && b[1] < b[3]) {
                    return Err(GridError::InvalidBounds { bounds: b });
                }
                if b[0] > data[2] || b[2] < data[0] || b[1] > data[3] || b[3] < data[1] {
                    return Err(GridError::BoundsOutsideData { bounds: b, data });
                }
                b
            }
            None => data,
        };
        let x0 = (b[0] / resolution).floor();
        let y0 = (b[1] / resolution).floor();
        let x1 = (b[2] / resolution).ceil();
        let y1 = (b[3] / resolution).ceil();
        let width = ((x1 - x0) as u64).max(1);
        let height = ((y1 - y0) as u64).max(1);
        let too_large = || GridError::TooLarge {
            width,
            height,
            max: MAX_CELLS,
        };
        if !(x1 - x0).is_finite() || !(y1 - y0).is_finite() {
            return Err(too_large());
        }
        if width > u32::MAX as u64
            || height > u32::MAX as u64
            || width.saturating_mul(height) > MAX_CELLS
        {
            return Err(too_large());
        }
        Ok(RasterGrid {
            x_min: x0 * resolution,
            y_max: (y0 + height as f64) * resolution,
            cell_size: resolution,
            width: width as u32,
            height: height as u32,
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// The centre of cell `(col, row)` (row 0 at the top).
    pub fn cell_centre(&self, col: u32, row: u32) -> [f64; 2] {
        [
            self.x_min + (col as f64 + 0.5) * self.cell_size,
            self.y_max - (row as f64 + 0.5) * self.cell_size,
        ]
    }

    /// Interpolates the cells of rows `first_row ..` into `out` (row-major, as many whole
    /// rows as `out` holds), NaN where there is no value.
    ///
    /// # Panics
    /// If `out.len()` is not a multiple of the width or passes the last row.
    pub fn fill_rows(
        &self,
        interpolator: &Interpolator<'_>,
        method: Method,
        first_row: u32,
        threads: usize,
        out: &mut [f64],
    ) {
        let w = self.width as usize;
        assert_eq!(out.len() % w, 0);
        let rows = (out.len() / w) as u32;
        assert!(first_row as u64 + rows as u64 <= self.height as u64);
        // The cells of a band of `BAND` rows column by column, down one column and up the
        // next, so that consecutive queries are neighbours and the triangles around a cell
        // are used again by the cells below it while they are in the processor's caches (and,
        // for natural neighbours, in the interpolator's per-thread circumdisk cache): each
        // triangle is loaded about once per band instead of once per row. Each query's value
        // does not depend on the order.
        const BAND: u32 = 32;
        let band_order = |emit: &mut dyn FnMut(u32, u32)| {
            let mut r0 = first_row;
            while r0 < first_row + rows {
                let r1 = (r0 + BAND).min(first_row + rows);
                for c in 0..self.width {
                    if c % 2 == 0 {
                        (r0..r1).for_each(|r| emit(c, r));
                    } else {
                        (r0..r1).rev().for_each(|r| emit(c, r));
                    }
                }
                r0 = r1;
            }
        };
        let mut queries = Vec::with_capacity(out.len());
        band_order(&mut |c, r| queries.push(self.cell_centre(c, r)));
        let mut values = vec![f64::NAN; out.len()];
        interpolator.interpolate_into(&queries, method, threads, &mut values);
        drop(queries);
        let mut k = 0;
        band_order(&mut |c, r| {
            out[(r - first_row) as usize * w + c as usize] = values[k];
            k += 1;
        });
    }
}

/// Which triangles have no edge longer than `max_edge` (2-D length, compared as
/// `dx² + dy² ≤ max_edge²` in `f64`, the rule of `tingrow triangulate --max-edge`).
pub fn max_edge_mask(points: &[[f64; 2]], triangles: &[u32], max_edge: f64) -> Vec<bool> {
    let limit = max_edge * max_edge;
    let d2 = |a: u32, b: u32| {
        let (p, q) = (points[a as usize], points[b as usize]);
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    };
    triangles
        .chunks_exact(3)
        .map(|t| d2(t[0], t[1]) <= limit && d2(t[1], t[2]) <= limit && d2(t[2], t[0]) <= limit)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row blocks filled in band order hold, cell for cell, the value at each cell centre
    /// (blocks that start mid-grid and end with a partial band included).
    #[test]
    fn filled_rows_are_the_values_at_the_cell_centres() {
        let points = tingrow_gen::lidar_tile(2000, 21);
        let tri = crate::triangulate(&points).unwrap();
        let z: Vec<f64> = points
            .iter()
            .map(|p| (p[0] * 0.01).sin() + p[1] * 1e-3)
            .collect();
        let interp = Interpolator::new(crate::Locator::new(&points, &tri), &z).unwrap();
        let b = crate::geometry::Rect::of_points(&points);
        let grid = RasterGrid::new([b.min[0], b.min[1], b.max[0], b.max[1]], None, 7.0).unwrap();
        for method in Method::ALL {
            for (first, rows) in [(0, 1), (3, 13), (grid.height - 11, 11)] {
                let mut out = vec![0.0; rows as usize * grid.width as usize];
                grid.fill_rows(&interp, method, first, 1, &mut out);
                for r in 0..rows {
                    for c in 0..grid.width {
                        let want = interp.value(grid.cell_centre(c, first + r), method);
                        let got = out[(r * grid.width + c) as usize];
                        assert!(
                            got == want || (got.is_nan() && want.is_nan()),
                            "{method} cell ({c}, {}): {got} vs {want}",
                            first + r
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn snaps_outward_like_gdal_tap() {
        let g = RasterGrid::new([10.2, 20.7, 13.9, 22.0], None, 0.5).unwrap();
        assert_eq!((g.x_min, g.y_max, g.width, g.height), (10.0, 22.0, 8, 3));
        assert_eq!(g.cell_centre(0, 0), [10.25, 21.75]);
        let g = RasterGrid::new([0.0, 0.0, 0.0, 0.0], None, 1.0).unwrap();
        assert_eq!((g.width, g.height), (1, 1));
        let e = RasterGrid::new([0.0; 4], None, 0.0).unwrap_err();
        assert_eq!(e.kind(), "invalid-resolution");
        let e = RasterGrid::new([0.0, 0.0, 1.0, 1.0], Some([1.0, 0.0, 0.0, 1.0]), 1.0);
        assert_eq!(e.unwrap_err().kind(), "invalid-bounds");
        let e = RasterGrid::new([0.0, 0.0, 1.0, 1.0], Some([5.0, 5.0, 6.0, 6.0]), 1.0);
        assert_eq!(e.unwrap_err().kind(), "bounds-outside-data");
        let e = RasterGrid::new([0.0, 0.0, 1e6, 1e6], None, 1e-2).unwrap_err();
        assert_eq!(e.kind(), "raster-too-large");
    }
}
