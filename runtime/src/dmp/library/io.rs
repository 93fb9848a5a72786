//! Reading and writing files: [`parse`], [`load`], the atomic [`save`], [`LibraryError`], and
//! the RFC 3339 dates of the training record.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use super::validate::{supported_list, unsupported};
use super::{DmpFile, FORMAT, FormatError, SUPPORTED_VERSIONS, Taught};

/// Why a DMP file could not be read or written. Every message starts with the file's path.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The file cannot be read (missing, a directory, no permission, not UTF-8).
    #[error("{}: cannot read the DMP file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// The file cannot be written.
    #[error("{}: cannot write the DMP file: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// The file is not JSON.
    #[error("{}: line {line}, column {column}: not valid JSON: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The JSON ends early.
    #[error(
        "{}: line {line}, column {column}: the file ends in the middle of the JSON (truncated?): {message}",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The JSON does not have the fields of a DMP file (missing field, wrong type).
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Content {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message, e.g. "missing field `tau`".
        message: String,
    },
    /// The content is inconsistent, or not a taskc DMP file of a supported version.
    #[error("{}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: FormatError,
    },
}

/// Splits a serde_json error into its message (without " at line L column C"), line and column.
fn json_parts(e: &serde_json::Error) -> (String, usize, usize) {
    let (line, column) = (e.line(), e.column());
    let text = e.to_string();
    let suffix = format!(" at line {line} column {column}");
    let message = text.strip_suffix(&suffix).unwrap_or(&text).to_string();
    (message, line, column)
}

/// Parses and checks the text of a DMP file; `path` is only used in errors.
pub fn parse(path: &Path, text: &str) -> Result<DmpFile, LibraryError> {
    let path_buf = || path.to_path_buf();
    // First as plain JSON: syntax errors and truncation, then `format` and `version`, which
    // must be judged before the rest (another format or version may have other fields).
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        let (message, line, column) = json_parts(&e);
        if e.is_eof() {
            LibraryError::Truncated {
                path: path_buf(),
                line,
                column,
                message,
            }
        } else {
            LibraryError::Syntax {
                path: path_buf(),
                line,
                column,
                message,
            }
        }
    })?;
    let invalid = |problem| LibraryError::Invalid {
        path: path_buf(),
        problem,
    };
    let Some(object) = value.as_object() else {
        return Err(invalid(FormatError::WrongFormat {
            found: format!(
                "missing (the file holds a JSON {}, not an object)",
                json_type(&value)
            ),
        }));
    };
    match object.get("format") {
        Some(serde_json::Value::String(s)) if s == FORMAT => {}
        Some(other) => {
            return Err(invalid(FormatError::WrongFormat {
                found: other.to_string(),
            }));
        }
        None => {
            return Err(invalid(FormatError::WrongFormat {
                found: "missing".to_string(),
            }));
        }
    }
    match object.get("version") {
        Some(v)
            if v.as_u64()
                .is_some_and(|n| SUPPORTED_VERSIONS.iter().any(|s| u64::from(*s) == n)) => {}
        Some(other) => return Err(invalid(unsupported(other.to_string()))),
        None => {
            return Err(invalid(FormatError::NoVersion {
                supported: supported_list(),
            }));
        }
    }
    // Then typed, from the text again so that errors carry the line and column.
    let file: DmpFile = serde_json::from_str(text).map_err(|e| {
        let (message, line, column) = json_parts(&e);
        LibraryError::Content {
            path: path_buf(),
            line,
            column,
            message,
        }
    })?;
    file.to_taught().map_err(invalid)?;
    Ok(file)
}

fn json_type(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "boolean",
        serde_json::Value::Number(_) => "number",
        serde_json::Value::String(_) => "string",
        serde_json::Value::Array(_) => "array",
        serde_json::Value::Object(_) => "object",
    }
}

/// Reads and checks a DMP file.
pub fn load(path: &Path) -> Result<DmpFile, LibraryError> {
    let text = crate::files::read_text(path, crate::files::MAX_DMP_BYTES, "a DMP file").map_err(
        |source| LibraryError::Read {
            path: path.to_path_buf(),
            source,
        },
    )?;
    parse(path, &text)
}

/// Reads a DMP file and rebuilds its primitive.
pub fn load_taught(path: &Path) -> Result<(DmpFile, Taught), LibraryError> {
    let file = load(path)?;
    let taught = file.to_taught().map_err(|problem| LibraryError::Invalid {
        path: path.to_path_buf(),
        problem,
    })?;
    Ok((file, taught))
}

/// Distinguishes the temporary files of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Checks `file` and writes it to `path` atomically: into a temporary file in the same
/// directory, flushed to disk, then renamed over `path`. On any error the temporary file is
/// removed and an existing `path` is left as it was; the temporary files of earlier writes that
/// were killed are removed first ([`crate::files::remove_stale_temps`]). Callers writing a
/// user's path check it first ([`crate::files::check_output`]).
pub fn save(path: &Path, file: &DmpFile) -> Result<(), LibraryError> {
    let write_error = |source| LibraryError::Write {
        path: path.to_path_buf(),
        source,
    };
    file.to_taught().map_err(|problem| LibraryError::Invalid {
        path: path.to_path_buf(),
        problem,
    })?;
    let mut text =
        serde_json::to_string_pretty(file).map_err(|e| write_error(io::Error::other(e)))?;
    text.push('\n');
    let name = path.file_name().ok_or_else(|| {
        write_error(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path does not name a file",
        ))
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    // The new file replaces `path` by a rename: never a device, a FIFO or a directory.
    if let Ok(meta) = fs::symlink_metadata(path)
        && !meta.is_file()
        && !meta.file_type().is_symlink()
    {
        return Err(write_error(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "it is {}, which a DMP file cannot replace",
                crate::files::describe(&meta.file_type())
            ),
        )));
    }
    // What an earlier, killed write of this file left behind.
    crate::files::remove_stale_temps(path);
    let (temp_path, mut temp) = create_temp(&dir, &name.to_string_lossy()).map_err(write_error)?;
    let result = (|| {
        temp.write_all(text.as_bytes())?;
        if let Ok(meta) = fs::metadata(path)
            && meta.is_file()
        {
            // Keep the permissions of the file being replaced.
            temp.set_permissions(meta.permissions())?;
        }
        temp.sync_all()?;
        drop(temp);
        fs::rename(&temp_path, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&temp_path);
        return Err(write_error(e));
    }
    sync_dir(&dir);
    Ok(())
}

/// Creates a new, uniquely named temporary file `.NAME.PID.N.tmp` in `dir`.
fn create_temp(dir: &Path, name: &str) -> io::Result<(PathBuf, fs::File)> {
    let mut last = None;
    for _ in 0..100 {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let temp = dir.join(format!(".{name}.{}.{n}.{nanos}.tmp", std::process::id()));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(f) => return Ok((temp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no temporary file name is free")))
}

/// Flushes a directory entry (the rename) to disk where the platform allows it; best effort.
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// `time` as RFC 3339 in UTC, to the second (truncated toward the past): `YYYY-MM-DDTHH:MM:SSZ`.
pub fn rfc3339_utc(time: SystemTime) -> String {
    let at = time::OffsetDateTime::from(time);
    let at = at.replace_nanosecond(0).unwrap_or(at);
    // The year is within ±9999 for any SystemTime a file could carry; past it, say so plainly.
    at.format(&time::format_description::well_known::Rfc3339)
        .unwrap_or_else(|e| format!("(time {at} cannot be written as RFC 3339: {e})"))
}

/// The current time, RFC 3339 UTC.
pub fn now_rfc3339() -> String {
    rfc3339_utc(SystemTime::now())
}
