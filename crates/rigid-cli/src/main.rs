//! `rigid`: rigid-body motion on Arrow files, from the command line.
//!
//! Data goes to stdout only, messages to stderr; exit 0 on success (also when the reader of
//! stdout goes away early), 1 on a data or I/O error, 2 on a usage error (`validate`: 3 when
//! rows fail). Errors are one line naming the file, column and row.

use std::process::ExitCode;

use clap::Parser;
use rigid_cli::cli::Cli;
use rigid_cli::common::{CliError, note};
use rigid_cli::run::{ctx_of, run};

/// SIGINT and SIGTERM (Ctrl-C, `kill`): remove every unfinished output file (the temporary
/// files of the open writers; a previous OUT stays as it was) and exit with 128 + the signal
/// number (130, 143). Handled on a thread of its own (signal-hook's self-pipe), so the clean-up
/// runs outside signal context. A later signal during the clean-up waits for it.
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("warning: no SIGINT/SIGTERM clean-up: {e}");
            return;
        }
    };
    let spawned = std::thread::Builder::new()
        .name("rigid-signals".to_owned())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                eprintln!("error: interrupted by {name}; unfinished output removed");
                rigid_arrow::abandon_all_and_exit(128 + sig);
            }
        });
    if let Err(e) = spawned {
        eprintln!("warning: no SIGINT/SIGTERM clean-up: {e}");
    }
}

/// The message of the last panic, kept by the panic hook for [`main`]'s report.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

fn main() -> ExitCode {
    // A last resort: a bug must still end in one line and exit code 1, not a backtrace, with
    // the temporary outputs removed. The hook only keeps the message: a panic that code inside
    // rigid catches on purpose (a dependency's assertion on corrupt input, turned into a data
    // error) must stay silent; one that reaches `main` unwinds (destructors remove temporary
    // files) and is reported there.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".to_owned());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let text = format!("{}{at}", msg.replace('\n', " "));
        *LAST_PANIC
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(text);
    }));
    match std::panic::catch_unwind(real_main) {
        Ok(code) => code,
        Err(_) => {
            let msg = LAST_PANIC
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take()
                .unwrap_or_else(|| "unknown".to_owned());
            eprintln!("error: internal error (please report): {msg}");
            ExitCode::from(1)
        }
    }
}

fn real_main() -> ExitCode {
    install_signal_handler();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version on stdout (exit 0) and usage errors on stderr (exit 2).
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let ctx = ctx_of(&cli.global);
    if let Some(n) = cli.global.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot start {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    match run(&ctx, cli.command) {
        Ok(msg) => {
            if let Some(m) = msg {
                note(&ctx, m);
            }
            ExitCode::SUCCESS
        }
        // The reader of stdout went away: stop quietly.
        Err(e) if e.is_closed_stdout() => ExitCode::SUCCESS,
        Err(CliError { msg, code, .. }) => {
            eprintln!("error: {}", msg.replace('\n', " "));
            ExitCode::from(code)
        }
    }
}
