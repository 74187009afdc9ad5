//! Every file the `friq` binary writes goes through [`write()`]: the new contents go to a
//! temporary file beside the target, are flushed to the disk and renamed over the old file, so
//! an existing output is replaced only by a complete new one, whatever fails or kills the writer.
//! [`dir::Staged`] does the same for a directory of outputs (the study's).

use crate::error::HostError;
use std::fs::{File, Permissions};
use std::io::Write;
use std::path::Path;

pub mod dir;

/// What is at an output path before it is written.
enum Target {
    /// Nothing: a new file.
    Absent,
    /// A regular file, replaced whole; the new one gets its permissions.
    Regular(Permissions),
    /// A device or a FIFO (`/dev/null`): nothing to replace, so it is written in place.
    Special,
}

fn refused(path: &Path, why: &str) -> HostError {
    HostError::Io {
        path: path.display().to_string(),
        message: why.into(),
    }
}

/// What is at `path`; an error naming it if it is a symbolic link (friq replaces outputs and so
/// would replace the link, not write where it points), a directory or a read-only file.
fn target(path: &Path) -> Result<Target, HostError> {
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Target::Absent),
        Err(e) => Err(HostError::io(path, &e)),
        Ok(m) if m.file_type().is_symlink() => Err(refused(
            path,
            "is a symbolic link; friq writes outputs whole and does not follow links (name the file it points to)",
        )),
        Ok(m) if m.is_dir() => Err(refused(path, "is a directory")),
        // Replacing it by a rename would get around its protection.
        Ok(m) if m.permissions().readonly() => Err(refused(path, "is read-only")),
        Ok(m) if m.is_file() => Ok(Target::Regular(m.permissions())),
        Ok(_) => Ok(Target::Special),
    }
}

/// Checks that `path` can be written as an output: its directory exists, and it is not a
/// symbolic link, a directory or a read-only file. For options checked before a long run, so
/// that a mistyped path is refused before the work; [`write()`] checks again.
///
/// # Errors
/// [`HostError::Io`] naming the path.
pub fn check(path: &Path) -> Result<(), HostError> {
    let dir = parent(path);
    if !dir.is_dir() {
        let why = format!("the directory {} does not exist", dir.display());
        return Err(refused(path, &why));
    }
    target(path).map(|_| ())
}

/// The directory a path's temporary file goes into (its own, `.` for a bare file name).
fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `bytes` to `path` whole or not at all: into a temporary file in the same directory,
/// `fsync`, then renamed over `path` and the directory synced. A failure (or a kill) at any
/// point leaves the old file as it was; the temporary file is removed on failure.
///
/// # Errors
/// [`HostError::Io`] naming `path`: a symbolic link, a directory, or what the system said.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), HostError> {
    let io = |e: std::io::Error| HostError::io(path, &e);
    let permissions = match target(path)? {
        Target::Special => {
            let mut file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(io)?;
            return file
                .write_all(bytes)
                .and_then(|()| file.flush())
                .map_err(io);
        }
        Target::Regular(p) => Some(p),
        Target::Absent => None,
    };
    let dir = parent(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // A new output gets the permissions `File::create` would give it (0o666 less the umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(Permissions::from_mode(0o666));
    }
    let mut temp = builder.tempfile_in(dir).map_err(io)?;
    temp.write_all(bytes).map_err(io)?;
    temp.as_file().sync_all().map_err(io)?;
    if let Some(p) = permissions {
        temp.as_file().set_permissions(p).map_err(io)?;
    }
    temp.persist(path).map_err(|e| io(e.error))?;
    sync_dir(dir).map_err(io)
}

/// Flushes a directory's entries (a rename in it) to the disk.
pub(crate) fn sync_dir(dir: &Path) -> std::io::Result<()> {
    // Windows cannot open a directory as a file; its renames are durable as they return.
    if cfg!(unix) {
        File::open(dir)?.sync_all()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leftovers(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_file_is_created_and_replaced_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rules.tsv");
        write(&path, b"old\n").unwrap();
        write(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        assert_eq!(leftovers(dir.path()), ["rules.tsv"]);
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.friq");
        write(&path, b"old").unwrap();
        std::fs::set_permissions(&path, Permissions::from_mode(0o640)).unwrap();
        write(&path, b"new").unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o640);
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_refused_and_its_target_kept() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.tsv");
        let link = dir.path().join("link.tsv");
        std::fs::write(&real, "good").unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        assert!(check(&link).is_err());
        let e = write(&link, b"bad").unwrap_err().to_string();
        assert!(e.starts_with(&link.display().to_string()), "{e}");
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "good");
        // A dangling link too: friq would otherwise create its target.
        std::fs::remove_file(&real).unwrap();
        assert!(write(&link, b"bad").is_err());
        assert!(!real.exists());
    }

    #[test]
    fn a_read_only_file_is_refused_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("kept.tsv");
        std::fs::write(&path, "good").unwrap();
        let mut p = std::fs::metadata(&path).unwrap().permissions();
        p.set_readonly(true);
        std::fs::set_permissions(&path, p).unwrap();
        let e = check(&path).unwrap_err().to_string();
        assert!(e.ends_with("is read-only"), "{e}");
        assert!(write(&path, b"bad").is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "good");
        assert_eq!(leftovers(dir.path()), ["kept.tsv"]);
    }

    #[test]
    fn a_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = write(dir.path(), b"x").unwrap_err().to_string();
        assert!(e.ends_with("is a directory"), "{e}");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn a_missing_directory_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/out.tsv");
        let e = write(&path, b"x").unwrap_err().to_string();
        assert!(e.starts_with(&path.display().to_string()), "{e}");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_device_is_written_in_place() {
        write(Path::new("/dev/null"), b"x").unwrap();
        let e = write(Path::new("/dev/full"), b"x").unwrap_err().to_string();
        assert!(e.starts_with("/dev/full: "), "{e}");
    }
}
