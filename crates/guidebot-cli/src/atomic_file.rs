//! Output files that are complete or absent.
//!
//! On Linux the bytes go to an anonymous file in the target's directory (`O_TMPFILE`): it has
//! no name until [`AtomicFile::commit`] links it in, so a run that fails, is interrupted or is
//! killed (even with SIGKILL) leaves nothing behind; the kernel frees the file with the
//! process. Committing links it as `.NAME.PID.tmp` beside the target and renames that over the
//! target, which replaces an existing file atomically; only a kill between those two calls
//! (microseconds) can leave the hidden `.tmp` file. Where anonymous files are not supported
//! (another OS, a filesystem without `O_TMPFILE`, no `/proc`), the bytes go to `.NAME.PID.tmp`
//! from the start: removed on failure or interrupt, but left by a SIGKILL. Either way the
//! target path never holds a partial file.
//!
//! A target that exists and is not a regular file — a device such as `/dev/null`, a FIFO, a
//! terminal or `/dev/fd/N` — is written to directly instead: renaming over it would replace
//! the device node or pipe with a plain file. What reaches such a target is streamed, so it
//! cannot be withdrawn if the run fails.
//!
//! Nothing is synced to disk: the guarantee is against the process dying, not the machine.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file being written that appears at its path only when complete.
#[derive(Debug)]
pub struct AtomicFile {
    file: File,
    target: PathBuf,
    /// The temporary name, which holds the bytes from the start unless the file is anonymous.
    temp: PathBuf,
    anonymous: bool,
    /// Whether the bytes go straight to the target (not a regular file: nothing is renamed).
    direct: bool,
    committed: bool,
}

impl AtomicFile {
    /// Starts writing what will become `target`. Fails early if its directory is missing or
    /// not writable, or the target is a directory.
    pub fn create(target: impl AsRef<Path>) -> io::Result<Self> {
        let target = target.as_ref().to_path_buf();
        if let Ok(meta) = std::fs::metadata(&target) {
            if meta.is_dir() {
                return Err(io::Error::new(io::ErrorKind::IsADirectory, "it is a directory"));
            }
            if !meta.is_file() {
                let file = std::fs::OpenOptions::new().write(true).open(&target)?;
                let temp = PathBuf::new();
                return Ok(Self {
                    file,
                    target,
                    temp,
                    anonymous: false,
                    direct: true,
                    committed: false,
                });
            }
        }
        let name = target
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
        let dir = match target.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let temp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
        if let Some(file) = anonymous_in(&dir) {
            return Ok(Self {
                file,
                target,
                temp,
                anonymous: true,
                direct: false,
                committed: false,
            });
        }
        let file = File::create(&temp)?;
        Ok(Self { file, target, temp, anonymous: false, direct: false, committed: false })
    }

    /// The path the file will have.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Whether the bytes are in an anonymous file that vanishes if the process dies.
    pub fn is_anonymous(&self) -> bool {
        self.anonymous
    }

    /// Whether the bytes go straight to a target that is not a regular file.
    pub fn is_direct(&self) -> bool {
        self.direct
    }

    /// Puts the complete file at its path, replacing whatever was there (a target that is not
    /// a regular file has had the bytes all along, and stays what it is).
    pub fn commit(mut self) -> io::Result<()> {
        self.file.flush()?;
        if self.direct {
            self.committed = true;
            return Ok(());
        }
        if self.anonymous {
            // A stale temporary of a dead process with our pid would block the link.
            let _ = std::fs::remove_file(&self.temp);
            link_anonymous(&self.file, &self.temp)?;
        }
        // From here the temporary name exists: Drop removes it if the rename fails.
        self.anonymous = false;
        std::fs::rename(&self.temp, &self.target)?;
        self.committed = true;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.file.seek(pos)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed && !self.anonymous && !self.direct {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

#[cfg(target_os = "linux")]
fn anonymous_in(dir: &Path) -> Option<File> {
    use rustix::fs::{Mode, OFlags};
    // Linking the file in later goes through its /proc/self/fd entry.
    if !Path::new("/proc/self/fd").is_dir() {
        return None;
    }
    let flags = OFlags::TMPFILE | OFlags::WRONLY | OFlags::CLOEXEC;
    rustix::fs::open(dir, flags, Mode::from_raw_mode(0o666)).ok().map(File::from)
}

#[cfg(not(target_os = "linux"))]
fn anonymous_in(_dir: &Path) -> Option<File> {
    None
}

#[cfg(target_os = "linux")]
fn link_anonymous(file: &File, name: &Path) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    let proc_path = format!("/proc/self/fd/{}", file.as_raw_fd());
    // linkat(2) with AT_SYMLINK_FOLLOW on the /proc entry is how open(2) documents giving an
    // O_TMPFILE file a name without privileges.
    rustix::fs::linkat(
        rustix::fs::CWD,
        proc_path.as_str(),
        rustix::fs::CWD,
        name,
        rustix::fs::AtFlags::SYMLINK_FOLLOW,
    )
    .map_err(io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn link_anonymous(_file: &File, _name: &Path) -> io::Result<()> {
    Err(io::Error::new(io::ErrorKind::Unsupported, "anonymous files need Linux"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_is_written_to_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let mut out = AtomicFile::create("/dev/null").expect("writable");
        assert!(out.is_direct());
        out.write_all(b"nothing").expect("written");
        out.commit().expect("committed");
        let kind = std::fs::metadata("/dev/null").expect("there").file_type();
        assert!(kind.is_char_device(), "still the device");
    }

    #[test]
    fn a_fifo_is_streamed_into() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().expect("temp dir");
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).expect("read"))
        };
        let mut out = AtomicFile::create(&fifo).expect("opens");
        out.write_all(b"streamed").expect("written");
        out.commit().expect("committed");
        assert_eq!(reader.join().expect("reader"), b"streamed");
        assert!(std::fs::metadata(&fifo).expect("there").file_type().is_fifo(), "still a FIFO");
        assert_eq!(entries(dir.path()), ["pipe"], "no temporary beside it");
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("readable")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn appears_only_when_committed() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("out.bin");
        let mut file = AtomicFile::create(&target).expect("created");
        file.write_all(b"hello").expect("written");
        assert!(!target.exists());
        if file.is_anonymous() {
            assert!(entries(dir.path()).is_empty(), "an anonymous file has no name");
        }
        file.commit().expect("committed");
        assert_eq!(std::fs::read(&target).expect("read"), b"hello");
        assert_eq!(entries(dir.path()), ["out.bin"]);
    }

    #[test]
    fn replaces_an_existing_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("out.bin");
        std::fs::write(&target, b"old contents").expect("written");
        let mut file = AtomicFile::create(&target).expect("created");
        file.write_all(b"new").expect("written");
        assert_eq!(std::fs::read(&target).expect("read"), b"old contents");
        file.commit().expect("committed");
        assert_eq!(std::fs::read(&target).expect("read"), b"new");
        assert_eq!(entries(dir.path()), ["out.bin"]);
    }

    #[test]
    fn dropped_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("out.bin");
        let mut file = AtomicFile::create(&target).expect("created");
        file.write_all(b"partial").expect("written");
        drop(file);
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn missing_directory_fails_at_create() {
        let dir = tempfile::tempdir().expect("temp dir");
        assert!(AtomicFile::create(dir.path().join("no/such/dir/out.bin")).is_err());
        assert!(AtomicFile::create(dir.path()).is_err(), "a directory is not a file");
    }
}
