//! Output files that appear complete or not at all: every writer writes to a temporary file
//! in the target folder and renames it over the target only when everything is written.
//! This module owns the path checks and the rename; it knows no format.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::{IoError, IoErrorKind};

/// Checks that `path` can be created: its folder exists and is a folder, and `path` is not
/// itself a folder. Callers use it to fail before long work; writers call it again.
///
/// ```
/// use tingrow_io::{check_output_path, IoErrorKind};
/// let err = check_output_path("no/such/folder/mesh.ply".as_ref()).unwrap_err();
/// assert_eq!(err.kind(), IoErrorKind::OutputPath);
/// ```
pub fn check_output_path(path: &Path) -> Result<(), IoError> {
    if is_stdout(path) {
        return Ok(());
    }
    let dir = folder_of(path);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(IoError::new(
                IoErrorKind::OutputPath,
                path,
                format!(
                    "cannot write here: '{}' is a file, not a folder",
                    dir.display()
                ),
            ))
        }
        Err(_) => {
            // The nearest existing ancestor tells whether a regular file is in the way.
            let mut anc = dir.as_path();
            while let Some(parent) = anc.parent() {
                if let Ok(m) = std::fs::metadata(parent) {
                    if !m.is_dir() {
                        return Err(IoError::new(
                            IoErrorKind::OutputPath,
                            path,
                            format!(
                                "cannot write here: '{}' is a file, not a folder",
                                parent.display()
                            ),
                        ));
                    }
                    break;
                }
                anc = parent;
            }
            return Err(IoError::new(
                IoErrorKind::OutputPath,
                path,
                format!(
                    "cannot write here: the folder '{}' does not exist",
                    dir.display()
                ),
            ));
        }
    }
    if path.is_dir() {
        return Err(IoError::new(
            IoErrorKind::OutputPath,
            path,
            "is a folder; give a file name",
        ));
    }
    Ok(())
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes a file through `write`, under a temporary name beside `path` that is renamed to
/// `path` only when `write` succeeded: a failed or interrupted write leaves no partial file.
///
/// ```
/// use std::io::Write;
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("note.txt");
/// tingrow_io::write_file_atomically(&path, |w| w.write_all(b"complete"))?;
/// assert_eq!(std::fs::read(&path).unwrap(), b"complete");
/// # Ok(()) }
/// ```
pub fn write_file_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    let file = pending.file()?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    write(&mut w).map_err(write_err(path))?;
    std::io::Write::flush(&mut w).map_err(write_err(path))?;
    drop(w);
    pending.commit()
}

/// True for the path `-`, which writers take as standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// A file being written under a temporary name beside its final path, or standard output
/// when the path is `-` (nothing to rename then; a failed write leaves what was written).
pub(crate) struct PendingFile {
    temp: Option<NamedTempFile>,
    path: PathBuf,
}

/// Where a [`PendingFile`]'s bytes go, counting them for progress reports.
pub(crate) struct Sink<'a> {
    out: Out,
    written: u64,
    next_report: u64,
    progress: Option<(&'a dyn tingrow::Control, u64)>,
}

enum Out {
    File(File),
    Stdout(std::io::Stdout),
}

/// Bytes between two progress reports.
const REPORT_EVERY: u64 = 1 << 22;

impl std::io::Write for Sink<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = match &mut self.out {
            Out::File(f) => f.write(buf)?,
            Out::Stdout(s) => s.write(buf)?,
        };
        self.written += n as u64;
        if self.written >= self.next_report {
            self.next_report = self.written + REPORT_EVERY;
            if let Some((control, total)) = self.progress {
                let total = total.max(self.written);
                if !control.keep_going(self.written, total) {
                    return Err(std::io::Error::other("cancelled"));
                }
            }
        }
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.out {
            Out::File(f) => f.flush(),
            Out::Stdout(s) => s.flush(),
        }
    }
}

impl PendingFile {
    /// Creates the temporary file (hidden name `.NAME.XXXXXX` in the target folder).
    pub(crate) fn create(path: &Path) -> Result<PendingFile, IoError> {
        if is_stdout(path) {
            return Ok(PendingFile {
                temp: None,
                path: path.to_path_buf(),
            });
        }
        check_output_path(path)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".partial");
        #[cfg(unix)]
        {
            // Temporary files are private (0600); the finished file gets the usual mode.
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666 & !umask()));
        }
        let temp = builder
            .tempfile_in(folder_of(path))
            .map_err(|e| IoError::from_io(path, e))?;
        Ok(PendingFile {
            temp: Some(temp),
            path: path.to_path_buf(),
        })
    }

    /// A buffered writer on the temporary file (or standard output).
    pub(crate) fn writer(&self) -> Result<BufWriter<Sink<'static>>, IoError> {
        self.sink(None)
    }

    /// A buffered writer that reports the bytes written (of about `total`) to `control`, and
    /// fails when it asks to stop.
    pub(crate) fn writer_with<'a>(
        &self,
        control: &'a dyn tingrow::Control,
        total: u64,
    ) -> Result<BufWriter<Sink<'a>>, IoError> {
        self.sink(Some((control, total)))
    }

    fn sink<'a>(
        &self,
        progress: Option<(&'a dyn tingrow::Control, u64)>,
    ) -> Result<BufWriter<Sink<'a>>, IoError> {
        let out = match &self.temp {
            Some(temp) => Out::File(
                temp.as_file()
                    .try_clone()
                    .map_err(|e| IoError::from_io(&self.path, e))?,
            ),
            None => Out::Stdout(std::io::stdout()),
        };
        Ok(BufWriter::with_capacity(
            1 << 20,
            Sink {
                out,
                written: 0,
                next_report: REPORT_EVERY,
                progress,
            },
        ))
    }

    /// The temporary file itself, for writers that seek (LAS); standard output is refused.
    pub(crate) fn file(&self) -> Result<File, IoError> {
        match &self.temp {
            Some(temp) => temp
                .as_file()
                .try_clone()
                .map_err(|e| IoError::from_io(&self.path, e)),
            None => Err(IoError::new(
                IoErrorKind::Unsupported,
                &self.path,
                "this format cannot be written to standard output; give a file name",
            )),
        }
    }

    /// The temporary file's path (for writers that open it themselves, like SQLite); `None`
    /// for standard output.
    pub(crate) fn temp_path(&self) -> Option<&Path> {
        self.temp.as_ref().map(|t| t.path())
    }

    /// The final path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes to disk and renames the temporary file to the final path.
    pub(crate) fn commit(self) -> Result<(), IoError> {
        let path = self.path;
        let Some(temp) = self.temp else {
            return Ok(());
        };
        temp.as_file()
            .sync_all()
            .map_err(|e| IoError::from_io(&path, e))?;
        temp.persist(&path)
            .map_err(|e| IoError::from_io(&path, e.error))?;
        Ok(())
    }
}

/// The process's file-creation mask (Linux reports it in /proc; elsewhere the common 022).
#[cfg(unix)]
fn umask() -> u32 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Umask:"))
                .and_then(|v| u32::from_str_radix(v.trim(), 8).ok())
        })
        .unwrap_or(0o022)
}

/// Maps a write error to an [`IoError`] about `path`.
pub(crate) fn write_err(path: &Path) -> impl Fn(std::io::Error) -> IoError + '_ {
    move |e| IoError::from_io(path, e)
}
