//! The progress bar of the identification's solver passes (backward Riccati,
//! forward and covariance passes, [`inverse::progress`]) on stderr, in the
//! look of every railtwin bar ([`crate::progress_bar`]); indicatif draws only when stderr is a terminal
//! and stays quiet otherwise.

use std::sync::Arc;

/// Runs `f` with the solver's passes shown on one bar, then clears it.
pub fn with_solver_bar<T>(f: impl FnOnce() -> T) -> T {
    let bar = crate::progress_bar::progress_bar(
        0,
        "identifying: {msg:15} [{bar:40}] {percent:>3} % ({elapsed} elapsed, {eta} left)",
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
