//! Standard output and standard error as every command uses them: output that cannot be
//! written is an error (exit 2), and a failing standard error is never a reason to panic.

use std::io::{self, StdoutLock, Write};

/// A note to the user on standard error, ignoring a standard error that cannot be written
/// (closed, full): what `eprintln!` does, without its panic.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
pub(crate) use note;

/// Standard output, locked, whose write errors say they are standard output's. A standard
/// output that was closed when rspm started (`>&-`) is refused here, before anything is
/// computed for it.
pub fn stdout() -> anyhow::Result<Stdout> {
    if closed_at_start() {
        anyhow::bail!(
            "standard output is closed: redirect it to a file, or to /dev/null to discard it"
        );
    }
    Ok(Stdout(io::stdout().lock()))
}

/// Flushes standard output: a full disk or a closed pipe found only now is still an error.
pub fn flush() -> anyhow::Result<()> {
    io::stdout()
        .flush()
        .map_err(|e| anyhow::anyhow!("cannot write to standard output: {e}"))
}

/// [`stdout`]'s handle.
pub struct Stdout(StdoutLock<'static>);

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf).map_err(on_stdout)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush().map_err(on_stdout)
    }
}

fn on_stdout(e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("cannot write to standard output: {e}"))
}

/// Whether file descriptor 1 was closed when the process started. The Rust runtime opens
/// `/dev/null` read-write in place of a closed standard descriptor, so output would vanish
/// without an error; a shell's `>/dev/null` opens it write-only, which stays allowed.
fn closed_at_start() -> bool {
    #[cfg(target_os = "linux")]
    {
        let is_null = std::fs::read_link("/proc/self/fd/1")
            .is_ok_and(|target| target == std::path::Path::new("/dev/null"));
        let read_write = std::fs::read_to_string("/proc/self/fdinfo/1").is_ok_and(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("flags:"))
                .and_then(|flags| u32::from_str_radix(flags.trim(), 8).ok())
                .is_some_and(|flags| flags & 0o3 == 0o2)
        });
        is_null && read_write
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}
