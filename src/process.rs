//! How the `railtwin` process ends: on a reader that closed standard output,
//! on SIGINT/SIGTERM and on a panic.
//!
//! * Standard output closed by its reader (`railtwin model modes | head -1`):
//!   the program stops quietly with exit code 0, as `head`, `grep -q` and the
//!   other Unix filters do. Rust ignores SIGPIPE, so a write to the closed pipe
//!   fails with `EPIPE`: `println!` panics with "failed printing to stdout" (the
//!   panic hook recognises it and stays silent) and a `writeln!` returns an
//!   `io::Error` of kind `BrokenPipe` (recognised in the error chain).
//! * SIGINT/SIGTERM: the temporary files of the outputs being written
//!   (`.railtwin-*.tmp`, registered in [`twin::temp_files`]) are removed and
//!   the process exits with 128 + the signal number (130, 143), the shell
//!   convention. Finished files stay; unfinished ones never appear.
//! * Any other panic is a defect of the program: one line on standard error
//!   (message and source location) and exit code 2, the code of every other
//!   error. With `RUST_BACKTRACE` set (not `0`) the standard report with its
//!   backtrace is printed instead.

use std::any::Any;
use std::panic::Location;
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit code of every error, the panic included.
pub const ERROR_EXIT: u8 = 2;

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether a panic or error came from writing to a standard output that its
/// reader closed.
pub fn stdout_was_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::SeqCst)
}

/// The message of a panic payload (`panic!` with a literal or a formatted string).
pub fn payload_message(payload: &dyn Any) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "(no message)"
    }
}

/// Whether a panic message is the standard library's for a write to a closed
/// standard output (`print!`/`println!` on `EPIPE`).
pub fn is_closed_stdout_panic(message: &str) -> bool {
    message.starts_with("failed printing to stdout") && message.contains("Broken pipe")
}

/// The one line printed for a panic.
pub fn panic_line(message: &str, location: Option<&Location<'_>>) -> String {
    let first = message.lines().next().unwrap_or("");
    match location {
        Some(l) => format!(
            "error: internal error at {}:{}: {first} (a defect of railtwin: please report it with the command line; RUST_BACKTRACE=1 shows a backtrace)",
            l.file(),
            l.line()
        ),
        None => format!(
            "error: internal error: {first} (a defect of railtwin: please report it with the command line; RUST_BACKTRACE=1 shows a backtrace)"
        ),
    }
}

/// Whether `RUST_BACKTRACE` asks for backtraces.
fn backtraces_wanted() -> bool {
    std::env::var_os("RUST_BACKTRACE").is_some_and(|v| v != "0")
}

/// Installs the panic hook (see the module doc).
pub fn install_panic_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = payload_message(info.payload());
        if is_closed_stdout_panic(message) {
            STDOUT_CLOSED.store(true, Ordering::SeqCst);
            return;
        }
        if backtraces_wanted() {
            default(info);
        } else {
            eprintln!("{}", panic_line(message, info.location()));
        }
    }));
}

/// Starts the thread that removes the live temporary files on SIGINT/SIGTERM
/// and ends the process. Without it (the handler could not be installed) the
/// signals keep their default action; that is reported, not fatal.
pub fn install_signal_cleanup() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!(
                "warning: cannot install the SIGINT/SIGTERM handler ({e}); an interrupted run may leave .railtwin-*.tmp files"
            );
            return;
        }
    };
    let spawned = std::thread::Builder::new()
        .name("railtwin-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let n = twin::temp_files::remove_all();
                let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                if n > 0 {
                    eprintln!("\n{name}: stopped; removed {n} unfinished output file(s)");
                } else {
                    eprintln!("\n{name}: stopped");
                }
                std::process::exit(128 + sig);
            }
        });
    if let Err(e) = spawned {
        eprintln!("warning: cannot start the signal thread ({e})");
    }
}

/// The error and its causes on one line, `a: b: c`, each cause shown once: a
/// cause whose text its parent's message already contains (an OS error a
/// library repeats in its own message) is left out.
pub fn error_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Whether an error came from writing to a standard output its reader closed
/// (an `io::Error` of kind `BrokenPipe` anywhere in the chain).
pub fn is_closed_stdout_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_stdout_panic_is_recognised_and_nothing_else() {
        assert!(is_closed_stdout_panic(
            "failed printing to stdout: Broken pipe (os error 32)"
        ));
        assert!(!is_closed_stdout_panic(
            "failed printing to stdout: No space left on device (os error 28)"
        ));
        assert!(!is_closed_stdout_panic("index out of bounds"));
    }

    #[test]
    fn a_panic_is_one_line_with_its_location() {
        let l = Location::caller();
        let s = panic_line("capacity overflow\nsecond line", Some(l));
        assert_eq!(s.lines().count(), 1, "{s}");
        assert!(s.contains("capacity overflow") && !s.contains("second line"));
        assert!(s.contains(&format!("{}:{}", l.file(), l.line())), "{s}");
        let boxed: Box<dyn Any + Send> = Box::new(String::from("formatted 42"));
        assert_eq!(payload_message(boxed.as_ref()), "formatted 42");
        let lit: Box<dyn Any + Send> = Box::new("literal");
        assert_eq!(payload_message(lit.as_ref()), "literal");
    }

    #[test]
    fn a_cause_already_in_its_parent_is_printed_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        #[derive(Debug)]
        struct Wrapped(std::io::Error);
        impl std::fmt::Display for Wrapped {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "cannot read x.csv: {}", self.0)
            }
        }
        impl std::error::Error for Wrapped {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = anyhow::Error::new(Wrapped(io)).context("loading the wheel profile");
        assert_eq!(
            error_line(&e),
            "loading the wheel profile: cannot read x.csv: No such file"
        );
    }

    #[test]
    fn a_broken_pipe_anywhere_in_the_chain_is_a_closed_stdout() {
        let io = std::io::Error::from(std::io::ErrorKind::BrokenPipe);
        let e = anyhow::Error::new(io).context("while printing the modes");
        assert!(is_closed_stdout_error(&e));
        assert!(!is_closed_stdout_error(&anyhow::anyhow!("no such file")));
    }
}
