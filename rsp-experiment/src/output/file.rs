//! An output file written whole, or written through when it is not a regular file.

use std::io::Write as _;
use std::path::Path;

use super::{Inputs, staging::Staging};
use crate::error::{Error, io};

/// Writes `bytes` as the file `out`, refusing to overwrite any of `inputs`:
/// - absent or a regular file: written to a temporary file beside it, then renamed over it
///   (a failure or an interruption leaves it as it was; an existing file's permissions are
///   kept); missing parent folders are created;
/// - a symbolic link: followed, the rules applied to its target (the link stays);
/// - a device, FIFO or socket: written through, in place (`/dev/full` fails as the device
///   does, `/dev/stdout` writes to standard output);
/// - a folder, a path ending in `/`, or a dangling link: refused.
pub fn write_file(out: &Path, bytes: &[u8], inputs: &Inputs) -> Result<(), Error> {
    if out.as_os_str().to_string_lossy().ends_with('/') {
        return Err(Error::NotAFile {
            path: out.to_path_buf(),
            why: "it ends in `/`, as a folder's path does",
        });
    }
    inputs.not_file(out, out)?;
    // `metadata` follows links: what is at the end of them decides.
    match std::fs::metadata(out) {
        Ok(m) if m.is_dir() => Err(Error::NotAFile {
            path: out.to_path_buf(),
            why: "it is a folder",
        }),
        // Also a link to a pipe or socket with no path (`/dev/stdout` into a pipe), and
        // anything under /dev or /proc: `/dev/stdout` redirected to a file is appended to
        // as the shell opened it, never replaced.
        Ok(m) if !m.is_file() || is_system_path(out) => write_through(out, bytes),
        Ok(m) => {
            let target = std::fs::canonicalize(out)
                .map_err(io(|| format!("cannot resolve {}", out.display())))?;
            replace(&target, bytes, Some(m.permissions()))
        }
        Err(_) if std::fs::symlink_metadata(out).is_ok() => Err(Error::NotAFile {
            path: out.to_path_buf(),
            why: "it is a symbolic link to nothing",
        }),
        Err(_) => {
            if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).map_err(io(|| {
                    format!(
                        "cannot create {}, the folder of {}",
                        parent.display(),
                        out.display()
                    )
                }))?;
            }
            replace(out, bytes, None)
        }
    }
}

/// Whether `out` names a device or a process's descriptor (`/dev/…`, `/proc/…`).
fn is_system_path(out: &Path) -> bool {
    out.starts_with("/dev") || out.starts_with("/proc")
}

fn write_through(target: &Path, bytes: &[u8]) -> Result<(), Error> {
    // Appending: a descriptor reopened through `/dev/stdout` (`>> log`) starts at offset 0
    // and would overwrite what the file held; a device or FIFO ignores it.
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(target)
        .map_err(io(|| format!("cannot open {}", target.display())))?;
    file.write_all(bytes)
        .and_then(|()| file.flush())
        .map_err(io(|| format!("writing {}", target.display())))
}

fn replace(
    target: &Path,
    bytes: &[u8],
    permissions: Option<std::fs::Permissions>,
) -> Result<(), Error> {
    for stale in super::staging::clear_stale(target) {
        super::announce(&format!(
            "removed {}, left by an interrupted run",
            stale.display()
        ));
    }
    let (staging, mut file) = Staging::beside(target, |p| std::fs::File::create_new(p))?;
    let temporary = staging.path();
    let write = || -> std::io::Result<()> {
        file.write_all(bytes)?;
        file.sync_all()?;
        if let Some(p) = permissions {
            file.set_permissions(p)?;
        }
        Ok(())
    };
    write().map_err(io(|| format!("writing {}", temporary.display())))?;
    let renamed = staging.put_in_place(|| std::fs::rename(temporary, target))?;
    renamed.map_err(io(|| {
        format!(
            "cannot move {} into place as {}",
            temporary.display(),
            target.display()
        )
    }))
}
