//! The user's files, read and written so that nothing blocks, nothing grows without bound and
//! nothing the user had is lost.
//!
//! - [`read_text`] reads a regular file of at most a stated size. A directory, a named pipe, a
//!   device or a socket is refused before it is opened (reading `/dev/zero` would not end, a
//!   FIFO would block), with a message that says what the path is.
//! - [`check_output`] refuses to write over an input of the same run, and, unless forced, over
//!   anything but a regular file (a symbolic link, a device, a FIFO).
//! - [`remove_stale_temps`] removes the temporary files that a killed atomic write left behind.

use std::fs;
use std::io::{self, Read};
use std::path::Path;

/// The largest `.task` file read, bytes.
pub const MAX_SPEC_BYTES: u64 = 16 << 20;
/// The largest DMP library file read, bytes.
pub const MAX_DMP_BYTES: u64 = 64 << 20;
/// The largest robot model file (URDF) read, bytes.
pub const MAX_MODEL_BYTES: u64 = 64 << 20;
/// The largest demonstration (CSV) read, bytes.
pub const MAX_DEMO_BYTES: u64 = 256 << 20;

/// What a path is, in words, for messages: `a directory`, `a named pipe (FIFO)`, ….
pub fn describe(file_type: &fs::FileType) -> &'static str {
    if file_type.is_file() {
        return "a regular file";
    }
    if file_type.is_dir() {
        return "a directory";
    }
    if file_type.is_symlink() {
        return "a symbolic link";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if file_type.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Reads the regular file at `path` as UTF-8 text of at most `limit` bytes. The errors keep
/// their kind (a missing file is `NotFound`) and say what is wrong in words: `it is a directory,
/// not a regular file`, `it is 70.0 MB, more than the 64.0 MB a DMP file may be`.
pub fn read_text(path: &Path, limit: u64, what: &str) -> io::Result<String> {
    let bytes = read_bytes(path, limit, what)?;
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text (byte {} is invalid)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// [`read_text`] without the UTF-8 check: the file's bytes.
pub fn read_bytes(path: &Path, limit: u64, what: &str) -> io::Result<Vec<u8>> {
    let meta = fs::metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(&meta.file_type()));
    }
    let file = fs::File::open(path)?;
    // The path may have changed between the two looks: judge what was opened.
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(&meta.file_type()));
    }
    if meta.len() > limit {
        return Err(too_large(meta.len(), limit, what));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    // A file that grows while it is read (or lies about its size) still stops at the limit.
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64, limit, what));
    }
    Ok(bytes)
}

fn not_regular(file_type: &fs::FileType) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("it is {}, not a regular file", describe(file_type)),
    )
}

fn too_large(size: u64, limit: u64, what: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!(
            "it is {}, more than the {} {what} may be",
            megabytes(size),
            megabytes(limit)
        ),
    )
}

fn megabytes(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

/// Whether two paths name the same existing file (the same inode on Unix; the same canonical
/// path elsewhere).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (fs::metadata(a), fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (fs::canonicalize(a), fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Checks that `path` may be written as an output (`what`: `the log`, `the DMP file`): it is
/// none of `inputs` (never, even when `force`d: the run reads them), and, unless `force`, it
/// does not exist or is a regular file (not a symbolic link, a directory, a device or a FIFO).
/// The message says what the path is and how to proceed.
pub fn check_output(path: &Path, inputs: &[&Path], force: bool, what: &str) -> Result<(), String> {
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(format!(
            "{}: refusing to write {what} over {}, which this command reads; choose another path",
            path.display(),
            input.display()
        ));
    }
    let Ok(meta) = fs::symlink_metadata(path) else {
        return Ok(()); // Nothing there to lose.
    };
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(format!(
            "{}: cannot write {what}: it is a directory; give a file name",
            path.display()
        ));
    }
    if !kind.is_file() && !force {
        return Err(format!(
            "{}: refusing to write {what}: it is {}; give another path, or --force to write through it",
            path.display(),
            describe(&kind)
        ));
    }
    Ok(())
}

/// Removes the temporary files `.NAME.PID.….tmp` next to `target` that an atomic write of
/// `target` left when its process was killed: those of processes that no longer run (Linux:
/// no `/proc/PID`), or, where that cannot be told, older than an hour. Best effort: returns how
/// many it removed.
pub fn remove_stale_temps(target: &Path) -> usize {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return 0;
    };
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    let Ok(entries) = fs::read_dir(&dir) else {
        return 0;
    };
    let prefix = format!(".{name}.");
    let mut removed = 0;
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".tmp"))
        else {
            continue;
        };
        let Some(pid) = rest.split('.').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid == std::process::id() || !is_stale(pid, &entry) {
            continue;
        }
        if entry.file_type().is_ok_and(|t| t.is_file()) && fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

fn is_stale(pid: u32, entry: &fs::DirEntry) -> bool {
    let proc_root = Path::new("/proc/self");
    if proc_root.exists() {
        return !Path::new(&format!("/proc/{pid}")).exists();
    }
    entry
        .metadata()
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age.as_secs() > 3600)
}

#[cfg(test)]
mod tests;
