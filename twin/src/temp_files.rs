//! The registry of live temporary output files (`.railtwin-*.tmp`), so that a
//! process ended by a signal can remove them before it exits.
//!
//! Every temporary file that becomes a result by a rename
//! ([`crate::output::write_atomically`], the streamed tables of a simulator
//! run) is registered while it exists; [`remove_all`] deletes those still
//! registered. A normal drop of a `tempfile::NamedTempFile` removes its file,
//! but `std::process::exit` (what a signal handler ends with) runs no
//! destructors: the registry covers that path.
//!
//! [`persist`] holds the registry's lock across the rename, so a handler that
//! runs at the same time sees either the temporary file (and removes it) or the
//! finished result (and leaves it), never a half-renamed state.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves the list itself intact.
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Registers `path` as a live temporary file.
pub fn register(path: &Path) {
    live().push(path.to_path_buf());
}

/// Forgets `path` (after it was renamed into place or removed).
pub fn unregister(path: &Path) {
    let mut l = live();
    if let Some(i) = l.iter().position(|p| p == path) {
        l.swap_remove(i);
    }
}

/// The temporary files registered now.
pub fn live_paths() -> Vec<PathBuf> {
    live().clone()
}

/// Renames the registered temporary file `tmp` to `path` with the registry
/// locked, then forgets it.
pub fn persist(
    tmp: tempfile::NamedTempFile,
    path: &Path,
) -> Result<std::fs::File, tempfile::PersistError> {
    let mut l = live();
    let tmp_path = tmp.path().to_path_buf();
    let r = tmp.persist(path);
    if r.is_ok() {
        if let Some(i) = l.iter().position(|p| *p == tmp_path) {
            l.swap_remove(i);
        }
    }
    r
}

/// Removes every registered temporary file; returns how many were removed.
/// For a signal handler about to end the process: the registry stays locked
/// (empty) so that no rename can follow. Waits for a rename in progress.
pub fn remove_all() -> usize {
    let mut l = live();
    let mut n = 0;
    for p in l.drain(..) {
        if std::fs::remove_file(&p).is_ok() {
            n += 1;
        }
    }
    // Keep the lock until the process exits: a worker thread must not rename a
    // temporary file (already removed) or create a new one now.
    std::mem::forget(l);
    n
}

/// A registered temporary file in `dir` (`.railtwin-XXXX.tmp`, mode 0644 on
/// Unix like any file the user creates), unregistered again when dropped by
/// [`RegisteredTemp`]'s drop or renamed by [`RegisteredTemp::persist`].
pub struct RegisteredTemp {
    tmp: Option<tempfile::NamedTempFile>,
    path: PathBuf,
}

impl RegisteredTemp {
    /// Creates and registers a temporary file in `dir`.
    pub fn new_in(dir: &Path) -> std::io::Result<RegisteredTemp> {
        let mut builder = tempfile::Builder::new();
        builder.prefix(".railtwin-").suffix(".tmp");
        // A temporary file is private (0600); a result file is for the user to
        // share like any other file they create.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        // Hold the lock from creation to registration: a handler cannot run in
        // between and miss the new file.
        let mut l = live();
        let tmp = builder.tempfile_in(dir)?;
        let path = tmp.path().to_path_buf();
        l.push(path.clone());
        Ok(RegisteredTemp {
            tmp: Some(tmp),
            path,
        })
    }

    /// The open file.
    pub fn as_file(&self) -> &std::fs::File {
        // Present until `persist` consumes `self`.
        self.tmp
            .as_ref()
            .map(|t| t.as_file())
            .unwrap_or_else(|| unreachable!())
    }

    /// The open file, mutably.
    pub fn as_file_mut(&mut self) -> &mut std::fs::File {
        self.tmp
            .as_mut()
            .map(|t| t.as_file_mut())
            .unwrap_or_else(|| unreachable!())
    }

    /// Renames the file to `path` (see [`persist`]).
    pub fn persist(mut self, path: &Path) -> std::io::Result<()> {
        match self.tmp.take() {
            Some(t) => persist(t, path).map(|_| ()).map_err(|e| {
                // The failed rename hands the file back; dropping it removes it.
                let io = e.error;
                drop(e.file);
                unregister(&self.path);
                io
            }),
            None => Ok(()),
        }
    }
}

impl Drop for RegisteredTemp {
    fn drop(&mut self) {
        if let Some(t) = self.tmp.take() {
            drop(t);
            unregister(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_live_file_is_registered_until_renamed_or_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let a = RegisteredTemp::new_in(dir.path()).unwrap();
        let b = RegisteredTemp::new_in(dir.path()).unwrap();
        let (pa, pb) = (a.path.clone(), b.path.clone());
        assert!(live_paths().contains(&pa) && live_paths().contains(&pb));
        a.persist(&dir.path().join("done.csv")).unwrap();
        assert!(!live_paths().contains(&pa));
        assert!(dir.path().join("done.csv").exists());
        drop(b);
        assert!(!live_paths().contains(&pb));
        assert!(!pb.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
