//! Where output goes, written whole or not at all, and nothing clobbered.
//!
//! - Standard output (`-o -` or no `-o`): written as it comes. A failing or closed stdout is an
//!   error; a broken pipe (the reader left, `teq sweep | head`) ends the command quietly.
//! - A regular file, new or existing: written into a temporary file beside it
//!   (`.NAME.teq-tmp-XXXXXX`, so a user recognises one left by SIGKILL) that is renamed over
//!   it when the command succeeds. An existing file keeps its permissions. Ctrl-C, SIGTERM and
//!   errors remove the temporary file and leave the old one intact.
//! - A symbolic link: the file it points to is written (the link stays a link).
//! - A device, FIFO or other non-regular file (`/dev/null`, `/dev/stdout`, a named pipe):
//!   written directly; renaming over it would replace the node.
//! - A file the user may write in a folder the user may not (no temporary file can be made
//!   beside it): the text is kept in memory and written in place when the command succeeds.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;

/// Temporary files alive now, removed by the signal handler if the process must exit before
/// the code that owns them returns.
static TEMPORARY: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn register(p: &Path) {
    if let Ok(mut t) = TEMPORARY.lock() {
        t.push(p.to_path_buf());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut t) = TEMPORARY.lock() {
        t.retain(|q| q != p);
    }
}

/// Remove every temporary output file still alive (called on the way out after a signal).
pub fn remove_temporary_files() {
    if let Ok(t) = TEMPORARY.lock() {
        for p in t.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Note whether the process started with standard output closed (`teq sweep >&-`); writing
/// to it is then an error rather than output silently lost.
///
/// The Rust runtime reopens a closed standard descriptor on `/dev/null` before `main`, with
/// read-write access; a shell's `>/dev/null` opens it write-only. So a standard output that is
/// `/dev/null` opened read-write is taken for one that was closed (`1<>/dev/null`, which
/// nobody writes, is the one case this misreads).
pub fn note_closed_stdout() {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        // SAFETY: F_GETFL only queries the descriptor's status flags.
        let flags = unsafe { libc::fcntl(libc::STDOUT_FILENO, libc::F_GETFL) };
        let closed = if flags == -1 {
            true
        } else if flags & libc::O_ACCMODE == libc::O_RDWR {
            let null = std::fs::metadata("/dev/null").map(|m| m.rdev()).ok();
            let out = std::fs::metadata("/proc/self/fd/1")
                .or_else(|_| std::fs::metadata("/dev/stdout"))
                .map(|m| m.rdev())
                .ok();
            null.is_some() && null == out
        } else {
            false
        };
        STDOUT_CLOSED.store(closed, std::sync::atomic::Ordering::Relaxed);
    }
}

/// A destination for output bytes; [`Sink::finish`] makes it final.
pub struct Sink {
    kind: Kind,
    /// What the messages call the destination.
    name: String,
}

enum Kind {
    Stdout(BufWriter<io::StdoutLock<'static>>),
    /// A temporary file renamed over `target` at the end.
    Atomic {
        tmp: Option<tempfile::NamedTempFile>,
        out: BufWriter<File>,
        target: PathBuf,
        permissions: Option<std::fs::Permissions>,
    },
    /// A device or FIFO, written as it comes.
    Direct(BufWriter<File>),
    /// A file in a folder the user cannot write: kept, then written in place.
    InPlace {
        target: PathBuf,
        buf: Vec<u8>,
    },
}

/// Follow symbolic links to the file they name (which may not exist yet).
fn resolve_links(path: &Path) -> anyhow::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = std::fs::read_link(&p).with_context(|| {
                    format!("could not read the link '{}'", crate::text::shown_path(&p))
                })?;
                p = match p.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            _ => return Ok(p),
        }
    }
    anyhow::bail!(
        "output file '{}': too many levels of symbolic links",
        crate::text::shown_path(path)
    )
}

impl Sink {
    /// Standard output. The standard library drops writes to a closed standard output
    /// (`teq sweep >&-`) silently, so a closed one is refused here.
    pub fn stdout() -> anyhow::Result<Sink> {
        if STDOUT_CLOSED.load(std::sync::atomic::Ordering::Relaxed) {
            anyhow::bail!("could not write to standard output: it is closed");
        }
        Ok(Sink {
            kind: Kind::Stdout(BufWriter::with_capacity(1 << 16, io::stdout().lock())),
            name: "standard output".into(),
        })
    }

    /// Open `path` (`-` is standard output) for writing as the module describes. Nothing is
    /// changed on disk until [`Sink::finish`], except for devices and FIFOs.
    pub fn create(path: Option<&Path>) -> anyhow::Result<Sink> {
        let path = match path {
            None => return Sink::stdout(),
            Some(p) if p.as_os_str() == "-" => return Sink::stdout(),
            Some(p) => p,
        };
        let name = format!("output file '{}'", crate::text::shown_path(path));
        if path.as_os_str().is_empty() {
            anyhow::bail!("invalid value '' for -o: a file name, or '-' for standard output");
        }
        let target = resolve_links(path)?;
        let meta = std::fs::metadata(&target).ok();
        if let Some(m) = &meta {
            if m.is_dir() {
                anyhow::bail!("{name} is a directory; give a file name");
            }
            if !m.is_file() {
                let f = OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .with_context(|| format!("could not open {name}"))?;
                return Ok(Sink {
                    kind: Kind::Direct(BufWriter::new(f)),
                    name,
                });
            }
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            anyhow::bail!(
                "could not create {name}: the folder '{}' does not exist",
                crate::text::shown_path(&dir)
            );
        }
        let file_name = target
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let prefix = format!(".{file_name}.teq-tmp-");
        match temp_builder(&prefix).tempfile_in(&dir) {
            Ok(tmp) => {
                register(tmp.path());
                let out = BufWriter::with_capacity(
                    1 << 16,
                    tmp.as_file().try_clone().context("could not open a file")?,
                );
                Ok(Sink {
                    kind: Kind::Atomic {
                        tmp: Some(tmp),
                        out,
                        target,
                        permissions: meta.map(|m| m.permissions()),
                    },
                    name,
                })
            }
            Err(e) if e.kind() == io::ErrorKind::PermissionDenied && meta.is_some() => {
                // Check now that the file itself can be written, so that the command fails
                // before it computes anything.
                OpenOptions::new()
                    .append(true)
                    .open(&target)
                    .with_context(|| format!("could not write {name}"))?;
                Ok(Sink {
                    kind: Kind::InPlace {
                        target,
                        buf: Vec::new(),
                    },
                    name,
                })
            }
            Err(e) => Err(e).with_context(|| format!("could not create {name}")),
        }
    }

    /// Flush and make the output final (rename the temporary file over the target).
    pub fn finish(mut self) -> anyhow::Result<()> {
        let name = std::mem::take(&mut self.name);
        match &mut self.kind {
            Kind::Stdout(w) => match w.flush() {
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Err(e.into()),
                r => r.with_context(|| format!("could not write to {name}")),
            },
            Kind::Direct(w) => w.flush().with_context(|| format!("could not write {name}")),
            Kind::InPlace { target, buf } => {
                std::fs::write(&*target, buf).with_context(|| format!("could not write {name}"))
            }
            Kind::Atomic {
                tmp,
                out,
                target,
                permissions,
            } => {
                out.flush()
                    .and_then(|_| out.get_ref().sync_all())
                    .with_context(|| format!("could not write {name}"))?;
                let tmp = tmp.take().expect("finished once");
                if let Some(p) = permissions.take() {
                    std::fs::set_permissions(tmp.path(), p)
                        .with_context(|| format!("could not set the permissions of {name}"))?;
                }
                let path = tmp.path().to_path_buf();
                let r = tmp.persist(&*target);
                unregister(&path);
                r.map(|_| ())
                    .map_err(|e| e.error)
                    .with_context(|| format!("could not create {name}"))
            }
        }
    }
}

impl Drop for Sink {
    fn drop(&mut self) {
        if let Kind::Atomic { tmp: Some(t), .. } = &self.kind {
            unregister(t.path());
        }
    }
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.kind {
            Kind::Stdout(w) => w.write(buf),
            Kind::Atomic { out, .. } => out.write(buf),
            Kind::Direct(w) => w.write(buf),
            Kind::InPlace { buf: b, .. } => {
                b.extend_from_slice(buf);
                Ok(buf.len())
            }
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.kind {
            Kind::Stdout(w) => w.write_all(buf),
            Kind::Atomic { out, .. } => out.write_all(buf),
            Kind::Direct(w) => w.write_all(buf),
            Kind::InPlace { buf: b, .. } => {
                b.extend_from_slice(buf);
                Ok(())
            }
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.kind {
            Kind::Stdout(w) => w.flush(),
            Kind::Direct(w) => w.flush(),
            // A file is made final by `finish`; flushing its buffer early gains nothing.
            Kind::Atomic { .. } | Kind::InPlace { .. } => Ok(()),
        }
    }
}

/// A temporary-file builder whose file, once renamed over a new target, has the permissions
/// of an ordinary new file (0666 less the umask) rather than the private 0600 of a temporary
/// file.
fn temp_builder(prefix: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).rand_bytes(6);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b
}

/// Write bytes to `path` (None or `-`: standard output) as the module describes.
pub fn write_output(path: Option<&Path>, bytes: &[u8]) -> anyhow::Result<()> {
    let mut sink = Sink::create(path)?;
    sink.write_all(bytes).with_context(|| sink.describe())?;
    sink.finish()
}

impl Sink {
    /// "could not write to ..." for this destination.
    pub fn describe(&self) -> String {
        format!("could not write to {}", self.name)
    }

    /// Whether this is standard output (whose rows a progress bar must not overwrite).
    pub fn is_stdout(&self) -> bool {
        matches!(self.kind, Kind::Stdout(_))
    }
}

/// Whether an error is a broken pipe on the way out (the reader went away): the command then
/// stops quietly.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<io::Error>()
            .is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe)
    })
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn an_existing_file_keeps_its_permissions_and_a_link_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink("out.txt", &link).unwrap();
        write_output(Some(&link), b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 2, "no temporary file is left");
    }

    #[test]
    fn a_sink_dropped_before_finish_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, "old").unwrap();
        {
            let mut s = Sink::create(Some(&target)).unwrap();
            s.write_all(b"half").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn devices_are_written_not_replaced() {
        write_output(Some(Path::new("/dev/null")), b"x").unwrap();
        let m = std::fs::metadata("/dev/null").unwrap();
        assert!(!m.is_file());
    }

    #[test]
    fn folders_and_missing_folders_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = Sink::create(Some(dir.path())).err().unwrap().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let e = Sink::create(Some(&dir.path().join("no/such/out.csv")))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("does not exist"), "{e}");
    }
}
