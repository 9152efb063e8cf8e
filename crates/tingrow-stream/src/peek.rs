//! Proving a window triangle final point by point: the points of the few chunks outside the
//! window that its circumdisk may meet, read on demand (and cached for the tile), each tested
//! with the core's one perturbed incircle.
//!
//! **Why it is sound.** A triangle `t = (a, b, c)` of `DT(W)`, the perturbed Delaunay
//! triangulation of a window's points `W`, is a triangle of `DT(S)` for the whole set `S`
//! exactly when no point of `S` is inside its circle under the perturbation (the perturbed
//! triangulation is unique, and this is its defining property). The points of `W` pass: `t` is
//! in `DT(W)`. A point outside the window lies in a chunk outside it; a chunk whose rectangle
//! the closed disk surely misses (the float test with its proof, `tiles::FloatDisk::may_meet`)
//! holds no point of the closed disk, and a perturbed "inside" is inside the closed disk. The
//! chunks left are read here and each of their points is decided exactly: a point whose
//! one-point box the disk surely misses is outside; the others go to
//! [`tingrow::predicates::in_circle_perturbed`] in the working units of a [`PointSet`] of the
//! triangle and those points (a power-of-two rescaling, which keeps every sign; the engine
//! decides in the same units). A point equal to a vertex of `t` is that vertex (a duplicate
//! shares its chunk; the whole set's hull vertices also join windows as copies). No point
//! inside: `t` is final. Only for TINs without breaklines (with segments, "inside" would also
//! need visibility).
//!
//! **Why it pays.** A sliver along the data's ragged edge has a disk kilometres wide whose part
//! inside the domain is millimetres thin; its rectangle test meets the edge chunks of the next
//! tiles, whose points are all outside. Without this test every such tile grew its whole window
//! again, wider (on LiDAR tiles at 1 GiB, five of six windows).

use std::cell::RefCell;
use std::path::Path;

use rustc_hash::FxHashMap;
use tingrow::predicates::{in_circle_perturbed, orient2d};
use tingrow::PointSet;

use crate::bucket::read_chunk;
use crate::StreamError;

/// The chunks read so far (their points' coordinates), within a budget of points.
pub(crate) struct Peek {
    cache: RefCell<Cache>,
    budget: usize,
}

/// What one window run may still spend on point tests. A run stops testing once a disk was
/// found to hold a point (the window widens anyway, and the other disks' chunks tell it
/// where) or once it scanned `allowance` points (a few times the window: the tests never
/// cost more than growing the window again, so no input makes them superlinear).
pub(crate) struct Allowance {
    left: usize,
    failed: bool,
}

impl Allowance {
    pub fn new(points: usize) -> Allowance {
        Allowance {
            left: points,
            failed: false,
        }
    }
}

#[derive(Default)]
struct Cache {
    chunks: FxHashMap<usize, Vec<[f64; 2]>>,
    held: usize,
    /// Chunk files read (a chunk read again after the cache was emptied counts again).
    reads: u64,
    /// Triangles proven final by their points.
    proven: u64,
}

impl Peek {
    /// A cache holding up to `budget` points (16 bytes each).
    pub fn new(budget: usize) -> Peek {
        Peek {
            cache: RefCell::new(Cache::default()),
            budget: budget.max(1),
        }
    }

    /// Chunk files read so far.
    #[cfg(test)]
    pub fn reads(&self) -> u64 {
        self.cache.borrow().reads
    }

    /// Triangles proven final by [`Peek::disk_empty`] so far.
    pub fn proven(&self) -> u64 {
        self.cache.borrow().proven
    }

    /// [`Peek::disk_empty`] within `allowance`: false (not proven, the caller widens) when
    /// the run may not test.
    pub fn try_disk_empty(
        &self,
        dir: &Path,
        abc: [[f64; 2]; 3],
        ids: &[usize],
        counts: &[u64],
        allowance: &mut Allowance,
        may_hold: impl Fn([f64; 2]) -> bool,
    ) -> Result<bool, StreamError> {
        let points: u64 = ids.iter().map(|&id| counts[id]).sum();
        if allowance.failed || points as usize > allowance.left {
            allowance.failed = true;
            return Ok(false);
        }
        allowance.left -= points as usize;
        let empty = self.disk_empty(dir, abc, ids, may_hold)?;
        if empty {
            self.cache.borrow_mut().proven += 1;
        } else {
            allowance.failed = true;
        }
        Ok(empty)
    }

    /// Empties the cache (each tile starts afresh, so the cache never outlives its tile).
    pub fn clear(&self) {
        let mut c = self.cache.borrow_mut();
        c.chunks.clear();
        c.held = 0;
    }

    /// True if no point of the chunks `ids` (in `dir`) is inside the circle of the CCW
    /// triangle `abc` under the perturbed incircle; `may_hold(p)` is false only for points
    /// surely outside the closed disk. False also when the exact test cannot be set up
    /// (coordinates the engine cannot bring into range): then the caller widens, as before.
    pub fn disk_empty(
        &self,
        dir: &Path,
        abc: [[f64; 2]; 3],
        ids: &[usize],
        may_hold: impl Fn([f64; 2]) -> bool,
    ) -> Result<bool, StreamError> {
        let mut near: Vec<[f64; 2]> = abc.to_vec();
        let keep = |p: &[f64; 2]| !abc.contains(p) && may_hold(*p);
        for &id in ids {
            let mut c = self.cache.borrow_mut();
            if let Some(pts) = c.chunks.get(&id) {
                near.extend(pts.iter().filter(|p| keep(p)));
                continue;
            }
            let mut recs = Vec::new();
            read_chunk(dir, id, &mut recs)?;
            c.reads += 1;
            near.extend(recs.iter().map(|r| r.xy).filter(keep));
            // Cached while the budget allows (emptied first when full); else read again
            // when asked again.
            if c.held + recs.len() > self.budget {
                c.chunks.clear();
                c.held = 0;
            }
            if recs.len() <= self.budget {
                c.held += recs.len();
                c.chunks.insert(id, recs.iter().map(|r| r.xy).collect());
            }
        }
        if near.len() == 3 {
            return Ok(true);
        }
        let Ok(set) = PointSet::new(&near) else {
            return Ok(false);
        };
        let w = set.working_coords();
        if orient2d(w[0], w[1], w[2]) <= 0.0 {
            return Ok(false);
        }
        Ok(!w[3..]
            .iter()
            .any(|&d| in_circle_perturbed(w[0], w[1], w[2], d)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bucket::chunk_path;

    /// Writes `pts` as chunk `id`'s file in `dir` (records with only x and y set).
    fn write_chunk(dir: &Path, id: usize, pts: &[[f64; 2]]) {
        let mut bytes = Vec::new();
        for &p in pts {
            let rec = crate::bucket::Rec {
                xy: p,
                z: 0.0,
                file: 0,
                point: 0,
                class: 0,
                intensity: 0,
            };
            rec.put(&mut bytes);
        }
        std::fs::write(chunk_path(dir, id), bytes).unwrap();
    }

    #[test]
    fn a_point_inside_the_circle_is_found_and_cocircular_ties_follow_the_perturbation() {
        let dir = tempfile::tempdir().unwrap();
        // The unit-square triangle (0,0), (2,0), (0,2): circle centre (1,1), radius √2.
        let abc = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]];
        write_chunk(dir.path(), 0, &[[3.0, 3.0], [-1.0, 5.0]]);
        write_chunk(dir.path(), 1, &[[1.0, 1.5]]);
        // (2, 2) is on the circle: the perturbation lifts the lexicographically largest point,
        // (2, 2) itself, with coefficient −orient(a, b, c) < 0: outside.
        write_chunk(dir.path(), 2, &[[2.0, 2.0], [0.0, 0.0]]);
        let peek = Peek::new(100);
        let all = |_: [f64; 2]| true;
        assert!(peek.disk_empty(dir.path(), abc, &[0], all).unwrap());
        assert!(!peek.disk_empty(dir.path(), abc, &[0, 1], all).unwrap());
        assert!(peek.disk_empty(dir.path(), abc, &[2], all).unwrap());
        assert!(!in_circle_perturbed(abc[0], abc[1], abc[2], [2.0, 2.0]));
        // A missing chunk file is an empty chunk; the filter is trusted.
        assert!(peek.disk_empty(dir.path(), abc, &[7], all).unwrap());
        assert!(peek.disk_empty(dir.path(), abc, &[1], |_| false).unwrap());
        assert_eq!(peek.reads(), 4);
    }

    #[test]
    fn the_cache_stays_within_its_budget_and_rereads() {
        let dir = tempfile::tempdir().unwrap();
        let abc = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        for id in 0..4 {
            write_chunk(
                dir.path(),
                id,
                &[[10.0 + id as f64, 10.0], [20.0, 20.0 + id as f64]],
            );
        }
        let peek = Peek::new(4);
        for round in 0..2 {
            for id in 0..4 {
                assert!(peek.disk_empty(dir.path(), abc, &[id], |_| true).unwrap());
            }
            assert!(peek.cache.borrow().held <= 4, "round {round}");
        }
        assert_eq!(peek.reads(), 8);
        // Tiny coordinates are rescaled exactly: a point inside is still found.
        let s = 1e-300;
        write_chunk(dir.path(), 9, &[[0.25 * s, 0.25 * s]]);
        let tiny = abc.map(|p| [p[0] * s, p[1] * s]);
        assert!(!peek.disk_empty(dir.path(), tiny, &[9], |_| true).unwrap());
    }
}
