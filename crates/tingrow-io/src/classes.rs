//! ASPRS LAS 1.4 point classes by name: the standard codes of the LAS 1.4 specification
//! (R15, Table 17, "ASPRS Standard Point Classes (Point Data Record Formats 6-10)"), named in
//! kebab case for the command line and Python. Codes 8 and 12 are reserved in LAS 1.4 (they
//! were "model key-point" and "overlap" in LAS 1.2) and 23–255 have no standard name; they are
//! used by number.

/// Every standard class: kebab-case name and code.
pub const CLASS_NAMES: &[(&str, u8)] = &[
    ("never-classified", 0),
    ("unclassified", 1),
    ("ground", 2),
    ("low-vegetation", 3),
    ("medium-vegetation", 4),
    ("high-vegetation", 5),
    ("building", 6),
    ("low-point", 7),
    ("water", 9),
    ("rail", 10),
    ("road-surface", 11),
    ("wire-guard", 13),
    ("wire-conductor", 14),
    ("transmission-tower", 15),
    ("wire-connector", 16),
    ("bridge-deck", 17),
    ("high-noise", 18),
    ("overhead-structure", 19),
    ("ignored-ground", 20),
    ("snow", 21),
    ("temporal-exclusion", 22),
];

/// The code of a class given by name (`ground`, `Low-Vegetation`; `_` and spaces are taken
/// as `-`) or by number (`0`–`255`).
///
/// ```
/// assert_eq!(tingrow_io::class_code("ground"), Some(2));
/// assert_eq!(tingrow_io::class_code("road_surface"), Some(11));
/// assert_eq!(tingrow_io::class_code("9"), Some(9));
/// assert_eq!(tingrow_io::class_code("grass"), None);
/// ```
pub fn class_code(name: &str) -> Option<u8> {
    let name = name.trim();
    if let Ok(code) = name.parse::<u8>() {
        return Some(code);
    }
    let key: String = name
        .chars()
        .map(|c| match c {
            '_' | ' ' => '-',
            c => c.to_ascii_lowercase(),
        })
        .collect();
    CLASS_NAMES.iter().find(|(n, _)| *n == key).map(|&(_, c)| c)
}

/// The standard name of a class code, if it has one.
pub fn class_name(code: u8) -> Option<&'static str> {
    CLASS_NAMES
        .iter()
        .find(|&&(_, c)| c == code)
        .map(|&(n, _)| n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_codes_round_trip() {
        for &(name, code) in CLASS_NAMES {
            assert_eq!(class_code(name), Some(code));
            assert_eq!(class_name(code), Some(name));
        }
        assert_eq!(class_code("256"), None);
        assert_eq!(class_code(""), None);
        assert_eq!(class_name(8), None);
    }
}
