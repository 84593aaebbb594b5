//! Staging paths: the folders and temporary files an output is written into before it is
//! put in place, beside its destination.
//!
//! Each staging path `P` has a lock file `P.lock` beside it, locked for as long as its
//! process writes: a staging path whose lock can be taken belongs to a process that died
//! (killed, or the machine stopped) and is removed by the next run into the same place
//! ([`clear_stale`]). Every live staging path of this process is registered, so that a
//! signal handler can remove them all before the process exits ([`abandon_all`]).

use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};

use crate::error::{Error, io};

/// The part of a staging path's name after its destination's name.
const MARK: &str = ".rspm-staging-";

/// The live staging paths of this process.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set by [`abandon_all`]: no new staging path may start.
static ABANDONED: AtomicBool = AtomicBool::new(false);
/// Distinguishes the staging paths of one process.
static NEXT: AtomicU64 = AtomicU64::new(0);

/// A staging path, locked and registered until dropped (which removes it). It is created
/// and put in place under the registry's lock, so that [`abandon_all`], which takes that
/// lock, never races a creation or a final rename.
#[derive(Debug)]
pub(crate) struct Staging {
    path: PathBuf,
    lock: Option<File>,
}

impl Staging {
    /// A new staging path beside `destination` (`parent/.name.rspm-staging-PID-N`), locked,
    /// registered and made by `create` (a folder, a file), whose result is returned.
    pub(crate) fn beside<T>(
        destination: &Path,
        create: impl FnOnce(&Path) -> std::io::Result<T>,
    ) -> Result<(Self, T), Error> {
        let mut live = registry();
        if ABANDONED.load(Ordering::SeqCst) {
            return Err(Error::Interrupted);
        }
        let (parent, name) = split(destination);
        let mut staged = OsString::from(".");
        staged.push(name);
        staged.push(format!(
            "{MARK}{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let path = parent.join(staged);
        let lock_path = lock_of(&path);
        let lock = File::create(&lock_path).map_err(io(|| {
            format!(
                "cannot write beside {} (in {})",
                destination.display(),
                parent.display()
            )
        }))?;
        lock.lock()
            .map_err(io(|| format!("cannot lock {}", lock_path.display())))?;
        live.push(path.clone());
        let staging = Self {
            path,
            lock: Some(lock),
        };
        drop(live);
        let made = create(&staging.path).map_err(io(|| {
            format!(
                "cannot write beside {} (in {})",
                destination.display(),
                parent.display()
            )
        }))?;
        Ok((staging, made))
    }

    /// Runs `put` (the final rename or exchange) unless the process is being stopped, with
    /// [`abandon_all`] held off until it has run: the output is then either in place whole
    /// or not at all.
    pub(crate) fn put_in_place(
        &self,
        put: impl FnOnce() -> std::io::Result<()>,
    ) -> Result<std::io::Result<()>, Error> {
        let _live = registry();
        if ABANDONED.load(Ordering::SeqCst) {
            return Err(Error::Interrupted);
        }
        Ok(put())
    }

    /// The staging path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        registry().retain(|p| p != &self.path);
        remove(&self.path);
        // Unlocked by closing; the lock file goes last, so that the path is never seen
        // unlocked while it still holds anything.
        drop(self.lock.take());
        let _ = std::fs::remove_file(lock_of(&self.path));
    }
}

/// Removes every live staging path of this process and refuses new ones: for a signal
/// handler, just before the process exits. Files a worker creates meanwhile are caught by
/// a few retries; whatever is left is a stale path the next run removes.
pub fn abandon_all() {
    ABANDONED.store(true, Ordering::SeqCst);
    // Held to the exit: no staging path is created or put in place from now on.
    let live = registry();
    for path in live.iter() {
        for _ in 0..5 {
            remove(path);
            if std::fs::symlink_metadata(path).is_err() {
                break;
            }
        }
        // A path that survived keeps its lock file, so that the next run removes it.
        if std::fs::symlink_metadata(path).is_err() {
            let _ = std::fs::remove_file(lock_of(path));
        }
    }
    std::mem::forget(live);
}

/// Removes the staging paths beside `destination` whose process is gone (their lock is
/// free), returning what was removed.
pub(crate) fn clear_stale(destination: &Path) -> Vec<PathBuf> {
    let (parent, name) = split(destination);
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(MARK);
    let Some(prefix) = prefix.to_str().map(str::to_owned) else {
        return Vec::new();
    };
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(lock_name) = file_name.to_str() else {
            continue;
        };
        let Some(stem) = lock_name.strip_suffix(".lock") else {
            continue;
        };
        if !stem.starts_with(&prefix) {
            continue;
        }
        let lock_path = entry.path();
        let Ok(lock) = File::options().write(true).open(&lock_path) else {
            continue;
        };
        if lock.try_lock().is_ok() {
            let path = parent.join(stem);
            let existed = std::fs::symlink_metadata(&path).is_ok();
            remove(&path);
            let _ = std::fs::remove_file(&lock_path);
            if existed {
                removed.push(path);
            }
        }
    }
    removed
}

/// `path`'s folder and name (`.` for a bare name).
fn split(path: &Path) -> (&Path, &std::ffi::OsStr) {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    (parent, path.file_name().unwrap_or(path.as_os_str()))
}

fn lock_of(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

/// Removes a folder or file at `path`, if any.
fn remove(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

fn registry() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}
