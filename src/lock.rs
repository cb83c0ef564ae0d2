//! One writer per directory: the lock a run directory (an evolution, a sweep cell, a sweep, a merged
//! sweep) is held under by whatever writes it. It is the operating system's lock on the file `.lock`
//! in the directory (`File::try_lock`: flock on Unix), so a process killed with SIGKILL leaves no stale
//! lock, and the file says who holds it (pid and start time) for the message a second writer gets.
//! Readers (`ctf ciao`, `ctf master`, a genome read from `RUN/hall.jsonl@G`, the Python loaders) take no
//! lock: every file they read is written whole (atomically) or appended a whole line at a time.
//!
//! Within one process the lock is shared: taking it again for a directory this process holds gives
//! another handle on the same lock (`ctf evolve` holds its directory from start to end, and the run
//! directory it opens inside takes it too).

use anyhow::{bail, Context, Result};
use std::collections::HashMap;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, Weak};

/// The name of the lock file in a locked directory.
pub const LOCK_FILE: &str = ".lock";

/// A held lock; released when the last handle of this process on it is dropped (or the process ends).
#[derive(Clone, Debug)]
pub struct DirLock {
    held: Arc<Held>,
}

#[derive(Debug)]
struct Held {
    dir: PathBuf,
    _file: File,
}

/// The locks this process holds, by canonical directory.
fn held() -> &'static Mutex<HashMap<PathBuf, Weak<Held>>> {
    static HELD: OnceLock<Mutex<HashMap<PathBuf, Weak<Held>>>> = OnceLock::new();
    HELD.get_or_init(Default::default)
}

impl DirLock {
    /// Take the lock of `dir`, created if it does not exist ([`DirLock::take`] otherwise).
    pub fn create(dir: &Path) -> Result<DirLock> {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        DirLock::take(dir)
    }

    /// Take the lock of the existing directory `dir`, or refuse at once, naming the directory and the
    /// process that holds it. Nothing in the directory but the lock file is touched.
    pub fn take(dir: &Path) -> Result<DirLock> {
        let canonical = dir.canonicalize().with_context(|| format!("{}: cannot resolve", dir.display()))?;
        let mut map = held().lock().unwrap_or_else(|p| p.into_inner());
        if let Some(h) = map.get(&canonical).and_then(Weak::upgrade) {
            return Ok(DirLock { held: h });
        }
        let path = canonical.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("{}: cannot open the lock file", path.display()))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let holder = if holder.is_empty() { "another process".to_string() } else { holder.to_string() };
                bail!(
                    "{} is in use: {holder} is writing it (one writer at a time; wait for it to finish, or choose another --out)",
                    dir.display()
                );
            }
            Err(TryLockError::Error(e)) => return Err(e).with_context(|| format!("{}: cannot lock", path.display())),
        }
        let started = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        let who = format!("ctf (pid {}, started at {started} s since 1970)\n", std::process::id());
        // best effort: the lock holds without it (a full disk must not stop a run that could resume)
        let _ = file.set_len(0).and_then(|_| file.rewind()).and_then(|_| file.write_all(who.as_bytes()));
        let held = Arc::new(Held { dir: canonical.clone(), _file: file });
        map.retain(|_, w| w.strong_count() > 0);
        map.insert(canonical, Arc::downgrade(&held));
        Ok(DirLock { held })
    }

    /// The directory held.
    pub fn dir(&self) -> &Path {
        &self.held.dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_directory_is_shared_within_the_process_and_free_again_when_dropped() {
        let d = std::env::temp_dir().join(format!("ctf-lock-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        assert!(DirLock::take(&d).is_err(), "no such directory");
        let a = DirLock::create(&d).unwrap();
        let b = DirLock::take(&d.join("..").join(d.file_name().unwrap())).unwrap();
        assert_eq!(a.dir(), b.dir());
        // another open file description (as another process has) is refused while it is held
        let other = File::options().read(true).write(true).open(d.join(LOCK_FILE)).unwrap();
        assert!(matches!(other.try_lock(), Err(TryLockError::WouldBlock)));
        let text = std::fs::read_to_string(d.join(LOCK_FILE)).unwrap();
        assert!(text.contains(&format!("pid {}", std::process::id())), "{text}");
        drop((a, b));
        other.try_lock().unwrap();
        std::fs::remove_dir_all(&d).ok();
    }
}
