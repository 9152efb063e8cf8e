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

/// The engine that made a run's triangles ([`Stats::made_by`]); one name each in Rust, the
/// CLI's `--stats json` and Python (`"growth"`, `"convex"`, `"second-engine"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MadeBy {
    /// The requested algorithm's growth: the production engine on any thread count, or the
    /// paper's algorithm.
    #[default]
    Growth,
    /// Points in strictly convex position: Chew's algorithm for convex polygons
    /// ([`crate::convex`]), before any growth.
    Convex,
    /// Growth passed its work budget (a shape where an exact growth search is quadratic) and
    /// gave way to the second engine ([`crate::fallback`]): the same triangles, made by
    /// insertion and flips, proven by the validator.
    SecondEngine,
}

impl MadeBy {
    /// Every engine.
    pub const ALL: [MadeBy; 3] = [MadeBy::Growth, MadeBy::Convex, MadeBy::SecondEngine];

    /// The names of [`MadeBy::ALL`], in the same order.
    pub const NAMES: [&'static str; 3] = ["growth", "convex", "second-engine"];

    /// The name used by the CLI and Python: `growth`, `convex`, `second-engine`.
    pub fn name(self) -> &'static str {
        MadeBy::NAMES[self as usize]
    }

    /// The engine of a growth run that did (`true`) or did not pass its work budget.
    pub(crate) fn growth_unless(over_budget: bool) -> MadeBy {
        if over_budget {
            MadeBy::SecondEngine
        } else {
            MadeBy::Growth
        }
    }
}

impl std::fmt::Display for MadeBy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for MadeBy {
    type Err = crate::UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::UnknownName::parse(&MadeBy::ALL, MadeBy::name, &MadeBy::NAMES, s)
    }
}

/// What a run did. Counters of the paper's experiment are `triangles`, `pending_peak` (the
/// paper's k), `points_evaluated` and `closed_points`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// The algorithm that ran.
    pub algorithm: Algorithm,
    /// The engine that made the triangles: growth, or for the shapes that have their own
    /// engine, `convex` or `second-engine` (the counters are then those of growth's part).
    pub made_by: MadeBy,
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
    /// Index cells and blocks of cells whose boxes the best-first phase of third-point
    /// searches tested (against the search's disk, then for a lower bound of `s`): the cost of
    /// ordering the search, beside the cells it scanned.
    pub cells_bounded: u64,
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
    /// How the multi-core engine split the work (`None` for one thread, and for points in
    /// strictly convex position, which one engine triangulates on any thread count).
    pub parallel: Option<crate::ParallelStats>,
    /// What inserting the constraint segments did (`None` without constraints).
    pub constraints: Option<ConstraintStats>,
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
    /// Triangles made by the final pass (all of them, with `tile_triangles` 0, when a work
    /// budget was exceeded and the second engine made the triangulation).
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

/// What inserting the constraint segments (breaklines) did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstraintStats {
    /// Segments given.
    pub segments: usize,
    /// Crossing pairs split at a new vertex (with [`Crossings::Split`](crate::Crossings::Split)).
    pub crossings: usize,
    /// Vertices added at crossings (crossings that round to an input point reuse it).
    pub added_vertices: usize,
    /// Segments after splitting at crossings (the triangulation's
    /// [`segments`](crate::Triangulation::segments)).
    pub pieces: usize,
    /// Constrained edges in the result (pieces split again at the points they pass through).
    pub constrained_edges: usize,
    /// Edges of the Delaunay triangulation that segments crossed (removed and re-made).
    pub edges_crossed: u64,
    /// Triangles re-triangulated in the cavities of the segments.
    pub triangles_remade: u64,
    /// Seconds: finding and splitting crossings plus inserting the segments.
    pub seconds: f64,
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

/// One value of a statistics record: how the faces (the CLI's `--stats json`, Python's
/// `Stats.as_dict()`) carry a [`Stats`] field.
#[derive(Clone, Debug, PartialEq)]
pub enum StatValue {
    /// A name (the algorithm).
    Text(String),
    /// A count (`usize` and `u64` fields).
    Count(u64),
    /// A signed integer (the scale exponent).
    Integer(i64),
    /// Seconds.
    Seconds(f64),
    /// A group of fields (`predicates`, `seconds`, `parallel`).
    Record(StatRecord),
    /// An absent optional group (`parallel` on one thread).
    Absent,
}

/// Named values in the order of the struct's fields: [`Stats::to_record`] makes one and
/// [`Stats::from_record`] reads one back. The record types below are the one place the field
/// names of [`Stats`] are written out: the CLI's JSON and Python's dict and attributes are made
/// from records, and the faces' tests compare their keys (and `_core.pyi`) with
/// [`Stats::schema`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatRecord(pub Vec<(String, StatValue)>);

impl StatRecord {
    /// The value of field `name`.
    pub fn get(&self, name: &str) -> Option<&StatValue> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The field names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.0.iter().map(|(n, _)| n.as_str())
    }

    /// Field `name` read as a `T`; the error names the field (`parallel.threads` for a field
    /// of a nested record).
    fn field<T: StatField>(&self, name: &str) -> Result<T, StatFieldError> {
        let value = self.get(name).ok_or_else(|| StatFieldError {
            field: name.to_string(),
        })?;
        T::from_value(value).map_err(|e| StatFieldError {
            field: if e.field.is_empty() {
                name.to_string()
            } else {
                format!("{name}.{}", e.field)
            },
        })
    }
}

/// A record that [`Stats::from_record`] cannot read: `field` (a dotted path for a field of a
/// nested record) is missing or has the wrong kind of value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatFieldError {
    /// The field's name.
    pub field: String,
}

impl std::fmt::Display for StatFieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "stats field '{}' is missing or of the wrong kind",
            self.field
        )
    }
}

impl std::error::Error for StatFieldError {}

/// A type a [`Stats`] field can have.
trait StatField: Sized {
    fn to_value(&self) -> StatValue;
    /// The value read back; an error with an empty `field` for a value of the wrong kind.
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError>;
}

fn wrong_kind<T>() -> Result<T, StatFieldError> {
    Err(StatFieldError {
        field: String::new(),
    })
}

/// Record types: the destructuring in `to_value` and the struct literal in `from_value` name
/// every field, so the compiler refuses a field added to the struct but not to its record.
macro_rules! record_type {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        impl StatField for $ty {
            fn to_value(&self) -> StatValue {
                let $ty { $($field),* } = self;
                StatValue::Record(StatRecord(vec![
                    $((stringify!($field).to_string(), StatField::to_value($field))),*
                ]))
            }
            fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
                let StatValue::Record(r) = v else {
                    return wrong_kind();
                };
                Ok($ty { $($field: r.field(stringify!($field))?),* })
            }
        }
    };
}

impl StatField for u64 {
    fn to_value(&self) -> StatValue {
        StatValue::Count(*self)
    }
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
        match *v {
            StatValue::Count(c) => Ok(c),
            _ => wrong_kind(),
        }
    }
}

impl StatField for usize {
    fn to_value(&self) -> StatValue {
        StatValue::Count(*self as u64)
    }
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
        usize::try_from(u64::from_value(v)?).or_else(|_| wrong_kind())
    }
}

impl StatField for i32 {
    fn to_value(&self) -> StatValue {
        StatValue::Integer(i64::from(*self))
    }
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
        let wide = match *v {
            StatValue::Integer(i) => i,
            StatValue::Count(c) => i64::try_from(c).or_else(|_| wrong_kind())?,
            _ => return wrong_kind(),
        };
        i32::try_from(wide).or_else(|_| wrong_kind())
    }
}

impl StatField for f64 {
    fn to_value(&self) -> StatValue {
        StatValue::Seconds(*self)
    }
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
        match *v {
            StatValue::Seconds(s) => Ok(s),
            StatValue::Count(c) => Ok(c as f64),
            StatValue::Integer(i) => Ok(i as f64),
            _ => wrong_kind(),
        }
    }
}

/// Fields that are one of a list of names (carried as [`StatValue::Text`]).
macro_rules! named_field {
    ($($ty:ty),*) => {$(
        impl StatField for $ty {
            fn to_value(&self) -> StatValue {
                StatValue::Text(self.name().to_string())
            }
            fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
                match v {
                    StatValue::Text(t) => t.parse().or_else(|_| wrong_kind()),
                    _ => wrong_kind(),
                }
            }
        }
    )*};
}

named_field!(Algorithm, MadeBy);

impl<T: StatField> StatField for Option<T> {
    fn to_value(&self) -> StatValue {
        match self {
            Some(v) => v.to_value(),
            None => StatValue::Absent,
        }
    }
    fn from_value(v: &StatValue) -> Result<Self, StatFieldError> {
        match v {
            StatValue::Absent => Ok(None),
            v => T::from_value(v).map(Some),
        }
    }
}

record_type!(PhaseTimes {
    index,
    hull,
    growth,
    output
});
record_type!(PredicateCounts {
    orient,
    orient_exact,
    incircle,
    incircle_exact
});
record_type!(ParallelStats {
    threads,
    tiles,
    tile_triangles,
    final_pass_triangles,
    loaded_points,
    tile_triangles_made,
    tile_seconds,
    stitch_seconds,
    final_pass_seconds,
    tile_prep_seconds,
    tile_growth_seconds,
    tile_keep_seconds,
    tile_merge_seconds,
});
record_type!(ConstraintStats {
    segments,
    crossings,
    added_vertices,
    pieces,
    constrained_edges,
    edges_crossed,
    triangles_remade,
    seconds,
});
record_type!(Stats {
    algorithm,
    made_by,
    input_points,
    vertices,
    duplicates,
    hull_vertices,
    triangles,
    pending_peak,
    points_evaluated,
    cells_visited,
    cells_bounded,
    searches,
    search_rounds,
    closed_points,
    predicates,
    scale_exponent,
    engine_bytes,
    seconds,
    parallel,
    constraints,
});

impl Stats {
    /// Every field by name, in declaration order; `predicates`, `seconds`, `parallel` and
    /// `constraints` are nested records (`parallel` is [`StatValue::Absent`] on one thread,
    /// `constraints` without constraint segments).
    pub fn to_record(&self) -> StatRecord {
        let StatValue::Record(r) = self.to_value() else {
            unreachable!("the value of a record type is a record")
        };
        r
    }

    /// The statistics of a record made by [`Stats::to_record`]. Fields not in [`Stats`] are
    /// ignored; a count is accepted where seconds or an integer are expected.
    pub fn from_record(r: &StatRecord) -> Result<Stats, StatFieldError> {
        Stats::from_value(&StatValue::Record(r.clone()))
    }

    /// The names and kinds of every field: the record of statistics with every optional group
    /// present. The faces' tests compare their keys with it.
    pub fn schema() -> StatRecord {
        Stats {
            parallel: Some(ParallelStats::default()),
            constraints: Some(ConstraintStats::default()),
            ..Stats::default()
        }
        .to_record()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Statistics whose every field has a value of its own.
    fn distinct() -> Stats {
        Stats {
            algorithm: Algorithm::PaperB,
            made_by: MadeBy::SecondEngine,
            input_points: 1,
            vertices: 2,
            duplicates: 3,
            hull_vertices: 4,
            triangles: 5,
            pending_peak: 6,
            points_evaluated: 7,
            cells_visited: 8,
            cells_bounded: 33,
            searches: 9,
            search_rounds: 10,
            closed_points: 11,
            predicates: PredicateCounts {
                orient: 12,
                orient_exact: 13,
                incircle: 14,
                incircle_exact: 15,
            },
            scale_exponent: -16,
            engine_bytes: 17,
            seconds: PhaseTimes {
                index: 0.5,
                hull: 0.25,
                growth: 0.125,
                output: 0.0625,
            },
            parallel: Some(ParallelStats {
                threads: 18,
                tiles: 19,
                tile_triangles: 20,
                final_pass_triangles: 21,
                loaded_points: 22,
                tile_triangles_made: 23,
                tile_seconds: 1.5,
                stitch_seconds: 2.5,
                final_pass_seconds: 3.5,
                tile_prep_seconds: 4.5,
                tile_growth_seconds: 5.5,
                tile_keep_seconds: 6.5,
                tile_merge_seconds: 7.5,
            }),
            constraints: Some(ConstraintStats {
                segments: 24,
                crossings: 25,
                added_vertices: 26,
                pieces: 27,
                constrained_edges: 28,
                edges_crossed: 29,
                triangles_remade: 30,
                seconds: 8.5,
            }),
        }
    }

    #[test]
    fn record_round_trip() {
        for s in [distinct(), Stats::default()] {
            assert_eq!(Stats::from_record(&s.to_record()).unwrap(), s);
        }
        // Every value lands in its own field (no two fields swapped).
        let r = distinct().to_record();
        assert_eq!(r.get("search_rounds"), Some(&StatValue::Count(10)));
        assert_eq!(r.get("cells_bounded"), Some(&StatValue::Count(33)));
        assert_eq!(r.get("scale_exponent"), Some(&StatValue::Integer(-16)));
        assert_eq!(r.get("algorithm"), Some(&StatValue::Text("paper-b".into())));
        assert_eq!(
            r.get("made_by"),
            Some(&StatValue::Text("second-engine".into()))
        );
        for m in MadeBy::ALL {
            assert_eq!(m.name().parse::<MadeBy>(), Ok(m));
        }
        assert!("fallback".parse::<MadeBy>().is_err());
        let Some(StatValue::Record(c)) = r.get("constraints") else {
            panic!("constraints group")
        };
        assert_eq!(c.get("edges_crossed"), Some(&StatValue::Count(29)));
    }

    #[test]
    fn schema_has_every_group() {
        let schema = Stats::schema();
        let group = |name: &str| match schema.get(name) {
            Some(StatValue::Record(r)) => r.names().map(String::from).collect::<Vec<_>>(),
            other => panic!("{name}: {other:?}"),
        };
        assert_eq!(
            group("predicates"),
            ["orient", "orient_exact", "incircle", "incircle_exact"]
        );
        assert_eq!(group("seconds"), ["index", "hull", "growth", "output"]);
        assert_eq!(group("parallel").len(), 13);
        assert_eq!(group("constraints").len(), 8);
        assert_eq!(schema.names().count(), 20);
    }

    #[test]
    fn bad_records_name_the_field() {
        let mut r = distinct().to_record();
        r.0.retain(|(n, _)| n != "searches");
        assert_eq!(Stats::from_record(&r).unwrap_err().field, "searches");
        let mut r = distinct().to_record();
        for (n, v) in &mut r.0 {
            if n == "parallel" {
                let StatValue::Record(p) = v else { panic!() };
                p.0[0].1 = StatValue::Text("x".into());
            }
        }
        assert_eq!(
            Stats::from_record(&r).unwrap_err().field,
            "parallel.threads"
        );
    }
}
