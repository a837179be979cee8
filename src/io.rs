//! Output safety: every file `fba` writes goes to a temporary file in the same folder and is
//! renamed over the destination only when complete. On error the temporary file is removed
//! and an existing destination is left untouched.
//!
//! The temporary file of `DIR/NAME` is `DIR/.NAME.fba-tmp.PID` ([`temp_path`]). A process killed
//! by a signal that runs no destructors (SIGKILL; also SIGTERM/SIGINT, which `fba` does not
//! catch) leaves it behind, beside the intact destination (KF-io-1); the next atomic write to
//! the same destination removes such files whose process is gone (on systems with `/proc`).

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// An I/O failure with the path it concerns.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {action}: {source}")]
pub struct IoError {
    /// File concerned.
    pub path: PathBuf,
    /// What was being done ("cannot read", "cannot write" ...).
    pub action: &'static str,
    /// The OS error.
    #[source]
    pub source: io::Error,
}

impl IoError {
    /// Wrap an `io::Error`.
    pub fn new(path: &Path, action: &'static str, source: io::Error) -> Self {
        IoError { path: path.to_path_buf(), action, source }
    }
}

/// Read a whole file, naming it on error.
pub fn read_file(path: &Path) -> Result<Vec<u8>, IoError> {
    fs::read(path).map_err(|e| IoError::new(path, "cannot read", e))
}

/// A file being written atomically. Dropped without `commit`, it removes its temporary file.
pub struct AtomicFile {
    dest: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// Marker in the name of every temporary file (`.NAME.fba-tmp.PID`).
pub const TEMP_MARKER: &str = ".fba-tmp.";

fn dir_and_name(dest: &Path) -> (PathBuf, String) {
    let dir = match dest.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    (dir, name)
}

/// The temporary file process `pid` writes `dest` through: `DIR/.NAME.fba-tmp.PID`.
pub fn temp_path(dest: &Path, pid: u32) -> PathBuf {
    let (dir, name) = dir_and_name(dest);
    dir.join(format!(".{name}{TEMP_MARKER}{pid}"))
}

/// Whether process `pid` is known to be gone (`None`: cannot tell, no `/proc`).
fn process_gone(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return None;
    }
    Some(!proc.join(pid.to_string()).exists())
}

/// Remove the temporary files of `dest` left by processes that are gone (killed before they
/// could clean up). Files of live processes (another `fba` writing the same output) and of
/// unknown state are kept. Returns the files removed.
pub fn remove_stale_temps(dest: &Path) -> Vec<PathBuf> {
    let (dir, name) = dir_and_name(dest);
    let prefix = format!(".{name}{TEMP_MARKER}");
    let mut removed = Vec::new();
    let Ok(entries) = fs::read_dir(&dir) else { return removed };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = file_name.to_str().and_then(|f| f.strip_prefix(&prefix)).and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && process_gone(pid) == Some(true) && entry.file_type().is_ok_and(|t| t.is_file())
        {
            let path = entry.path();
            if fs::remove_file(&path).is_ok() {
                removed.push(path);
            }
        }
    }
    removed
}

impl AtomicFile {
    /// Create the temporary file beside `dest` ([`temp_path`]), after removing stale ones
    /// ([`remove_stale_temps`]).
    pub fn create(dest: &Path) -> Result<AtomicFile, IoError> {
        remove_stale_temps(dest);
        let temp = temp_path(dest, std::process::id());
        let file = File::create(&temp).map_err(|e| IoError::new(&temp, "cannot create temporary file", e))?;
        Ok(AtomicFile { dest: dest.to_path_buf(), temp, writer: Some(BufWriter::new(file)) })
    }

    /// Flush, sync and rename over the destination.
    pub fn commit(mut self) -> Result<(), IoError> {
        self.sync()?;
        self.rename()
    }

    /// Flush and sync the temporary file (the writer is closed).
    fn sync(&mut self) -> Result<(), IoError> {
        if let Some(w) = self.writer.take() {
            let file = w.into_inner().map_err(|e| IoError::new(&self.temp, "cannot write", e.into_error()))?;
            file.sync_all().map_err(|e| IoError::new(&self.temp, "cannot sync", e))?;
        }
        Ok(())
    }

    /// Rename the synced temporary file over the destination.
    fn rename(mut self) -> Result<(), IoError> {
        fs::rename(&self.temp, &self.dest).map_err(|e| IoError::new(&self.dest, "cannot replace", e))?;
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self.writer.as_mut() {
            Some(w) => w.write(buf),
            None => Err(io::Error::other("atomic file already committed")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self.writer.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            self.writer.take();
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// The outputs of one command, written together ("both or neither"): each is written and
/// synced to its temporary file first, and only when all of them are does [`OutputSet::commit`]
/// rename them into place. An error before that (a full disk, a folder that does not exist)
/// leaves every destination as it was. Dropped without `commit`, it removes its temporaries.
#[derive(Default)]
pub struct OutputSet {
    staged: Vec<AtomicFile>,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> OutputSet {
        OutputSet::default()
    }

    /// Write `bytes` for `dest` to its temporary file. Two outputs to one file are refused.
    pub fn add(&mut self, dest: &Path, bytes: &[u8]) -> Result<(), IoError> {
        if self.staged.iter().any(|f| f.dest == dest) {
            let e = io::Error::other("two outputs of the command go to this one file");
            return Err(IoError::new(dest, "cannot write", e));
        }
        let mut f = AtomicFile::create(dest)?;
        f.write_all(bytes).map_err(|e| IoError::new(dest, "cannot write", e))?;
        f.sync()?;
        self.staged.push(f);
        Ok(())
    }

    /// Rename every staged output into place.
    pub fn commit(self) -> Result<(), IoError> {
        for f in self.staged {
            f.rename()?;
        }
        Ok(())
    }
}

/// Write `bytes` to `dest` atomically.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut f = AtomicFile::create(dest)?;
    f.write_all(bytes).map_err(|e| IoError::new(dest, "cannot write", e))?;
    f.commit()
}

/// Write through a closure atomically; on any error (including the closure's) the
/// destination is untouched.
pub fn write_atomic_with<E>(dest: &Path, body: impl FnOnce(&mut dyn Write) -> Result<(), E>) -> Result<(), E>
where
    E: From<IoError>,
{
    let mut f = AtomicFile::create(dest)?;
    body(&mut f)?;
    f.commit()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_set_writes_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
        fs::write(&a, "old a").unwrap();
        // The second output cannot be created: the first stays as it was, no temp is left.
        let mut set = OutputSet::new();
        set.add(&a, b"new a").unwrap();
        assert!(set.add(&dir.path().join("missing/b.txt"), b"b").is_err());
        drop(set);
        assert_eq!(fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "temporaries removed");
        // One file named twice is refused.
        let mut set = OutputSet::new();
        set.add(&a, b"x").unwrap();
        assert!(set.add(&a, b"y").unwrap_err().to_string().contains("two outputs"));
        drop(set);
        // Both succeed: both written.
        let mut set = OutputSet::new();
        set.add(&a, b"new a").unwrap();
        set.add(&b, b"new b").unwrap();
        set.commit().unwrap();
        assert_eq!(fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(fs::read_to_string(&b).unwrap(), "new b");
    }

    #[test]
    fn commit_replaces_and_failure_keeps_old() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out.txt");
        write_atomic(&dest, b"first").unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"first");
        let r: Result<(), IoError> = write_atomic_with(&dest, |w| {
            w.write_all(b"partial").map_err(|e| IoError::new(&dest, "cannot write", e))?;
            Err(IoError::new(&dest, "simulated", io::Error::other("boom")))
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&dest).unwrap(), b"first");
        let leftovers: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "temporary file left behind");
    }

    #[test]
    fn temp_files_have_a_recognisable_name() {
        let t = temp_path(Path::new("out/a.fba"), 42);
        assert_eq!(t, Path::new("out/.a.fba.fba-tmp.42"));
        assert_eq!(temp_path(Path::new("a.fap"), 7), Path::new("./.a.fap.fba-tmp.7"));
    }

    #[test]
    fn stale_temps_of_dead_processes_are_removed_on_the_next_write() {
        if process_gone(1).is_none() {
            return; // no /proc: the cleanup is documented as Linux-only
        }
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out.fap");
        // A PID above the kernel's maximum (2^22) is never alive.
        let dead = temp_path(&dest, 4_194_304 + 17);
        // PID 1 is always alive: its file (another writer) must stay.
        let live = temp_path(&dest, 1);
        // A temp of another output stays too.
        let other = temp_path(&dir.path().join("other.fap"), 4_194_304 + 17);
        for p in [&dead, &live, &other] {
            fs::write(p, b"partial").unwrap();
        }
        write_atomic(&dest, b"new").unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"new");
        assert!(!dead.exists(), "stale temp of a dead process kept");
        assert!(live.exists() && other.exists(), "temp of a live process or another output removed");
    }
}
