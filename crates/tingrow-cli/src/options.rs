//! Options several commands share, and clap value parsers for the core's named options: their
//! names come from the core's lists (`Algorithm::ALL`, `Duplicates::ALL`, `Method::ALL` with
//! `name()`), never from strings written here.

use std::str::FromStr;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use tingrow::{Crossings, Duplicates};

use crate::error::CliError;

/// A clap value parser for one of the core's named options: the possible values (shown in
/// `--help` and in clap's "invalid value" error) are `name()` of every value in `all`, and the
/// argument is parsed by the core's `FromStr`.
pub fn named<T>(all: &[T], name: fn(T) -> &'static str) -> impl TypedValueParser<Value = T>
where
    T: Copy + FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(all.iter().map(|&v| name(v))).try_map(|s| s.parse::<T>())
}

/// How the commands that build a TIN (`triangulate`, `contours`, `dem`) build it.
#[derive(clap::Args)]
pub struct TinOptions {
    /// Which z a repeated (x, y) keeps: the first or last in file order, or the highest or lowest z.
    #[arg(long, value_name = "POLICY", default_value_t = Duplicates::First,
          value_parser = named(&Duplicates::ALL, Duplicates::name))]
    pub duplicates: Duplicates,

    /// Threads (0 = all cores, the default).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,

    #[arg(long, value_name = "LINES", num_args = 1.., help = crate::breaklines::HELP)]
    pub breaklines: Vec<std::path::PathBuf>,

    #[arg(long, value_name = "MODE", default_value_t = Crossings::Error,
          value_parser = named(&Crossings::ALL, Crossings::name), help = crate::breaklines::CROSSINGS_HELP)]
    pub crossings: Crossings,
}

/// Refuses a `--max-edge` that is not a positive length.
pub fn check_max_edge(max_edge: Option<f64>) -> Result<(), CliError> {
    match max_edge {
        Some(l) if !(l.is_finite() && l > 0.0) => Err(CliError::new(format!(
            "--max-edge: {l} is not a positive length"
        ))),
        _ => Ok(()),
    }
}
