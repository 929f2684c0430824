//! Progress of the long passes of a solve, for a display in the caller (the
//! command line draws a bar): the exact backward Riccati pass, the forward
//! pass and the covariance pass of `dp`/`dp-steady` report (pass, steps done,
//! steps in the pass) every [`REPORT_EVERY`] steps and at the end of the pass.
//!
//! One reporter per process, set by the program that owns the display
//! ([`set_reporter`]); without one (the default, and in every library use)
//! a report is one relaxed atomic load. The reporter is called from the
//! solving thread; it must not allocate per call if the step loops are to stay
//! allocation-free (a bar's position update does not).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, RwLock};

/// A pass of the solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Backward Riccati-type recursion (gains and offsets).
    Backward,
    /// Forward pass (states and forces).
    Forward,
    /// Forward covariance pass (posterior σ).
    Covariance,
}

impl Pass {
    /// A short name for a display.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Backward => "backward pass",
            Pass::Forward => "forward pass",
            Pass::Covariance => "covariance pass",
        }
    }
}

/// The reporter: (pass, steps done, steps of the pass).
pub type Reporter = dyn Fn(Pass, usize, usize) + Send + Sync;

/// Steps between two reports.
pub const REPORT_EVERY: usize = 4096;

static ACTIVE: AtomicBool = AtomicBool::new(false);
static REPORTER: RwLock<Option<Arc<Reporter>>> = RwLock::new(None);

/// Sets (or, with `None`, removes) the process's reporter.
pub fn set_reporter(reporter: Option<Arc<Reporter>>) {
    let mut r = REPORTER.write().unwrap_or_else(|p| p.into_inner());
    ACTIVE.store(reporter.is_some(), Ordering::Relaxed);
    *r = reporter;
}

/// Reports `done` of `total` steps of `pass` when `done` is a multiple of
/// [`REPORT_EVERY`] or the end of the pass.
#[inline]
pub(crate) fn report(pass: Pass, done: usize, total: usize) {
    if !ACTIVE.load(Ordering::Relaxed) || !(done % REPORT_EVERY == 0 || done == total) {
        return;
    }
    let r = REPORTER.read().unwrap_or_else(|p| p.into_inner());
    if let Some(f) = r.as_ref() {
        f(pass, done, total);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// Reports arrive every REPORT_EVERY steps and at the end, in order, and
    /// none after the reporter is removed.
    #[test]
    fn reports_come_every_block_and_at_the_end() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let s2 = seen.clone();
        set_reporter(Some(Arc::new(move |p, d, t| {
            s2.lock().unwrap().push((p, d, t))
        })));
        let total = 2 * REPORT_EVERY + 5;
        for d in 1..=total {
            report(Pass::Forward, d, total);
        }
        set_reporter(None);
        report(Pass::Forward, total, total);
        let got = seen.lock().unwrap().clone();
        assert_eq!(
            got,
            vec![
                (Pass::Forward, REPORT_EVERY, total),
                (Pass::Forward, 2 * REPORT_EVERY, total),
                (Pass::Forward, total, total),
            ]
        );
    }
}
