//! Import of measured track irregularities from CSV, validated and resampled
//! to a uniform grid.
//!
//! ## Format
//! A header line, then one row per position. Column `x_m` (position along the
//! track, strictly increasing) is required. Any of the components may follow,
//! each with its unit in the name, `_m` or `_mm`:
//! `vertical`, `alignment`, `cross_level`, `gauge` (cross level as the height
//! difference z_L − z_R, gauge as y_L − y_R, positive = wider), or the rail-wise
//! pairs `z_left`/`z_right` and `y_left`/`y_right`, which are turned into
//! v = (z_L+z_R)/2, c = z_L − z_R, a = (y_L+y_R)/2, g = y_L − y_R (see
//! [`crate::irregularity`]). A pair must be complete and may not be given together
//! with the components it defines. Missing components are zero. Lines starting
//! with `#` are comments; blank lines are skipped; fields may be quoted and
//! carry surrounding spaces (read with [`crate::table`]).
//!
//! ## Validation
//! Every error names the file and the 1-based line (the header is line 1):
//! unknown or duplicate columns, a column without a unit, a row with the wrong
//! number of fields, a value that is not a finite number, x not strictly
//! increasing, fewer than 2 rows, and gaps: a spacing more than
//! [`MAX_GAP_RATIO`] times the median spacing (interpolating across it would
//! invent track).
//!
//! ## Resampling
//! A natural C² cubic spline ([`crate::spline`]) through each component,
//! evaluated at x_0 + i·dx up to the last x. dx defaults to the median spacing
//! of the file. Going to a coarser dx than the file's does not low-pass filter
//! first: filter the data beforehand if it has power above 1/(2 dx).

use std::path::Path;

use crate::error::{Error, Result};
use crate::irregularity::TrackIrregularity;
use crate::spectra::Component;
use crate::spline::{CubicSpline, EndCondition};
use crate::table::Table;

/// Smallest resampling step, m: three decades below the 1 mm sample spacing
/// of rail roughness records (EN 15610:2019, *Rail roughness measurement*).
pub const MIN_DX_M: f64 = 1e-6;

/// Largest accepted spacing between rows, as a multiple of the median spacing.
pub const MAX_GAP_RATIO: f64 = 5.0;

/// Reads and resamples a measured irregularity CSV (see the module docs).
pub fn read_measured_csv(path: &Path, dx_m: Option<f64>) -> Result<TrackIrregularity> {
    let text = crate::input_file::read_text_capped(path, crate::input_file::MAX_CSV_BYTES)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    parse_measured_csv(&text, path, dx_m)
}

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    X,
    Component(Component),
    ZLeft,
    ZRight,
    YLeft,
    YRight,
}

const QUANTITIES: [(&str, Quantity); 9] = [
    ("x", Quantity::X),
    ("vertical", Quantity::Component(Component::Vertical)),
    ("alignment", Quantity::Component(Component::Alignment)),
    ("cross_level", Quantity::Component(Component::CrossLevel)),
    ("gauge", Quantity::Component(Component::Gauge)),
    ("z_left", Quantity::ZLeft),
    ("z_right", Quantity::ZRight),
    ("y_left", Quantity::YLeft),
    ("y_right", Quantity::YRight),
];

/// Parses a column name `<quantity>_m` or `<quantity>_mm` into the quantity and its factor to m.
fn parse_column(name: &str) -> std::result::Result<(Quantity, f64), String> {
    let (base, scale) = if let Some(b) = name.strip_suffix("_mm") {
        (b, 1e-3)
    } else if let Some(b) = name.strip_suffix("_m") {
        (b, 1.0)
    } else {
        return Err(format!(
            "column {name:?} has no unit: expected a name ending in _m or _mm"
        ));
    };
    let known = QUANTITIES
        .iter()
        .map(|q| q.0)
        .collect::<Vec<_>>()
        .join(", ");
    match QUANTITIES.iter().find(|q| q.0 == base) {
        Some(&(_, Quantity::X)) if scale != 1.0 => {
            Err(format!("column {name:?}: the position must be x_m, in m"))
        }
        Some(&(_, q)) => Ok((q, scale)),
        None => Err(format!(
            "unknown column {name:?}: expected x_m and any of {known}, each ending in _m or _mm"
        )),
    }
}

/// Parses measured irregularities from CSV text; `source_name` names the file in errors.
///
/// ```
/// use std::path::Path;
/// use track_data::measured::parse_measured_csv;
/// use track_data::spectra::Component;
/// let csv = "x_m,vertical_mm,gauge_mm\n0,1.0,0.5\n0.5,2.0,0.25\n1.0,1.5,0.0\n";
/// let t = parse_measured_csv(csv, Path::new("demo.csv"), None).unwrap();
/// assert_eq!(t.len(), 3);
/// assert!((t.component(Component::Vertical)[1] - 2.0e-3).abs() < 1e-15);
/// assert_eq!(t.component(Component::Alignment), &[0.0; 3]);
/// ```
pub fn parse_measured_csv(
    text: &str,
    source_name: &Path,
    dx_m: Option<f64>,
) -> Result<TrackIrregularity> {
    let err = |line: usize, msg: String| Error::parse(source_name, line, msg);
    let table = Table::read_header(text, source_name)?
        .ok_or_else(|| err(1, "empty file: expected a header line with x_m".into()))?;
    let header_line = table.header().line;
    let names = table.header().names.clone();
    let mut columns = Vec::new();
    for name in &names {
        let (q, scale) = parse_column(name).map_err(|m| err(header_line, m))?;
        if columns.iter().any(|&(p, _)| p == q) {
            return Err(err(header_line, format!("column {name:?} appears twice")));
        }
        columns.push((q, scale));
    }
    let has = |q| columns.iter().any(|&(p, _)| p == q);
    if !has(Quantity::X) {
        return Err(err(header_line, "no x_m column".into()));
    }
    for (a, b, defines) in [
        (
            Quantity::ZLeft,
            Quantity::ZRight,
            [Component::Vertical, Component::CrossLevel],
        ),
        (
            Quantity::YLeft,
            Quantity::YRight,
            [Component::Alignment, Component::Gauge],
        ),
    ] {
        if has(a) != has(b) {
            return Err(err(
                header_line,
                format!(
                    "{:?} without {:?}: rail-wise columns come in left/right pairs",
                    if has(a) { a } else { b },
                    if has(a) { b } else { a }
                ),
            ));
        }
        if has(a) && defines.iter().any(|&c| has(Quantity::Component(c))) {
            return Err(err(
                header_line,
                format!(
                    "the rail pair {a:?}/{b:?} defines {} and {}, which are also given",
                    defines[0], defines[1]
                ),
            ));
        }
    }
    // Read the rows (values in m).
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let rows = table.rows(&names)?;
    let mut data: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); columns.len()];
    for row in &rows {
        for ((&v, &(_, scale)), col) in row.values.iter().zip(&columns).zip(data.iter_mut()) {
            col.push(v * scale);
        }
    }
    let row_lines: Vec<usize> = rows.iter().map(|r| r.line).collect();
    let n = row_lines.len();
    if n < 2 {
        return Err(err(
            header_line,
            format!("{n} data rows, expected at least 2"),
        ));
    }
    let col = |q| columns.iter().position(|&(p, _)| p == q).map(|i| &data[i]);
    let x = col(Quantity::X).expect("x_m checked above").clone();
    for i in 1..n {
        if x[i] <= x[i - 1] {
            return Err(err(
                row_lines[i],
                format!(
                    "x_m = {} after {}: x must be strictly increasing",
                    x[i],
                    x[i - 1]
                ),
            ));
        }
    }
    let mut steps: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    for i in 1..n {
        if x[i] - x[i - 1] > MAX_GAP_RATIO * median {
            return Err(err(
                row_lines[i],
                format!(
                    "gap of {} m from x = {} to {} m, more than {MAX_GAP_RATIO} × the median spacing {median} m",
                    x[i] - x[i - 1],
                    x[i - 1],
                    x[i]
                ),
            ));
        }
    }
    let dx = dx_m.unwrap_or(median);
    let span = x[n - 1] - x[0];
    if !(dx.is_finite() && dx > 0.0 && dx <= span) {
        return Err(Error::invalid(
            "dx_m",
            dx,
            format!("a finite spacing > 0 m and at most the record span {span} m"),
        ));
    }
    if dx < MIN_DX_M {
        return Err(Error::invalid(
            "dx_m",
            dx,
            format!("a spacing of at least {MIN_DX_M:e} m (finer than any track record)"),
        ));
    }
    let samples = span / dx + 1.0;
    if samples > crate::synthesis::MAX_SAMPLES as f64 {
        return Err(Error::invalid(
            "dx_m",
            dx,
            format!(
                "a spacing giving at most {} samples over the record span {span} m (this one gives {samples:.3e})",
                crate::synthesis::MAX_SAMPLES
            ),
        ));
    }
    // The four components at the file's x.
    let zero = vec![0.0; n];
    let rail = |l, r, f: fn(f64, f64) -> f64| -> Option<Vec<f64>> {
        Some(
            col(l)?
                .iter()
                .zip(col(r)?)
                .map(|(&a, &b)| f(a, b))
                .collect(),
        )
    };
    let mean = |a: f64, b: f64| 0.5 * (a + b);
    let diff = |a: f64, b: f64| a - b;
    let raw = [
        col(Quantity::Component(Component::Vertical))
            .cloned()
            .or_else(|| rail(Quantity::ZLeft, Quantity::ZRight, mean)),
        col(Quantity::Component(Component::Alignment))
            .cloned()
            .or_else(|| rail(Quantity::YLeft, Quantity::YRight, mean)),
        col(Quantity::Component(Component::CrossLevel))
            .cloned()
            .or_else(|| rail(Quantity::ZLeft, Quantity::ZRight, diff)),
        col(Quantity::Component(Component::Gauge))
            .cloned()
            .or_else(|| rail(Quantity::YLeft, Quantity::YRight, diff)),
    ]
    .map(|c| c.unwrap_or_else(|| zero.clone()));
    // Resample on x_0 + i dx up to the last x (a relative tolerance keeps the end sample).
    let count = (span / dx * (1.0 + 1e-12)).floor() as usize + 1;
    let resample = |y: Vec<f64>| -> Result<Vec<f64>> {
        let s = CubicSpline::new(x.clone(), y, EndCondition::Natural)?;
        Ok((0..count).map(|i| s.value(x[0] + i as f64 * dx)).collect())
    };
    let [v, a, c, g] = raw;
    TrackIrregularity::new(
        x[0],
        dx,
        resample(v)?,
        resample(a)?,
        resample(c)?,
        resample(g)?,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, dx: Option<f64>) -> Result<TrackIrregularity> {
        parse_measured_csv(text, Path::new("track.csv"), dx)
    }

    fn message(text: &str) -> String {
        parse(text, None).unwrap_err().to_string()
    }

    #[test]
    fn reads_components_with_units_and_zero_fills() {
        let t = parse(
            "# measured\nx_m,vertical_mm,alignment_m\n0,1,0.002\n1,2,0.003\n2,3,0.004\n",
            None,
        )
        .unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t.dx_m(), 1.0);
        assert_eq!(t.component(Component::Vertical), &[1e-3, 2e-3, 3e-3]);
        assert_eq!(t.component(Component::Alignment), &[0.002, 0.003, 0.004]);
        assert_eq!(t.component(Component::Gauge), &[0.0; 3]);
    }

    #[test]
    fn rail_pairs_become_components() {
        let t = parse(
            "x_m,z_left_mm,z_right_mm,y_left_mm,y_right_mm\n0,3,1,2,-2\n0.5,3,1,2,-2\n",
            None,
        )
        .unwrap();
        assert!((t.component(Component::Vertical)[0] - 2e-3).abs() < 1e-15);
        assert!((t.component(Component::CrossLevel)[0] - 2e-3).abs() < 1e-15);
        assert!((t.component(Component::Alignment)[0]).abs() < 1e-15);
        assert!((t.component(Component::Gauge)[0] - 4e-3).abs() < 1e-15);
        // And back: the rails are what the file said.
        assert!((t.z_left()[1] - 3e-3).abs() < 1e-15 && (t.y_right()[1] + 2e-3).abs() < 1e-15);
    }

    #[test]
    fn resamples_a_smooth_signal_accurately() {
        // Non-uniform x, v = 1 mm sin(2πx/20): resampled to dx = 0.5 within 1e-5 mm (the
        // cubic-spline bound 5h⁴/384·max|v⁗| is 3e-6 mm for h = 0.4 m).
        let mut text = String::from("x_m,vertical_m\n");
        let mut x = 0.0;
        let mut k = 0;
        while x <= 100.0 {
            text += &format!("{x},{}\n", 1e-3 * (std::f64::consts::TAU * x / 20.0).sin());
            x += if k % 2 == 0 { 0.3 } else { 0.4 };
            k += 1;
        }
        let t = parse(&text, Some(0.5)).unwrap();
        assert_eq!(t.dx_m(), 0.5);
        for i in 20..t.len() - 20 {
            let xi = t.x_m(i);
            let exact = 1e-3 * (std::f64::consts::TAU * xi / 20.0).sin();
            assert!(
                (t.component(Component::Vertical)[i] - exact).abs() < 1e-8,
                "at {xi}"
            );
        }
    }

    #[test]
    fn malformed_files_name_the_line() {
        let e = message("x_m,vertical_mm\n0,1\n1,abc\n");
        assert!(e.starts_with("track.csv:3:") && e.contains("abc"), "{e}");
        let e = message("x_m,vertical_mm\n0,1\n1,2,3\n");
        assert!(
            e.starts_with("track.csv:3:") && e.contains("3 fields, expected 2"),
            "{e}"
        );
        let e = message("x_m,vertical_mm\n0,1\n2,2\n1,3\n");
        assert!(
            e.starts_with("track.csv:4:") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = message("x_m,vertical_mm\n0,1\n1,NaN\n");
        assert!(e.starts_with("track.csv:3:") && e.contains("finite"), "{e}");
        let e = message("x_m,vertical\n0,1\n");
        assert!(
            e.starts_with("track.csv:1:") && e.contains("_m or _mm"),
            "{e}"
        );
        let e = message("x_m,roll_m\n0,1\n");
        assert!(e.contains("unknown column \"roll_m\""), "{e}");
        let e = message("vertical_m\n0\n1\n");
        assert!(e.contains("no x_m column"), "{e}");
        let e = message("x_m,z_left_m\n0,1\n1,1\n");
        assert!(e.contains("pairs"), "{e}");
        let e = message("x_m,z_left_m,z_right_m,vertical_m\n0,1,1,1\n1,1,1,1\n");
        assert!(e.contains("also given"), "{e}");
        let e = message("x_m,gauge_mm,gauge_m\n0,1,1\n1,1,1\n");
        assert!(e.contains("twice"), "{e}");
        let e = message("x_m,gauge_mm\n0,1\n");
        assert!(e.contains("at least 2"), "{e}");
        let e = message("x_m,gauge_mm\n0,1\n1,1\n2,1\n20,1\n");
        assert!(e.starts_with("track.csv:5:") && e.contains("gap"), "{e}");
        let e = parse("x_m,gauge_mm\n0,1\n1,1\n", Some(-1.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("dx_m"), "{e}");
        for (dx, why) in [(1e-9, "at least"), (1e-6, "samples")] {
            let e = parse("x_m,gauge_mm\n0,1\n1000,1\n", Some(dx))
                .unwrap_err()
                .to_string();
            assert!(e.contains("dx_m") && e.contains(why), "{dx}: {e}");
        }
    }

    #[test]
    fn missing_file_is_an_io_error_with_the_path() {
        let e = read_measured_csv(Path::new("/nonexistent/track.csv"), None).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/track.csv"), "{e}");
    }
}
