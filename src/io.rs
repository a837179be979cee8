//! Output safety: every file `fba` writes goes to a temporary file in the same folder and is
//! renamed over the destination only when complete. On error the temporary file is removed
//! and an existing destination is left untouched.
//!
//! The temporary file (or folder) of `DIR/NAME` is `DIR/.NAME.XXXXXX.fba-tmp`, made by the
//! `tempfile` crate (`XXXXXX`: random, created exclusively, so two writers never share one).
//! Its writer holds an exclusive lock on it ([`std::fs::File::lock`]) for as long as it runs;
//! the operating system drops that lock when the process ends, however it ends. A process killed
//! by a signal that runs no destructors (SIGKILL; also SIGTERM/SIGINT, which `fba` does not
//! catch) leaves its temporary file behind, beside the intact destination (KF-io-1); the next
//! atomic write to the same destination removes such files whose lock is free
//! ([`remove_stale_temps`]), and keeps those another live writer holds.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::{NamedTempFile, TempDir};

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

/// Suffix of every temporary file and folder (`.NAME.XXXXXX.fba-tmp`).
pub const TEMP_SUFFIX: &str = ".fba-tmp";
/// Number of random characters between `.NAME.` and [`TEMP_SUFFIX`].
pub const TEMP_RANDOM_LEN: usize = 6;
/// How often a new temporary name is tried when a stale-file cleanup of another process
/// removed the one just made (a few microseconds' window; see [`temp_file`]).
const TEMP_ATTEMPTS: usize = 8;

/// The folder a destination lives in and the prefix (`.NAME.`) of its temporary names.
fn dir_and_prefix(dest: &Path) -> (PathBuf, String) {
    let dir = match dest.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    (dir, format!(".{name}."))
}

/// Whether `file_name` is the name of a temporary file or folder of `dest`
/// (`.NAME.XXXXXX.fba-tmp`).
pub fn is_temp_of(dest: &Path, file_name: &str) -> bool {
    let (_, prefix) = dir_and_prefix(dest);
    file_name
        .strip_prefix(prefix.as_str())
        .and_then(|rest| rest.strip_suffix(TEMP_SUFFIX))
        .is_some_and(|random| random.len() == TEMP_RANDOM_LEN && random.bytes().all(|b| b.is_ascii_alphanumeric()))
}

fn builder(prefix: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(TEMP_SUFFIX).rand_bytes(TEMP_RANDOM_LEN);
    b
}

/// Whether the file behind `lock` is still the one at `path` (a stale-file cleanup of another
/// process may have removed it between its creation and our lock).
#[cfg(unix)]
fn still_linked(path: &Path, lock: &File) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (fs::symlink_metadata(path), lock.metadata()) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn still_linked(path: &Path, _lock: &File) -> bool {
    path.exists()
}

/// Create, lock and check one temporary entry, retrying when a concurrent cleanup removed it.
/// `make` creates the entry (with the handle that holds its lock, `file_of`).
fn create_locked<T>(
    dest: &Path,
    make: impl Fn(&tempfile::Builder<'_, 'static>, &Path) -> io::Result<T>,
    file_of: impl Fn(&T) -> (&File, &Path),
) -> Result<T, IoError> {
    remove_stale_temps(dest);
    let (dir, prefix) = dir_and_prefix(dest);
    let b = builder(&prefix);
    let mut last = None;
    for _ in 0..TEMP_ATTEMPTS {
        let entry = make(&b, &dir).map_err(|e| IoError::new(&dir.join(&prefix), "cannot create temporary file", e))?;
        let (file, path) = file_of(&entry);
        // Blocking: a cleanup that saw the entry unlocked holds the lock only while it removes it.
        file.lock().map_err(|e| IoError::new(path, "cannot lock temporary file", e))?;
        if still_linked(path, file) {
            return Ok(entry);
        }
        last = Some(path.to_path_buf());
    }
    let path = last.unwrap_or(dir);
    Err(IoError::new(&path, "cannot create temporary file", io::Error::other("removed by another process")))
}

/// A new temporary file for `dest`, locked for as long as it is open, after removing the
/// stale ones ([`remove_stale_temps`]). Dropped, it is removed; `persist` renames it.
pub fn temp_file(dest: &Path) -> Result<NamedTempFile, IoError> {
    create_locked(dest, |b, dir| b.tempfile_in(dir), |f: &NamedTempFile| (f.as_file(), f.path()))
}

/// A temporary folder being filled, locked through `lock` for as long as it lives.
pub struct TempFolder {
    /// The folder; dropped, it is removed with its contents.
    pub dir: TempDir,
    /// The open folder that holds the lock.
    pub lock: File,
}

/// A new temporary folder for `dest` (keep it for as long as the folder is being filled),
/// after removing the stale ones.
pub fn temp_folder(dest: &Path) -> Result<TempFolder, IoError> {
    create_locked(
        dest,
        |b, dir| {
            let dir = b.tempdir_in(dir)?;
            let lock = File::open(dir.path())?;
            Ok(TempFolder { dir, lock })
        },
        |t: &TempFolder| (&t.lock, t.dir.path()),
    )
}

/// Remove the temporary files and folders of `dest` that no live writer holds (left by a
/// killed process). Those whose lock is held (another `fba` writing the same output) and
/// those that cannot be opened or locked are kept. Returns the entries removed.
pub fn remove_stale_temps(dest: &Path) -> Vec<PathBuf> {
    let (dir, _) = dir_and_prefix(dest);
    let mut removed = Vec::new();
    let Ok(entries) = fs::read_dir(&dir) else { return removed };
    for entry in entries.flatten() {
        if !entry.file_name().to_str().is_some_and(|n| is_temp_of(dest, n)) {
            continue;
        }
        let Ok(kind) = entry.file_type() else { continue };
        let path = entry.path();
        let Ok(handle) = File::open(&path) else { continue };
        // Free lock: its writer is gone. Held (`WouldBlock`) or unsupported: keep it.
        if handle.try_lock().is_err() {
            continue;
        }
        let gone = if kind.is_dir() {
            fs::remove_dir_all(&path)
        } else if kind.is_file() {
            fs::remove_file(&path)
        } else {
            continue;
        };
        if gone.is_ok() {
            removed.push(path);
        }
    }
    removed
}

/// A file being written atomically. Dropped without `commit`, it removes its temporary file.
pub struct AtomicFile {
    dest: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<NamedTempFile>>,
    /// Synced and waiting for its rename ([`OutputSet`]).
    synced: Option<NamedTempFile>,
}

impl AtomicFile {
    /// Create the temporary file beside `dest` ([`temp_file`]).
    pub fn create(dest: &Path) -> Result<AtomicFile, IoError> {
        let file = temp_file(dest)?;
        let temp = file.path().to_path_buf();
        Ok(AtomicFile { dest: dest.to_path_buf(), temp, writer: Some(BufWriter::new(file)), synced: None })
    }

    /// The temporary file being written.
    pub fn temp_path(&self) -> &Path {
        &self.temp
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
            file.as_file().sync_all().map_err(|e| IoError::new(&self.temp, "cannot sync", e))?;
            self.synced = Some(file);
        }
        Ok(())
    }

    /// Rename the synced temporary file over the destination.
    fn rename(mut self) -> Result<(), IoError> {
        match self.synced.take() {
            Some(file) => {
                file.persist(&self.dest).map_err(|e| IoError::new(&self.dest, "cannot replace", e.error))?;
                Ok(())
            }
            None => Err(IoError::new(&self.dest, "cannot replace", io::Error::other("temporary file not synced"))),
        }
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
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("a.fba");
        let f = AtomicFile::create(&dest).unwrap();
        let name = f.temp_path().file_name().unwrap().to_str().unwrap().to_string();
        assert_eq!(f.temp_path().parent(), Some(dir.path()));
        assert!(name.starts_with(".a.fba.") && name.ends_with(".fba-tmp"), "{name}");
        assert!(is_temp_of(&dest, &name), "{name}");
        assert!(!is_temp_of(&dir.path().join("b.fba"), &name));
        assert!(is_temp_of(Path::new("a.fap"), ".a.fap.x1Y2z3.fba-tmp"));
        assert!(!is_temp_of(Path::new("a.fap"), ".a.fap.x1Y2z.fba-tmp"), "random part too short");
        assert!(!is_temp_of(Path::new("a.fap"), ".a.fap.x1Y2z3.fba-tmp.old"));
        assert!(!is_temp_of(Path::new("a.fap"), "a.fap"));
        // Two writers of one output never share a temporary file.
        let g = AtomicFile::create(&dest).unwrap();
        assert_ne!(f.temp_path(), g.temp_path());
    }

    #[test]
    fn stale_temps_without_a_writer_are_removed_on_the_next_write() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out.fap");
        // What a killed writer leaves: a file and a folder nobody holds a lock on.
        let dead = dir.path().join(".out.fap.dead01.fba-tmp");
        fs::write(&dead, b"partial").unwrap();
        let dead_folder = dir.path().join(".out.fap.dead02.fba-tmp");
        fs::create_dir(&dead_folder).unwrap();
        fs::write(dead_folder.join("frame_00000.png"), b"partial").unwrap();
        // A live writer of the same output (file and folder): their temporaries must stay.
        let mut live = AtomicFile::create(&dest).unwrap();
        live.write_all(b"in progress").unwrap();
        let live_folder = temp_folder(&dest).unwrap();
        // Temporaries of another output, and a name that only looks alike, stay too.
        let other = dir.path().join(".other.fap.dead03.fba-tmp");
        let alike = dir.path().join(".out.fap.dead04.fba-tmp.old");
        for p in [&other, &alike] {
            fs::write(p, b"partial").unwrap();
        }
        write_atomic(&dest, b"new").unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"new");
        assert!(!dead.exists() && !dead_folder.exists(), "stale temporaries of a dead writer kept");
        assert!(live.temp_path().exists(), "temporary file of a live writer removed");
        assert!(live_folder.dir.path().exists(), "temporary folder of a live writer removed");
        assert!(other.exists() && alike.exists(), "temporary of another output removed");
        // The live writer still finishes.
        live.commit().unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"in progress");
        drop(live_folder);
        let mut left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        left.sort();
        assert_eq!(left, [".other.fap.dead03.fba-tmp", ".out.fap.dead04.fba-tmp.old", "out.fap"]);
    }
}
