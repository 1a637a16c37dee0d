//! Files written completely or not at all: each output is staged in a temporary file beside
//! its target and renamed over it only when it (and, for a run of several outputs, every
//! other) was written.
//!
//! A staged file exists from the moment the output is known to the moment it is committed,
//! so creating it checks the target's directory before any work; the temporary files alive
//! are listed in a registry, so that a signal handler (the CLI's, on SIGINT and SIGTERM) can
//! remove them ([`remove_staged_files`]) before the process dies.
//!
//! The formats are submodules, each adding its writers to [`crate::Frame`]: `png` (PNG with
//! text chunks, APNG) and `exr` (the AOVs).

mod exr;
mod png;

pub use png::{ApngWriter, PNG_ENCODING, PngEncoding};

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Why a file (PNG, EXR, scene, report) could not be written; the target is left as it was.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot encode {}: {message}", path.display())]
    Encode { path: PathBuf, message: String },
}

/// The temporary files of every [`StagedFile`] alive in this process.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes the temporary file of every staged output not yet committed; their targets are
/// left as they were. For signal handlers and other last-moment cleanups.
pub fn remove_staged_files() {
    let staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
    for path in staged.iter() {
        let _ = std::fs::remove_file(path);
    }
}

/// An output being written: a temporary file beside `target`, renamed over it by
/// [`StagedFile::commit`], removed if dropped uncommitted.
#[derive(Debug)]
pub struct StagedFile {
    target: PathBuf,
    temporary: PathBuf,
    file: Option<File>,
    committed: bool,
}

impl StagedFile {
    /// Creates the temporary file beside `target`: fails at once where the target's directory
    /// is missing or not writable, or the target is a directory.
    pub fn create(target: &Path) -> Result<StagedFile, OutputError> {
        let io = |source: std::io::Error| OutputError::Io {
            path: target.to_path_buf(),
            source,
        };
        if target.is_dir() {
            return Err(io(std::io::Error::other("it is a directory")));
        }
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| io(std::io::Error::other("not a file name")))?;
        if !dir.is_dir() {
            return Err(io(std::io::Error::other(format!(
                "the directory {} does not exist",
                dir.display()
            ))));
        }
        // Unique per process and output: two outputs of one run may share a directory.
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temporary = dir.join(format!(
            ".{}.{}.{n}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let mut staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
        let file = File::create(&temporary).map_err(io)?;
        staged.push(temporary.clone());
        Ok(StagedFile {
            target: target.to_path_buf(),
            temporary,
            file: Some(file),
            committed: false,
        })
    }

    /// The file this output will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes the content through `write` and syncs it to disk; once per staged file.
    pub fn write(
        &mut self,
        write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
    ) -> Result<(), OutputError> {
        let mut out = self.writer()?;
        write(&mut out).map_err(|message| OutputError::Encode {
            path: self.target.clone(),
            message,
        })?;
        self.finish(out)
    }

    /// The file to stream the content into, for content written piece by piece (an
    /// animation's frames); hand it back to [`StagedFile::finish`].
    pub fn writer(&mut self) -> Result<BufWriter<File>, OutputError> {
        let file = self.file.take().ok_or_else(|| OutputError::Io {
            path: self.target.clone(),
            source: std::io::Error::other("written twice"),
        })?;
        Ok(BufWriter::new(file))
    }

    /// Flushes and syncs what was streamed into [`StagedFile::writer`].
    pub fn finish(&mut self, out: BufWriter<File>) -> Result<(), OutputError> {
        let io = |source: std::io::Error| OutputError::Io {
            path: self.target.clone(),
            source,
        };
        let file = out.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)
    }

    /// Renames the written file over the target.
    pub fn commit(mut self) -> Result<(), OutputError> {
        std::fs::rename(&self.temporary, &self.target).map_err(|source| OutputError::Io {
            path: self.target.clone(),
            source,
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        self.file = None;
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
        let mut staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
        staged.retain(|p| p != &self.temporary);
    }
}

/// Commits every staged file, in order: call it once all were written, so that a run
/// replaces all of its outputs or (where any failed to be written) none.
pub fn commit_all(files: Vec<StagedFile>) -> Result<(), OutputError> {
    for file in files {
        file.commit()?;
    }
    Ok(())
}

/// Writes through `write` into a temporary file beside `path`, then renames it over `path`,
/// so `path` is either the complete new file or untouched.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let mut staged = StagedFile::create(path)?;
    staged.write(write)?;
    staged.commit()
}

/// Writes `bytes` to `path` through a temporary file beside it (as `write_atomically`):
/// the file is complete or untouched.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write as _;
    write_atomically(path, |out| out.write_all(bytes).map_err(|e| e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn a_run_replaces_all_its_outputs_or_none() {
        let dir = tempfile::tempdir().expect("tempdir");
        let (a, b) = (dir.path().join("a.png"), dir.path().join("b.exr"));
        std::fs::write(&a, b"old a").expect("write");
        // The second output fails to be written: the first stays as it was.
        let mut first = StagedFile::create(&a).expect("stage");
        let mut second = StagedFile::create(&b).expect("stage");
        first
            .write(|f| std::io::Write::write_all(f, b"new a").map_err(|e| e.to_string()))
            .expect("write");
        assert!(second.write(|_| Err("disk full".into())).is_err());
        drop((first, second));
        assert_eq!(std::fs::read(&a).expect("read"), b"old a");
        assert!(!b.exists());
        assert!(temporaries(dir.path()).is_empty());
        // Both written: both committed.
        let mut staged = Vec::new();
        for (path, bytes) in [(&a, b"new a".as_slice()), (&b, b"new b")] {
            let mut s = StagedFile::create(path).expect("stage");
            s.write(|f| std::io::Write::write_all(f, bytes).map_err(|e| e.to_string()))
                .expect("write");
            staged.push(s);
        }
        commit_all(staged).expect("commit");
        assert_eq!(std::fs::read(&a).expect("read"), b"new a");
        assert_eq!(std::fs::read(&b).expect("read"), b"new b");
        assert!(temporaries(dir.path()).is_empty());
    }

    #[test]
    fn staging_checks_the_directory_before_any_work() {
        let dir = tempfile::tempdir().expect("tempdir");
        let e = StagedFile::create(&dir.path().join("missing/out.png")).expect_err("missing");
        assert!(e.to_string().contains("does not exist"), "{e}");
        let e = StagedFile::create(dir.path()).expect_err("a directory");
        assert!(e.to_string().contains("directory"), "{e}");
    }
}

/// A frame's files: PNG and EXR round trips, and writes that fail leave the target as it was.
#[cfg(test)]
mod frame_files {
    use super::*;
    use crate::frame::{Frame, PixelFlags};

    #[test]
    fn png_and_exr_round_trip() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut f = Frame::new(3, 2, [10, 20, 30, 255]);
        let i = f.index(1, 0);
        f.depth[i] = 4.5;
        f.normal[i] = [0.0, 0.6, 0.8];
        f.iterations[i] = 7;
        f.flags[i] = PixelFlags(PixelFlags::HIT | PixelFlags::BACK);
        f.rgba[4 * i] = 200;
        let png = dir.path().join("a.png");
        let exr = dir.path().join("a.exr");
        f.write_png(&png).expect("png");
        f.write_exr(&exr).expect("exr");
        let img = image::open(&png).expect("read png").to_rgba8();
        assert_eq!(img.get_pixel(1, 0).0, [200, 20, 30, 255]);
        assert_eq!(img.get_pixel(0, 1).0, [10, 20, 30, 255]);
        let read = ::exr::prelude::read_all_flat_layers_from_file(&exr).expect("read exr");
        let layer = &read.layer_data[0];
        let get = |name: &str| -> Vec<f32> {
            let ch = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("channel {name}"));
            ch.sample_data.values_as_f32().collect()
        };
        assert_eq!(get("Z")[1], 4.5);
        assert_eq!(get("Z")[0], f32::INFINITY);
        assert_eq!(get("N.z")[1], 0.8);
        assert_eq!(get("iterations")[1], 7.0);
        assert_eq!(get("hit")[1], 1.0);
        assert_eq!(get("back")[1], 1.0);
        assert_eq!(get("singular")[1], 0.0);
        // No temporary files are left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn a_write_that_fails_halfway_keeps_the_old_file() {
        let dir = tempfile::tempdir().expect("tempdir");
        let target = dir.path().join("scene.toml");
        std::fs::write(&target, "old").expect("write");
        let e = write_atomically(&target, |out| {
            use std::io::Write as _;
            out.write_all(b"half a new fi").map_err(|e| e.to_string())?;
            Err("the disk is full".into())
        })
        .expect_err("fails");
        assert!(e.to_string().contains("the disk is full"), "{e}");
        assert_eq!(std::fs::read_to_string(&target).expect("read"), "old");
        // The temporary file is gone too.
        assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    }

    /// The EXR holds depth, normals and iterations: a frame rendered without any of them is
    /// refused, and the target is left as it was.
    #[test]
    fn an_exr_of_a_frame_without_its_buffers_is_refused() {
        let dir = tempfile::tempdir().expect("tempdir");
        let target = dir.path().join("a.exr");
        std::fs::write(&target, "old").expect("write");
        let left_out: [fn(&mut Frame); 3] = [
            |f| f.depth.clear(),
            |f| f.normal.clear(),
            |f| f.iterations.clear(),
        ];
        for leave_out in left_out {
            let mut f = Frame::new(2, 2, [0, 0, 0, 255]);
            leave_out(&mut f);
            let e = f.write_exr(&target).expect_err("a buffer left out");
            assert!(e.to_string().contains("rendered without its depth"), "{e}");
            assert_eq!(std::fs::read_to_string(&target).expect("read"), "old");
            assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
        }
    }

    #[test]
    fn failed_write_leaves_target_untouched() {
        let dir = tempfile::tempdir().expect("tempdir");
        let f = Frame::new(2, 2, [0, 0, 0, 255]);
        let missing = dir.path().join("no/such/dir/a.png");
        let e = f.write_png(&missing).expect_err("missing directory");
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        // A directory in the way of the target: the rename fails, the directory stays.
        let blocker = dir.path().join("b.png");
        std::fs::create_dir(&blocker).expect("mkdir");
        std::fs::write(blocker.join("keep"), b"x").expect("write");
        assert!(f.write_png(&blocker).is_err());
        assert!(blocker.join("keep").exists());
        assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    }
}
