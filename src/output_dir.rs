//! Files that are never torn: every output is written under a temporary name in its own folder,
//! flushed to disk, and renamed into place, so that a reader (or a run killed at any moment)
//! sees either the old complete file or the new complete one.
//!
//! * [`write_atomic`]: one file (`select --out`, `export --out`, front files).
//! * [`Staging`]: a run's folder of outputs. Files are drawn into a hidden staging folder
//!   inside the output folder (same file system, so the rename is atomic) and moved into place
//!   one by one with [`Staging::commit`]; files of the run's own kinds that this run did not
//!   produce are removed afterwards ([`remove_stale`]), so a folder holds one run.
//! * [`check_writable`]: an output folder can be created and written, checked before a long
//!   computation starts.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Prefix of staging folders and temporary files (hidden, and recognisable as ours).
const TEMP_PREFIX: &str = ".trajswarm-tmp-";

/// A process-unique temporary name for `target` in its own folder.
fn temp_path(target: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let tmp = format!("{TEMP_PREFIX}{}-{n}-{name}", std::process::id());
    target.with_file_name(tmp)
}

/// Flushes the file at `path` to disk (its data and size).
fn sync_file(path: &Path) -> Result<()> {
    std::fs::File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(|e| Error::io(path, e))
}

/// Writes `path` atomically: through `fill` into a temporary file beside it, flushed to disk,
/// then renamed over `path`. On any error the temporary file is removed and `path` is left as
/// it was.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// [`write_atomic_with`] for bytes already in memory.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Creates `dir` if needed and checks that it is a folder a file can be written into (by
/// writing and removing a temporary file). The error says what is wrong with which path.
pub fn check_writable(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::io(
            dir,
            std::io::Error::other("exists and is not a folder"),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let probe = temp_path(&dir.join("write-check"));
    std::fs::write(&probe, b"").map_err(|e| {
        Error::io(
            dir,
            std::io::Error::new(e.kind(), format!("cannot write into this folder: {e}")),
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// A hidden staging folder inside an output folder: files are written there under their final
/// names and renamed into the output folder by [`Staging::commit`]. Dropping it removes
/// whatever was not committed.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    staging: PathBuf,
}

impl Staging {
    /// Creates `dir` (if needed), removes the leftovers of killed runs (staging folders and
    /// temporary files of processes that no longer exist), and creates a fresh staging folder.
    pub fn new(dir: &Path) -> Result<Self> {
        check_writable(dir)?;
        remove_leftovers(dir);
        let staging = temp_path(&dir.join("staging"));
        std::fs::create_dir(&staging).map_err(|e| Error::io(&staging, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            staging,
        })
    }

    /// The staging folder (where files are drawn before [`Staging::commit`]).
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Flushes the staged file `name` to disk and renames it into the output folder; returns
    /// its final path.
    pub fn commit(&self, name: &str) -> Result<PathBuf> {
        let from = self.staging.join(name);
        let to = self.dir.join(name);
        sync_file(&from)?;
        std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        Ok(to)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// Whether the process `pid` may still be running (always true where that cannot be told).
fn may_be_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Removes staging folders and temporary files in `dir` whose process has ended (a run that
/// was killed); those of live processes (a concurrent run) are kept.
fn remove_leftovers(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(TEMP_PREFIX) else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|p| p != std::process::id() && !may_be_running(p)) {
            let path = entry.path();
            let _ = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
        }
    }
}

/// Removes the files of `dir` for which `is_own_kind(name)` holds and that are not in `keep`
/// (the files of the run just written); returns the paths removed.
pub fn remove_stale(
    dir: &Path,
    is_own_kind: impl Fn(&str) -> bool,
    keep: &[PathBuf],
) -> Result<Vec<PathBuf>> {
    let keep: Vec<&std::ffi::OsStr> = keep.iter().filter_map(|p| p.file_name()).collect();
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name();
        let own = name.to_str().is_some_and(&is_own_kind);
        if own && !keep.contains(&name.as_os_str()) && entry.path().is_file() {
            let path = entry.path();
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
            removed.push(path);
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("trajswarm-outdir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn atomic_write_replaces_or_keeps_the_old_file() {
        let dir = scratch("atomic");
        let path = dir.join("a.txt");
        write_atomic(&path, b"old").unwrap();
        // A failing writer leaves the old file and no temporary file behind.
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(err.unwrap_err().to_string().contains("disk full"));
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn staging_commits_and_cleans_up() {
        let dir = scratch("staging");
        // A killed run's leftovers (a pid that cannot exist) are removed; other files stay.
        let dead = dir.join(format!("{TEMP_PREFIX}4294967295-0-staging"));
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dir.join("mine.txt"), b"x").unwrap();
        std::fs::write(dir.join("front.png"), b"old picture").unwrap();
        let s = Staging::new(&dir).unwrap();
        assert!(!dead.exists() || !Path::new("/proc").is_dir());
        std::fs::write(s.path().join("front.json"), b"{}").unwrap();
        let kept = vec![s.commit("front.json").unwrap()];
        let removed = remove_stale(&dir, |n| n.starts_with("front."), &kept).unwrap();
        assert_eq!(removed, vec![dir.join("front.png")]);
        let staged = s.path().to_path_buf();
        drop(s);
        assert!(!staged.exists());
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["front.json", "mine.txt"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_outputs_are_named() {
        let dir = scratch("check");
        let file = dir.join("a-file");
        std::fs::write(&file, b"x").unwrap();
        let e = check_writable(&file).unwrap_err().to_string();
        assert!(e.contains("a-file") && e.contains("not a folder"), "{e}");
        let e = check_writable(&file.join("below")).unwrap_err().to_string();
        assert!(e.contains("a-file"), "{e}");
        check_writable(&dir.join("new/deeper")).unwrap();
        assert!(dir.join("new/deeper").is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
