//! The INPUT list every command that reads points accepts, expanded into files: a file is
//! itself, a folder stands for every `.las`/`.laz` file directly inside it, and a pattern with
//! `*`, `?` or `[` (quoted, so that the shell leaves it alone) stands for the files it matches
//! (the `glob` crate). Each folder's and each pattern's files are sorted by name; the INPUTs
//! keep the order given.

use std::path::{Path, PathBuf};

use crate::error::{IoError, IoErrorKind};

/// True if a name is a LAS or LAZ file name (case-insensitive extension).
fn is_las_name(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("las") || e.eq_ignore_ascii_case("laz"))
}

/// The `.las`/`.laz` files directly inside `dir`, sorted by name.
fn folder_files(dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| IoError::from_io(dir, e))? {
        let entry = entry.map_err(|e| IoError::from_io(dir, e))?;
        let path = entry.path();
        if is_las_name(&path) && path.is_file() {
            files.push(path);
        }
    }
    if files.is_empty() {
        return Err(IoError::new(
            IoErrorKind::NotFound,
            dir,
            "this folder holds no .las or .laz file",
        ));
    }
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    Ok(files)
}

/// True if `s` has a glob metacharacter.
fn is_pattern(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// Expands INPUTs into point or mesh files, in the order given: a folder becomes its
/// `.las`/`.laz` files sorted by name; a pattern that is not itself an existing file becomes
/// the files it matches, sorted by path (a matched folder expands like a folder); anything
/// else is kept as it is (its reader reports a missing file). A folder without LAS/LAZ files
/// and a pattern that matches nothing are errors of kind `not-found`; a malformed pattern is
/// `invalid-option`.
///
/// ```
/// use tingrow_io::expand_inputs;
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// for name in ["b.laz", "a.las", "notes.txt"] {
///     std::fs::write(dir.path().join(name), b"").unwrap();
/// }
/// let files = expand_inputs(&[dir.path()])?;
/// assert_eq!(files, vec![dir.path().join("a.las"), dir.path().join("b.laz")]);
/// let pattern = dir.path().join("*.txt");
/// assert_eq!(expand_inputs(&[&pattern])?, vec![dir.path().join("notes.txt")]);
/// # Ok(()) }
/// ```
pub fn expand_inputs<P: AsRef<Path>>(inputs: &[P]) -> Result<Vec<PathBuf>, IoError> {
    let mut out = Vec::with_capacity(inputs.len());
    for input in inputs {
        let input = input.as_ref();
        if input.is_dir() {
            out.extend(folder_files(input)?);
            continue;
        }
        let text = input.to_string_lossy();
        if input.exists() || !is_pattern(&text) {
            out.push(input.to_path_buf());
            continue;
        }
        let matches = glob::glob(&text).map_err(|e| {
            IoError::new(
                IoErrorKind::InvalidOption,
                input,
                format!("not a valid pattern: {}", e.msg),
            )
        })?;
        let mut found = Vec::new();
        for m in matches {
            let path = m.map_err(|e| {
                let p = e.path().to_path_buf();
                IoError::from_io(&p, e.into())
            })?;
            found.push(path);
        }
        if found.is_empty() {
            return Err(IoError::new(
                IoErrorKind::NotFound,
                input,
                "no file matches this pattern",
            ));
        }
        found.sort();
        for path in found {
            if path.is_dir() {
                out.extend(folder_files(&path)?);
            } else {
                out.push(path);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_and_patterns_expand_sorted_and_in_the_order_given() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir(d.join("tiles")).unwrap();
        for name in [
            "tiles/c.LAZ",
            "tiles/a.las",
            "tiles/b.csv",
            "z.csv",
            "y.csv",
        ] {
            std::fs::write(d.join(name), b"").unwrap();
        }
        std::fs::create_dir(d.join("tiles/sub.las")).unwrap(); // a folder, not a file
        let got = expand_inputs(&[d.join("z.csv"), d.join("tiles"), d.join("*.csv")]).unwrap();
        assert_eq!(
            got,
            vec![
                d.join("z.csv"),
                d.join("tiles/a.las"),
                d.join("tiles/c.LAZ"),
                d.join("y.csv"),
                d.join("z.csv"),
            ]
        );
        // A missing plain file is kept (its reader says not-found).
        assert_eq!(
            expand_inputs(&[d.join("missing.laz")]).unwrap(),
            vec![d.join("missing.laz")]
        );
        let e = expand_inputs(&[d.join("*.laz")]).unwrap_err();
        assert_eq!(e.kind(), IoErrorKind::NotFound);
        std::fs::create_dir(d.join("empty")).unwrap();
        let e = expand_inputs(&[d.join("empty")]).unwrap_err();
        assert_eq!(e.kind(), IoErrorKind::NotFound);
        assert!(e.to_string().contains("no .las or .laz"), "{e}");
        let e = expand_inputs(&[d.join("[a")]).unwrap_err();
        assert_eq!(e.kind(), IoErrorKind::InvalidOption);
    }
}
