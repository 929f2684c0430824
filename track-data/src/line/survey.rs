//! A line from a survey CSV: `s_m,curvature_1pm,cant_m[,grade]`, one row per
//! surveyed position, read with [`crate::table`] (comments `#`, blank lines).
//!
//! s strictly increasing (the line starts at the first row: s is counted from
//! it); curvature signed (+ to the left), cant signed like the curvature (+
//! raises the right rail), grade dz/ds. Between rows every quantity is linear in
//! s, so each interval is a clothoid piece with a linear cant (and a parabolic
//! vertical piece with the grade column). Errors name the file and line: a bad
//! header, s not increasing, |cant| above the limit, fewer than two rows, a
//! |curvature| above 1/[`super::spec::MIN_RADIUS_M`].

use std::path::Path;

use super::spec::MIN_RADIUS_M;
use super::{Line, Piece, Segment, VerticalPiece};
use crate::error::{Error, Result};
use crate::table::Table;

/// Reads a survey file; `max_cant_m` and `rail_centres_m` as in a TOML line.
pub fn read_survey_csv(path: &Path, rail_centres_m: f64, max_cant_m: f64) -> Result<Line> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_survey_csv(&text, path, rail_centres_m, max_cant_m)
}

/// [`read_survey_csv`] from text; `path` names the file in errors.
pub fn parse_survey_csv(
    text: &str,
    path: &Path,
    rail_centres_m: f64,
    max_cant_m: f64,
) -> Result<Line> {
    let table = Table::read_header(text, path)?.ok_or_else(|| {
        Error::parse(
            path,
            1,
            "empty file: expected s_m,curvature_1pm,cant_m[,grade]",
        )
    })?;
    let names: Vec<String> = table.header().names.clone();
    let header_line = table.header().line;
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let with_grade = match names.as_slice() {
        ["s_m", "curvature_1pm", "cant_m"] => false,
        ["s_m", "curvature_1pm", "cant_m", "grade"] => true,
        _ => {
            return Err(Error::parse(
                path,
                header_line,
                format!(
                    "header {:?}: expected s_m,curvature_1pm,cant_m or s_m,curvature_1pm,cant_m,grade",
                    names.join(",")
                ),
            ));
        }
    };
    let rows = table.rows(&names)?;
    if rows.len() < 2 {
        return Err(Error::parse(
            path,
            rows.last()
                .map_or(table_line_after_header(text), |r| r.line),
            "a survey needs at least two rows",
        ));
    }
    for r in &rows {
        let (k, h) = (r.values[1], r.values[2]);
        if k.abs() > 1.0 / MIN_RADIUS_M {
            return Err(Error::parse(
                path,
                r.line,
                format!("curvature_1pm = {k}: |κ| above 1/{MIN_RADIUS_M} m"),
            ));
        }
        if h.abs() > max_cant_m {
            return Err(Error::parse(
                path,
                r.line,
                format!("cant_m = {h}: above the limit max_cant_m = {max_cant_m} m"),
            ));
        }
        if with_grade && r.values[3].abs() > 0.1 {
            return Err(Error::parse(
                path,
                r.line,
                format!("grade = {}: expected a grade within ±0.1", r.values[3]),
            ));
        }
    }
    let mut pieces = Vec::with_capacity(rows.len() - 1);
    let mut vertical = Vec::new();
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let l = b.values[0] - a.values[0];
        if l.is_nan() || l <= 0.0 {
            return Err(Error::parse(
                path,
                b.line,
                format!(
                    "s_m = {} does not increase (previous row: {})",
                    b.values[0], a.values[0]
                ),
            ));
        }
        pieces.push(Piece {
            label: format!("{}:{}", path.display(), a.line),
            kind: "survey",
            s0: 0.0,
            segment: Segment::linear(l, a.values[1], b.values[1]),
            cant: [a.values[2], b.values[2]],
            theta0: 0.0,
            xy0: [0.0, 0.0],
        });
        if with_grade {
            vertical.push(VerticalPiece {
                s0: 0.0,
                length: l,
                grade: [a.values[3], b.values[3]],
                z0: 0.0,
            });
        }
    }
    let name = path
        .file_stem()
        .map_or("survey".to_string(), |s| s.to_string_lossy().into_owned());
    Ok(Line::from_pieces(
        &name,
        rail_centres_m,
        max_cant_m,
        pieces,
        vertical,
    ))
}

/// The line after the header, for an error about a file without data rows.
fn table_line_after_header(text: &str) -> usize {
    text.lines().count().max(1)
}
