//! A directory of outputs replaced whole (the study's `--out DIR`): the files go into a staging
//! directory beside `DIR`, which then takes `DIR`'s place in one rename, so `DIR` holds the old
//! set or the new one, never a mix. A lock file beside `DIR` keeps a second writer out.
//!
//! Beside `DIR` live `.DIR.lock` (kept: an advisory lock, released by the system when its
//! holder ends, so a killed run leaves no stale lock) and, while a run writes, `.DIR.new-XXXXXX`
//! (the stage; after the swap it holds the old set until removed). A run killed mid-swap may
//! leave these; the next run on `DIR` removes them under the lock.

use super::{parent, refused, sync_dir};
use crate::error::HostError;
use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

/// A staging directory for `target`, holding `target`'s lock until committed or dropped (a
/// dropped stage is removed, leaving `target` as it was).
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    stage: PathBuf,
    _lock: File,
    done: bool,
}

/// The name of `target` in its parent; an error for `.`, `..` or `/`, which cannot be replaced.
fn name(target: &Path) -> Result<String, HostError> {
    match target.file_name() {
        Some(n) => Ok(n.to_string_lossy().into_owned()),
        None => Err(refused(
            target,
            "names no directory that can be replaced (use a name such as `study`)",
        )),
    }
}

/// Whether `entry` is one of the hidden directories of `name` (`.NAME.new-` or `.NAME.old-`
/// and tempfile's six random characters).
fn is_leftover(entry: &str, name: &str, kind: &str) -> bool {
    entry
        .strip_prefix(&format!(".{name}.{kind}-"))
        .is_some_and(|rest| rest.len() == 6 && rest.bytes().all(|b| b.is_ascii_alphanumeric()))
}

impl Staged {
    /// Locks `target` (an error at once if another process holds the lock), checks that it is
    /// absent or a directory holding only regular files named in `outputs` (it is replaced
    /// whole, so nothing else may be lost with it), clears what a killed run left, and creates
    /// the stage. Creates `target`'s parent directories if need be.
    ///
    /// # Errors
    /// [`HostError::Io`] naming the path concerned.
    pub fn begin(target: &Path, outputs: &[&str]) -> Result<Self, HostError> {
        let name = name(target)?;
        let dir = parent(target);
        std::fs::create_dir_all(dir).map_err(|e| HostError::io(dir, &e))?;
        let lock_path = target.with_file_name(format!(".{name}.lock"));
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|e| HostError::io(&lock_path, &e))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(refused(
                    target,
                    &format!(
                        "another friq process is writing it (it holds {}); wait for it to end or choose another --out",
                        lock_path.display()
                    ),
                ))
            }
            Err(TryLockError::Error(e)) => return Err(HostError::io(&lock_path, &e)),
        }
        recover(target, dir, &name)?;
        check_replaceable(target, outputs)?;
        let stage = tempfile::Builder::new()
            .prefix(&format!(".{name}.new-"))
            .tempdir_in(dir)
            .map_err(|e| HostError::io(dir, &e))?
            .keep();
        Ok(Staged {
            target: target.to_path_buf(),
            stage,
            _lock: lock,
            done: false,
        })
    }

    /// The staging directory: write the outputs here (through [`super::write()`]).
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// Puts the stage in `target`'s place (with `target`'s permissions) in one rename, then
    /// removes the old set and releases the lock.
    ///
    /// # Errors
    /// [`HostError::Io`] naming the path concerned; `target` is then as it was.
    pub fn commit(mut self) -> Result<(), HostError> {
        let (stage, target) = (&self.stage, &self.target);
        sync_dir(stage).map_err(|e| HostError::io(stage, &e))?;
        match std::fs::symlink_metadata(target) {
            Ok(old) => {
                std::fs::set_permissions(stage, old.permissions())
                    .map_err(|e| HostError::io(stage, &e))?;
                swap(stage, target)?;
                // The stage now holds the old set; a failure to remove it is cleared next run.
                let _ = std::fs::remove_dir_all(stage);
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::rename(stage, target).map_err(|e| HostError::io(target, &e))?;
            }
            Err(e) => return Err(HostError::io(target, &e)),
        }
        self.done = true;
        sync_dir(parent(target)).map_err(|e| HostError::io(target, &e))
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

/// Refuses a `target` whose replacement would lose something: a link, a file, or a directory
/// holding anything but regular files named in `outputs`.
fn check_replaceable(target: &Path, outputs: &[&str]) -> Result<(), HostError> {
    let meta = match std::fs::symlink_metadata(target) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(HostError::io(target, &e)),
        Ok(m) => m,
    };
    if meta.file_type().is_symlink() {
        return Err(refused(
            target,
            "is a symbolic link; friq replaces the directory whole and does not follow links",
        ));
    }
    if !meta.is_dir() {
        return Err(refused(target, "is not a directory"));
    }
    for entry in std::fs::read_dir(target).map_err(|e| HostError::io(target, &e))? {
        let entry = entry.map_err(|e| HostError::io(target, &e))?;
        let file = entry.file_name().to_string_lossy().into_owned();
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if !(regular && outputs.contains(&file.as_str())) {
            return Err(refused(
                target,
                &format!(
                    "holds `{file}`, which is not one of the outputs; the directory is replaced whole, so use a new or an empty one"
                ),
            ));
        }
    }
    Ok(())
}

/// Clears what a run killed on `target` left beside it (under the lock, so no run is using it):
/// an old set put aside by [`swap`]'s fallback goes back if `target` is missing, stages go.
fn recover(target: &Path, dir: &Path, name: &str) -> Result<(), HostError> {
    let entries = std::fs::read_dir(dir).map_err(|e| HostError::io(dir, &e))?;
    let mut stale: Vec<(PathBuf, bool)> = Vec::new();
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if is_leftover(&file, name, "old") {
            stale.push((entry.path(), true));
        } else if is_leftover(&file, name, "new") {
            stale.push((entry.path(), false));
        }
    }
    for (path, old) in stale {
        if old && std::fs::symlink_metadata(target).is_err() {
            std::fs::rename(&path, target).map_err(|e| HostError::io(target, &e))?;
        } else {
            let _ = std::fs::remove_dir_all(&path);
        }
    }
    Ok(())
}

/// Exchanges the directories `stage` and `target` atomically where the system can (Linux's
/// `renameat2(RENAME_EXCHANGE)`), else in two renames with the old set put aside as
/// `.NAME.old-XXXXXX` (restored by [`recover`] if a kill falls between them). Afterwards
/// `stage` holds the old set.
fn swap(stage: &Path, target: &Path) -> Result<(), HostError> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        match renameat_with(CWD, stage, CWD, target, RenameFlags::EXCHANGE) {
            Ok(()) => return Ok(()),
            // A file system without the exchange: the fallback below.
            Err(rustix::io::Errno::INVAL | rustix::io::Errno::NOSYS) => {}
            Err(e) => return Err(HostError::io(target, &e.into())),
        }
    }
    swap_in_two_renames(stage, target)
}

fn swap_in_two_renames(stage: &Path, target: &Path) -> Result<(), HostError> {
    let name = name(target)?;
    let dir = parent(target);
    let aside = tempfile::Builder::new()
        .prefix(&format!(".{name}.old-"))
        .tempdir_in(dir)
        .map_err(|e| HostError::io(dir, &e))?
        .keep();
    let io = |e: std::io::Error| HostError::io(target, &e);
    std::fs::rename(target, &aside).map_err(io)?;
    if let Err(e) = std::fs::rename(stage, target) {
        let _ = std::fs::rename(&aside, target);
        return Err(io(e));
    }
    std::fs::rename(&aside, stage).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    const OUTPUTS: [&str; 2] = ["a.csv", "b.md"];

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn write_set(target: &Path, text: &str) {
        let staged = Staged::begin(target, &OUTPUTS).unwrap();
        for f in OUTPUTS {
            super::super::write(&staged.path().join(f), text.as_bytes()).unwrap();
        }
        staged.commit().unwrap();
    }

    #[test]
    fn a_set_is_created_then_replaced_whole() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        write_set(&target, "one");
        write_set(&target, "two");
        assert_eq!(names(&target), OUTPUTS);
        assert_eq!(std::fs::read_to_string(target.join("b.md")).unwrap(), "two");
        // Only the directory and its lock remain beside.
        assert_eq!(names(root.path()), [".out.lock", "out"]);
    }

    #[test]
    fn a_dropped_stage_leaves_the_old_set() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        write_set(&target, "one");
        let staged = Staged::begin(&target, &OUTPUTS).unwrap();
        super::super::write(&staged.path().join("a.csv"), b"half").unwrap();
        drop(staged);
        assert_eq!(
            std::fs::read_to_string(target.join("a.csv")).unwrap(),
            "one"
        );
        assert_eq!(names(root.path()), [".out.lock", "out"]);
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_lock() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        let first = Staged::begin(&target, &OUTPUTS).unwrap();
        let e = Staged::begin(&target, &OUTPUTS).unwrap_err().to_string();
        assert!(e.contains("another friq process is writing it"), "{e}");
        first.commit().unwrap();
        // Released with the first: the next one goes ahead.
        Staged::begin(&target, &OUTPUTS).unwrap();
    }

    #[test]
    fn foreign_contents_links_and_files_are_refused() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("notes.txt"), "mine").unwrap();
        let e = Staged::begin(&target, &OUTPUTS).unwrap_err().to_string();
        assert!(e.contains("holds `notes.txt`"), "{e}");
        assert_eq!(
            std::fs::read_to_string(target.join("notes.txt")).unwrap(),
            "mine"
        );
        let file = root.path().join("file");
        std::fs::write(&file, "x").unwrap();
        let e = Staged::begin(&file, &OUTPUTS).unwrap_err().to_string();
        assert!(e.ends_with("is not a directory"), "{e}");
        #[cfg(unix)]
        {
            let link = root.path().join("link");
            std::os::unix::fs::symlink(&target, &link).unwrap();
            let e = Staged::begin(&link, &OUTPUTS).unwrap_err().to_string();
            assert!(e.contains("symbolic link"), "{e}");
        }
        assert!(Staged::begin(Path::new("."), &OUTPUTS).is_err());
        assert!(Staged::begin(&root.path().join(".."), &OUTPUTS).is_err());
    }

    #[test]
    fn the_two_rename_fallback_swaps_and_a_kill_between_them_is_undone() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        write_set(&target, "one");
        let stage = root.path().join("stage");
        std::fs::create_dir(&stage).unwrap();
        std::fs::write(stage.join("a.csv"), "two").unwrap();
        swap_in_two_renames(&stage, &target).unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("a.csv")).unwrap(),
            "two"
        );
        assert_eq!(std::fs::read_to_string(stage.join("a.csv")).unwrap(), "one");
        // A kill after the first rename: the set put aside comes back.
        std::fs::rename(&target, root.path().join(".out.old-AbC123")).unwrap();
        drop(Staged::begin(&target, &OUTPUTS).unwrap());
        assert_eq!(
            std::fs::read_to_string(target.join("a.csv")).unwrap(),
            "two"
        );
        assert!(!root.path().join(".out.old-AbC123").exists());
    }

    #[test]
    fn leftovers_are_recognised_exactly() {
        assert!(is_leftover(".study.new-AbC123", "study", "new"));
        assert!(!is_leftover(".study.new-x.new-AbC123", "study", "new"));
        assert!(!is_leftover(".study.new-AbC12", "study", "new"));
        assert!(!is_leftover("study.new-AbC123", "study", "new"));
    }
}
