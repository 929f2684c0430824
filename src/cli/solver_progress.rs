//! The progress bar of the identification's solver passes (backward Riccati,
//! forward and covariance passes, [`inverse::progress`]) on stderr, in the
//! style of `simulate`'s bar; indicatif draws only when stderr is a terminal
//! and stays quiet otherwise.

use std::sync::Arc;

/// Runs `f` with the solver's passes shown on one bar, then clears it.
pub fn with_solver_bar<T>(f: impl FnOnce() -> T) -> T {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "identifying: {msg:15} [{bar:40}] {percent:>3} % ({elapsed} elapsed, {eta} left)",
        )
        .expect("the progress template is valid")
        .progress_chars("#>-"),
    );
    let b = bar.clone();
    inverse::progress::set_reporter(Some(Arc::new(move |pass, done, total| {
        if b.length() != Some(total as u64) {
            b.set_length(total as u64);
            b.reset_eta();
        }
        b.set_message(pass.name());
        b.set_position(done as u64);
    })));
    let out = f();
    inverse::progress::set_reporter(None);
    bar.finish_and_clear();
    out
}
