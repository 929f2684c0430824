//! The one look of railtwin's progress bars (simulate, sweeps, the ladder,
//! critical-speed, the identification's passes): `#>-` on stderr, drawn by
//! indicatif only when stderr is a terminal and quiet otherwise (logs, pipes,
//! cluster jobs).

/// A bar of `len` steps (0: set later) with the indicatif `template`, a
/// constant of the caller.
pub fn progress_bar(len: u64, template: &'static str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    // Every caller's template is a constant that the tests exercise.
    let style = indicatif::ProgressStyle::with_template(template)
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("#>-");
    bar.set_style(style);
    bar
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_templates_in_use_parse() {
        for t in [
            "simulating [{bar:40}] {percent:>3} % ({elapsed} elapsed, {eta} left)",
            "sweep [{bar:40}] {pos}/{len} runs, {msg} ({elapsed} elapsed, ETA {eta})",
            "ladder [{bar:40}] {pos}/{len} rung x seed runs ({elapsed} elapsed, ETA {eta})",
            "root locus [{bar:40}] {pos}/{len} speeds ({elapsed} elapsed, {eta} left)",
            "ramp-down [{bar:40}] {percent:>3} % of the ramp ({elapsed} elapsed, at most {eta} left)",
            "identifying: {msg:15} [{bar:40}] {percent:>3} % ({elapsed} elapsed, {eta} left)",
        ] {
            assert!(indicatif::ProgressStyle::with_template(t).is_ok(), "{t}");
        }
    }
}
