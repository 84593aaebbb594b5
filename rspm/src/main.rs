//! `rspm`: the command-line front of the toolkit.

mod cli;

use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser;

use cli::stdio::{self, note};

fn main() -> ExitCode {
    stop_cleanly_on_signals();
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => return usage(&e),
    };
    match cli::run(args).and_then(|code| stdio::flush().map(|()| code)) {
        Ok(code) => code,
        Err(e) => {
            note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// A usage error on standard error (exit 2), or the help or version asked for on standard
/// output (exit 0, or 2 if it cannot be written).
fn usage(e: &clap::Error) -> ExitCode {
    if e.use_stderr() {
        let _ = e.print();
        return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
    }
    let written = stdio::stdout().and_then(|mut out| {
        write!(out, "{}", e.render())?;
        Ok(())
    });
    match written.and_then(|()| stdio::flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// On SIGINT, SIGTERM or SIGHUP: removes the unfinished output (every staging folder and
/// temporary file, so earlier output stays as it was) and exits with 128 + the signal's
/// number, as a shell reports it (130, 143, 129).
fn stop_cleanly_on_signals() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
            Ok(signals) => signals,
            Err(e) => {
                note!(
                    "note: cannot watch for Ctrl-C ({e}): an interrupted run may leave a staging folder, which the next run removes"
                );
                return;
            }
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                rsp_experiment::output::abandon_all();
                note!("rspm: stopped by signal {signal}; unfinished output removed");
                std::process::exit(128 + signal);
            }
        });
    }
}
