//! The `railtwin` command-line program. See `railtwin --help`; how the process
//! ends (closed standard output, signals, panics) is [`railtwin::process`].

use std::process::ExitCode;

use railtwin::process;

fn main() -> ExitCode {
    process::install_panic_hook();
    process::install_signal_cleanup();
    let cli = railtwin::cli::parse();
    // A panic unwinds to here (dropping, and so removing, the temporary files
    // on its way); the hook has already printed its line.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| railtwin::cli::run(cli))) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) if process::is_closed_stdout_error(&e) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("error: {}", process::error_line(&e));
            ExitCode::from(process::ERROR_EXIT)
        }
        Err(_) if process::stdout_was_closed() => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(process::ERROR_EXIT),
    }
}
