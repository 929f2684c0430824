//! Truth columns of a run on a designed line ([`crate::track::line_following`]),
//! appended after the truth (and flexible-track) columns, through the same
//! anti-alias filter: where the vehicle is on the line, the quasi-static
//! quantities of the curve there, and the angle of attack of every wheelset.
//!
//! The cant deficiency is I = (E − h)·sgn κ with the equilibrium cant
//! E = e·sin(atan(V²κ/g)) (`docs/track.md` §4: E ≈ 11.8·V²/R mm with V in km/h;
//! I = E − h); the unbalanced lateral acceleration is the exact track-plane
//! value a_q = V²κ·cos φ − g·sin φ (`docs/track.md` §4: a_q ≈ g·I/e).

use super::{Column, Decimator, Recorder, col};

/// The line columns for `n_ws` wheelsets, in CSV order.
pub fn line_columns(n_ws: usize) -> Vec<Column> {
    let mut c = vec![
        col(
            "line_s_m".into(),
            "m",
            "distance along the line of the vehicle's origin (x = 0 of the design positions)",
        ),
        col(
            "curvature_1pm".into(),
            "1/m",
            "curvature of the line there, + to the left",
        ),
        col("cant_m".into(), "m", "cant there, + raises the right rail"),
        col(
            "cant_deficiency_m".into(),
            "m",
            "equilibrium cant minus cant, (E - h) sgn(curvature), E = e sin(atan(V^2 k/g)); + when the cant is short of the speed's",
        ),
        col(
            "unbalanced_lateral_mps2".into(),
            "m/s^2",
            "lateral acceleration in the track plane not balanced by the cant, V^2 k cos(phi) - g sin(phi), + to the left",
        ),
    ];
    for k in 0..n_ws {
        c.push(col(
            format!("aoa_w{}_rad", k + 1),
            "rad",
            "angle of attack: yaw of the wheelset against the track tangent under it, + turning left",
        ));
    }
    c
}

impl Recorder {
    /// Also records the line channels ([`line_columns`], from
    /// [`crate::run::StepRecord::line`]) at the end of each truth row.
    pub fn with_line(mut self, on: bool) -> Recorder {
        let width = 5 + self.n_ws;
        self.line = on.then(|| Decimator::new(self.truth.d, vec![false; width]));
        self.line_row = Vec::with_capacity(width);
        if on {
            self.truth_out.reserve(width);
        }
        self
    }

    /// Feeds the line channels of one step to their filter; true when an
    /// output row is complete (then in `line_row`).
    pub(super) fn push_line(&mut self, r: &crate::run::StepRecord) -> bool {
        let Some(dec) = self.line.as_mut() else {
            return false;
        };
        match dec.push(&r.line) {
            Some(out) => {
                self.line_row.clear();
                self.line_row.extend_from_slice(out);
                true
            }
            None => false,
        }
    }
}
