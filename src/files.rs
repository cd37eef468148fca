//! Files in and out: whole-file reads with the path in every error, and atomic writes.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file that could not be read or written, with its path.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl FileError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        FileError::Io {
            path: path.to_owned(),
            source,
        }
    }
}

/// Read a whole text file.
pub(crate) fn read_text(path: &Path) -> Result<String, FileError> {
    fs::read_to_string(path).map_err(|e| FileError::io(path, e))
}

/// Every temporary file this crate writes starts with this: a file being written, or left
/// by a process that was killed while writing it. A resume removes them.
pub const TEMPORARY_PREFIX: &str = ".islands-tmp-";

/// The lock file of a directory that [`lock_dir`] holds.
pub const LOCK_FILE: &str = ".islands.lock";

/// Write a file atomically: the bytes go to a temporary file beside it, which is flushed to
/// disk and then renamed over the target, so a reader sees the old file or the new one,
/// never a half-written one.
///
/// The temporary file has a random name and is created exclusively (`O_EXCL`), so nothing
/// planted at a predictable name (a symbolic link, say) is followed or overwritten. Only a
/// regular file is replaced: a target that is a directory, a device, a pipe, a socket or a
/// symbolic link is refused, and left as it is.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if path.file_name().is_none() {
        return Err(FileError::io(
            path,
            std::io::Error::other("not a file name"),
        ));
    }
    match fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => {
            return Err(FileError::io(
                path,
                std::io::Error::other("not a regular file: refusing to replace it"),
            ));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(FileError::io(path, e)),
    }
    let result = (|| {
        let mut builder = tempfile::Builder::new();
        builder.prefix(TEMPORARY_PREFIX);
        // Read and write for all, less the umask, as a plain create gives (tempfile's own
        // default is the owner's only).
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        let mut tmp = builder.tempfile_in(dir)?;
        tmp.write_all(bytes)?;
        tmp.as_file().sync_all()?;
        tmp.persist(path).map_err(|e| e.error)?;
        Ok(())
    })();
    result.map_err(|e| FileError::io(path, e))
}

/// Remove the temporary files (see [`TEMPORARY_PREFIX`]) directly in `dir`: what a killed
/// writer left. Call it only while holding the directory's lock ([`lock_dir`]), so that no
/// other writer's file is taken.
pub(crate) fn sweep_temporaries(dir: &Path) -> Result<(), FileError> {
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(FileError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| FileError::io(dir, e))?;
        let name = entry.file_name();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && name.to_string_lossy().starts_with(TEMPORARY_PREFIX) {
            let path = entry.path();
            fs::remove_file(&path).map_err(|e| FileError::io(&path, e))?;
        }
    }
    Ok(())
}

/// Whether `name` is one of this crate's own bookkeeping files: the lock or a temporary.
pub fn is_bookkeeping(name: &std::ffi::OsStr) -> bool {
    let name = name.to_string_lossy();
    name == LOCK_FILE || name.starts_with(TEMPORARY_PREFIX)
}

/// An exclusive advisory lock on a directory, held until it is dropped.
#[derive(Debug)]
pub struct DirLock {
    _file: fs::File,
}

/// Take the exclusive lock of `dir` (an advisory lock on its file [`LOCK_FILE`], created if
/// missing), or fail at once if another process holds it. The lock file must be a regular
/// file: a symbolic link is not followed and a pipe is not waited on.
pub fn lock_dir(dir: &Path) -> Result<DirLock, FileError> {
    let path = dir.join(LOCK_FILE);
    let mut options = fs::OpenOptions::new();
    options.create(true).truncate(false).write(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(
        &mut options,
        libc::O_NOFOLLOW | libc::O_NONBLOCK,
    );
    let file = options.open(&path).map_err(|e| FileError::io(&path, e))?;
    let regular = file.metadata().is_ok_and(|m| m.is_file());
    if !regular {
        return Err(FileError::io(
            &path,
            std::io::Error::other("not a regular file"),
        ));
    }
    match file.try_lock() {
        Ok(()) => Ok(DirLock { _file: file }),
        Err(fs::TryLockError::WouldBlock) => Err(FileError::io(
            dir,
            std::io::Error::other("in use by another islands process; wait for it to end"),
        )),
        Err(fs::TryLockError::Error(e)) => Err(FileError::io(&path, e)),
    }
}

/// What is wrong with a TOML file's text, on one line: `line N: ` where the parser knows it,
/// then the key and value written on that line (when it holds one, so that a value of the
/// wrong type is named by its key), then the parser's message.
pub(crate) fn toml_problem(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim().replace('\n', " ");
    let Some(start) = e.span().map(|s| s.start) else {
        return message;
    };
    let before = text.get(..start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let written = text.lines().nth(line - 1).unwrap_or("").trim();
    // A missing key has no line of its own: the parser points at its table's header, or
    // at the start of the file for a top-level key, which names nothing.
    if message.starts_with("missing field") {
        return if written.starts_with('[') {
            format!("line {line} ({written}): {message}")
        } else {
            message
        };
    }
    match written.split_once('=') {
        Some((key, value)) if !written.starts_with(['[', '#']) => {
            let value: String = value.trim().chars().take(40).collect();
            format!("line {line}: {} = {value}: {message}", key.trim())
        }
        _ => format!("line {line}: {message}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(read_text(&p).unwrap(), "two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn only_a_regular_file_is_replaced_and_no_link_is_followed() {
        let dir = tempfile::tempdir().unwrap();
        // A symbolic link at the target is refused, and its target is untouched.
        let victim = dir.path().join("victim.txt");
        fs::write(&victim, "precious").unwrap();
        let link = dir.path().join("out.json");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err().to_string();
        assert!(e.contains("out.json"), "{e}");
        assert_eq!(read_text(&victim).unwrap(), "precious");
        // A directory, and a device, are refused.
        let sub = dir.path().join("sub");
        fs::create_dir(&sub).unwrap();
        assert!(write_atomic(&sub, b"x").is_err());
        assert!(sub.is_dir());
        assert!(write_atomic(Path::new("/dev/null"), b"x").is_err());
        // Nothing is left behind.
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
    }

    #[cfg(unix)]
    #[test]
    fn a_written_file_has_a_plain_files_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain.txt");
        fs::File::create(&plain).unwrap();
        let ours = dir.path().join("ours.txt");
        write_atomic(&ours, b"x").unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&ours), mode(&plain));
    }

    #[cfg(unix)]
    #[test]
    fn a_lock_file_that_is_a_link_or_a_pipe_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let elsewhere = dir.path().join("elsewhere");
        std::os::unix::fs::symlink(&elsewhere, dir.path().join(LOCK_FILE)).unwrap();
        assert!(lock_dir(dir.path()).is_err());
        assert!(!elsewhere.exists());
        let piped = tempfile::tempdir().unwrap();
        let fifo = piped.path().join(LOCK_FILE);
        assert!(
            std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap()
                .success()
        );
        assert!(lock_dir(piped.path()).is_err());
    }

    #[test]
    fn a_sweep_removes_temporaries_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join(format!("{TEMPORARY_PREFIX}abc")), "half").unwrap();
        fs::write(dir.path().join("run-000.json"), "{}").unwrap();
        sweep_temporaries(dir.path()).unwrap();
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["run-000.json"]);
        sweep_temporaries(&dir.path().join("missing")).unwrap();
    }

    #[test]
    fn a_locked_directory_is_refused_until_it_is_released() {
        let dir = tempfile::tempdir().unwrap();
        let held = lock_dir(dir.path()).unwrap();
        let e = lock_dir(dir.path()).unwrap_err();
        let why = std::error::Error::source(&e).unwrap().to_string();
        assert!(why.contains("in use"), "{why}");
        drop(held);
        lock_dir(dir.path()).unwrap();
    }

    #[test]
    fn a_toml_problem_names_the_line_and_the_key_written_there() {
        let text = "a = 1.0\nnoise = 12\n";
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct F {
            a: f64,
            noise: bool,
        }
        let e = toml::from_str::<F>(text).unwrap_err();
        let p = toml_problem(text, &e);
        assert!(p.starts_with("line 2: noise = 12: invalid type"), "{p}");
        assert!(!p.contains('\n'));
        let e = toml::from_str::<F>("a = [\n").unwrap_err();
        assert!(toml_problem("a = [\n", &e).starts_with("line "), "{e}");
        // A missing key names no other key; in a table, its table.
        let e = toml::from_str::<F>("a = 1.0\n").unwrap_err();
        assert_eq!(toml_problem("a = 1.0\n", &e), "missing field `noise`");
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            top: u32,
            inner: F,
        }
        let text = "top = 1\n\n[inner]\na = 2.0\n";
        let e = toml::from_str::<Outer>(text).unwrap_err();
        assert_eq!(
            toml_problem(text, &e),
            "line 3 ([inner]): missing field `noise`"
        );
    }

    #[test]
    fn errors_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("missing").join("a.txt");
        let e = write_atomic(&p, b"x").unwrap_err().to_string();
        assert!(e.contains("missing") && e.contains("a.txt"), "{e}");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        let e = read_text(&dir.path().join("nope.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("nope.toml"), "{e}");
    }
}
