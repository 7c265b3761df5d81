//! One writer per results directory, and no stray temporary files.
//!
//! A sweep without shards holds `D/.rollsweep.lock` exclusively; a shard holds it shared
//! (shards of one sweep work side by side) and its own `D/.rollsweep.lock-shard-K-of-N`
//! exclusively; `merge` holds it exclusively. A second writer therefore refuses at once,
//! naming the holder (host and pid, written into the lock file). The locks are `flock`s,
//! which the kernel releases when the process dies, so a lock left by a killed process is
//! simply taken over, with a note. The lock files are removed when released.
//!
//! Temporary files are named `.NAME.tmp-HOST-PID`. A process that holds a directory
//! alone removes every temporary file in it at start; a shard removes those of its own
//! host whose process is gone.

use crate::engine::shard::Shard;
use crate::engine::{Error, Result};
use crate::output::parquet::host;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The main lock file's name.
pub const LOCK_FILE: &str = ".rollsweep.lock";

/// The host and pid a temporary file's name carries.
fn temporary_owner(name: &str) -> Option<(&str, u32)> {
    let rest = &name[name.find(".tmp-")? + 5..];
    let (host, pid) = rest.rsplit_once('-')?;
    Some((host, pid.parse().ok()?))
}

/// Whether process `pid` of this host still runs (assumed so where it cannot be told).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes temporary files under `dir` (its own folder and rollsweep's sub-folders):
/// every one when `all` (the caller holds the directory alone), else those of this host
/// whose process is gone. Returns how many it removed.
pub fn remove_stale_temporaries(dir: &Path, all: bool) -> usize {
    let me = host();
    let mut removed = 0;
    for sub in ["", super::PARTS_DIR, super::TRACES_DIR, super::parts::SHARDS_DIR] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let stale = name.starts_with('.')
                && match temporary_owner(&name) {
                    Some((h, pid)) => all || (h == me && !alive(pid)),
                    None => all && name.contains(".tmp-"),
                };
            if stale && std::fs::remove_file(e.path()).is_ok() {
                removed += 1;
            }
        }
    }
    removed
}

/// Removes this process's own temporary files under `dir` (on a second interrupt, before
/// exiting at once).
pub fn remove_own_temporaries(dir: &Path) {
    let me = host();
    let pid = std::process::id();
    for sub in ["", super::PARTS_DIR, super::TRACES_DIR, super::parts::SHARDS_DIR] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if temporary_owner(&name) == Some((me.as_str(), pid)) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// A held lock file.
#[derive(Debug)]
struct Held {
    path: PathBuf,
    file: File,
    exclusive: bool,
}

/// The locks a session holds on a results directory; released on drop.
#[derive(Debug)]
pub struct DirLock {
    held: Vec<Held>,
    /// Said when a lock of a process that is gone was taken over.
    pub notes: Vec<String>,
    /// Whether this session holds the directory alone (no shard works beside it).
    pub alone: bool,
}

fn refused(dir: &Path, message: String) -> Error {
    Error::Refused { path: dir.to_path_buf(), message }
}

/// Opens `path` and locks it, retrying if the file was removed meanwhile (its last holder
/// releasing it). `None` if another process holds it.
fn lock_file(path: &Path, exclusive: bool) -> Result<Option<File>> {
    for _ in 0..100 {
        crate::output::fault::file_op();
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let got = if exclusive { file.try_lock() } else { file.try_lock_shared() };
        match got {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Ok(None),
            Err(TryLockError::Error(e)) => return Err(Error::io(path, e)),
        }
        if same_file(&file, path) {
            return Ok(Some(file));
        }
    }
    Err(Error::io(path, std::io::Error::other("the lock file keeps being replaced")))
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Who a lock file names as its holder ("host H, pid P"), if anyone.
fn holder(file: &mut File) -> Option<String> {
    let mut s = String::new();
    file.rewind().ok()?;
    file.read_to_string(&mut s).ok()?;
    let s = s.trim();
    (!s.is_empty()).then(|| s.to_string())
}

fn claim(file: &mut File) -> Result<(), std::io::Error> {
    file.set_len(0)?;
    file.rewind()?;
    writeln!(file, "host {}, pid {}", host(), std::process::id())?;
    file.flush()
}

impl DirLock {
    /// Locks `dir` for a sweep session (`shard` for one shard of it), or refuses, naming
    /// the holder.
    pub fn acquire(dir: &Path, shard: Option<Shard>) -> Result<DirLock> {
        let mut lock = DirLock { held: Vec::new(), notes: Vec::new(), alone: shard.is_none() };
        let main = dir.join(LOCK_FILE);
        match shard {
            None => lock.take(dir, &main, true, "another rollsweep")?,
            Some(s) => {
                let Some(file) = lock_file(&main, false)? else {
                    let who = std::fs::read_to_string(&main).unwrap_or_default();
                    return Err(refused(
                        dir,
                        format!(
                            "is in use by a rollsweep that is not a shard ({}): wait for it to end",
                            who.trim()
                        ),
                    ));
                };
                lock.held.push(Held { path: main, file, exclusive: false });
                let own = dir.join(format!("{LOCK_FILE}-shard-{}-of-{}", s.index, s.count));
                lock.take(dir, &own, true, &format!("another rollsweep of shard {s}"))?;
            }
        }
        Ok(lock)
    }

    /// Locks `dir` alone, for `merge`.
    pub fn exclusive(dir: &Path) -> Result<DirLock> {
        let mut lock = DirLock { held: Vec::new(), notes: Vec::new(), alone: true };
        lock.take(dir, &dir.join(LOCK_FILE), true, "another rollsweep")?;
        Ok(lock)
    }

    fn take(&mut self, dir: &Path, path: &Path, exclusive: bool, other: &str) -> Result<()> {
        let Some(mut file) = lock_file(path, exclusive)? else {
            let named = File::open(path).ok().and_then(|mut f| holder(&mut f));
            let by = named.map_or_else(|| "shards of a sweep".to_string(), |h| format!("{other} ({h})"));
            return Err(refused(
                dir,
                format!("is in use by {by}: two writers cannot share a results directory; wait for it to end, or choose another --out"),
            ));
        };
        if let Some(h) = holder(&mut file) {
            self.notes
                .push(format!("{}: took over the lock of {h}, which is no longer running", path.display()));
        }
        claim(&mut file).map_err(|e| Error::io(path, e))?;
        self.held.push(Held { path: path.to_path_buf(), file, exclusive });
        Ok(())
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Exclusive locks first. A shared lock's file is removed by its last holder: the
        // one that can turn its lock exclusive. Removing before unlocking makes a waiting
        // process's lock land on the removed file, which it notices and retries.
        for h in self.held.iter_mut().rev() {
            if h.exclusive || h.file.try_lock().is_ok() {
                crate::output::fault::file_op();
                let _ = std::fs::remove_file(&h.path);
            }
            let _ = h.file.unlock();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::parquet::temporary;

    #[test]
    fn a_second_writer_is_refused_and_named() {
        let d = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(d.path(), None).unwrap();
        let err = DirLock::acquire(d.path(), None).unwrap_err().to_string();
        assert!(err.contains(&format!("pid {}", std::process::id())), "{err}");
        drop(first);
        assert!(!d.path().join(LOCK_FILE).exists(), "released locks leave no file");
        DirLock::acquire(d.path(), None).unwrap();
    }

    #[test]
    fn shards_share_the_directory_but_not_a_shard() {
        let d = tempfile::tempdir().unwrap();
        let s0 = Shard::new(0, 2).unwrap();
        let a = DirLock::acquire(d.path(), Some(s0)).unwrap();
        let _b = DirLock::acquire(d.path(), Some(Shard::new(1, 2).unwrap())).unwrap();
        assert!(DirLock::acquire(d.path(), Some(s0)).is_err());
        let err = DirLock::acquire(d.path(), None).unwrap_err().to_string();
        assert!(err.contains("shards"), "{err}");
        drop(a);
        drop(_b);
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0, "no lock file left");
    }

    #[test]
    fn a_dead_holder_is_taken_over_with_a_note() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join(LOCK_FILE), "host gone, pid 4194999\n").unwrap();
        let lock = DirLock::acquire(d.path(), None).unwrap();
        assert_eq!(lock.notes.len(), 1);
        assert!(lock.notes[0].contains("pid 4194999"), "{:?}", lock.notes);
    }

    #[test]
    fn stale_temporaries_go_live_ones_stay() {
        let d = tempfile::tempdir().unwrap();
        let mine = temporary(&d.path().join("runs.parquet"));
        std::fs::write(&mine, b"").unwrap();
        let dead = d.path().join(format!(".runs.parquet.tmp-{}-4194999", host()));
        std::fs::write(&dead, b"").unwrap();
        let other_host = d.path().join(".runs.parquet.tmp-elsewhere-1");
        std::fs::write(&other_host, b"").unwrap();
        assert_eq!(remove_stale_temporaries(d.path(), false), 1);
        assert!(mine.exists() && other_host.exists() && !dead.exists());
        assert_eq!(remove_stale_temporaries(d.path(), true), 2);
    }

    #[test]
    fn temporary_names_carry_host_and_pid() {
        let t = temporary(Path::new("/x/runs.parquet"));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(temporary_owner(&name), Some((host().as_str(), std::process::id())));
        assert_eq!(temporary_owner(".a.tmp-my-host-name-12"), Some(("my-host-name", 12)));
    }
}
