//! What a run did: the counters and timings every engine reports ([`Stats`]).

use crate::Algorithm;

/// Wall-clock seconds spent in each phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Building the index, which also finds and merges duplicates.
    pub index: f64,
    /// Convex hull.
    pub hull: f64,
    /// Triangle growth.
    pub growth: f64,
    /// Mapping the output back to input indices.
    pub output: f64,
}

/// What a run did. Counters of the paper's experiment are `triangles`, `pending_peak` (the
/// paper's k), `points_evaluated` and `closed_points`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// The algorithm that ran.
    pub algorithm: Algorithm,
    /// Points given, duplicates included.
    pub input_points: usize,
    /// Distinct points, i.e. vertices.
    pub vertices: usize,
    /// Input points merged into another point with the same (x, y).
    pub duplicates: usize,
    /// Hull vertices, collinear boundary points included.
    pub hull_vertices: usize,
    /// Triangles made.
    pub triangles: usize,
    /// Longest pending-edge list during growth (the paper's k).
    pub pending_peak: u64,
    /// Candidate points examined by third-point searches.
    pub points_evaluated: u64,
    /// Index cells scanned by third-point searches (0 for the paper's brute-force algorithms).
    pub cells_visited: u64,
    /// Third-point searches made.
    pub searches: u64,
    /// Search rounds (query boxes) over all searches.
    pub search_rounds: u64,
    /// Points closed (and removed from the candidate set) during growth.
    pub closed_points: u64,
    /// Predicate calls and how many needed the exact stage.
    pub predicates: PredicateCounts,
    /// Power of two the coordinates were scaled by (0 for ordinary inputs).
    pub scale_exponent: i32,
    /// Bytes of the index and engine structures at their peak (outside points and output).
    pub engine_bytes: usize,
    /// Time per phase.
    pub seconds: PhaseTimes,
    /// How the multi-core engine split the work (`None` for one thread).
    pub parallel: Option<crate::ParallelStats>,
}

impl Stats {
    /// Share of predicate calls that needed the exact stage.
    pub fn exact_share(&self) -> f64 {
        let p = &self.predicates;
        let calls = p.orient + p.incircle;
        if calls == 0 {
            0.0
        } else {
            (p.orient_exact + p.incircle_exact) as f64 / calls as f64
        }
    }
}

/// How the work was split and what each part did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParallelStats {
    /// Threads used.
    pub threads: usize,
    /// Tiles.
    pub tiles: usize,
    /// Triangles kept from the tiles.
    pub tile_triangles: usize,
    /// Triangles made by the final pass.
    pub final_pass_triangles: usize,
    /// Points loaded over all tiles (each point counts once per tile that loads it).
    pub loaded_points: usize,
    /// Triangles the tiles made in all (kept or not).
    pub tile_triangles_made: usize,
    /// Seconds in the tile phase (parallel).
    pub tile_seconds: f64,
    /// Seconds merging the tiles' triangles and seeding the final pass (serial).
    pub stitch_seconds: f64,
    /// Seconds in the final pass (serial).
    pub final_pass_seconds: f64,
    /// Thread-seconds the tiles spent loading their points and building their own index and
    /// hull, summed over tiles.
    pub tile_prep_seconds: f64,
    /// Thread-seconds of the tiles' growth, summed over tiles.
    pub tile_growth_seconds: f64,
    /// Thread-seconds choosing the kept triangles and linking their twins, summed over tiles.
    pub tile_keep_seconds: f64,
    /// Thread-seconds handing finished tiles over (waiting for the lock and committing),
    /// summed over tiles.
    pub tile_merge_seconds: f64,
}

/// Counts of predicate evaluations, and how many needed the exact (adaptive) stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PredicateCounts {
    /// orient2d evaluations.
    pub orient: u64,
    /// orient2d evaluations the float filter could not decide.
    pub orient_exact: u64,
    /// incircle evaluations.
    pub incircle: u64,
    /// incircle evaluations the float filter could not decide.
    pub incircle_exact: u64,
}

impl PredicateCounts {
    /// Adds another set of counts to this one.
    pub fn add(&mut self, other: &PredicateCounts) {
        self.orient += other.orient;
        self.orient_exact += other.orient_exact;
        self.incircle += other.incircle;
        self.incircle_exact += other.incircle_exact;
    }
}
