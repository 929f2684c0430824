//! The run folder shared by `railtwin simulate`, `identify`, `closed-loop` and
//! `report` (contract: the project notes' "closed-loop run folder"): writing the
//! simulator's `truth.csv`, `sensors.csv` and `manifest.json` in one place, and
//! reading the folder's tables (sensors, truth, identified, L-curve) and its
//! manifest back with every bad input reported by file, line and column.
//!
//! CSV layout: a header line of column names, then one row per sample; numbers
//! in any form Rust's `f64` parser accepts; in truth files an empty field means
//! "undefined" (e.g. Y/Q while a wheel is unloaded).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use sim::output::{Column, write_csv};
use sim::run::RunOutcome;
use sim::scenario::Scenario;

use crate::output::write_atomically;

/// A bad run-folder file, with the place and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// File.
        path: PathBuf,
        /// OS message.
        message: String,
    },
    /// Malformed content at a line (1-based) and optionally a column.
    #[error("{path}, line {line}{}: {message}", column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default())]
    Bad {
        /// File.
        path: PathBuf,
        /// Line number (1 = header).
        line: usize,
        /// Column name, if one.
        column: Option<String>,
        /// What is wrong and what was expected.
        message: String,
    },
}

fn columns_json(cols: &[Column]) -> serde_json::Value {
    serde_json::Value::Array(
        cols.iter()
            .map(|c| serde_json::json!({"name": c.name, "unit": c.unit, "description": c.description}))
            .collect(),
    )
}

/// Writes a finished (or partial) simulator run to `dir`: `truth.csv` and
/// `sensors.csv` (as the scenario's `[output]` asks) and `manifest.json`
/// (`railtwin_version`, `status`, `stop_reason`, `steps_completed`, `seed`,
/// `scenario` as run, the column lists and the anti-alias filter). Every file
/// is written atomically. `extra` entries are added to the manifest's top level.
pub fn write_simulation(
    dir: &Path,
    sc: &Scenario,
    out: &RunOutcome,
    extra: &[(&str, serde_json::Value)],
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let tcols = out.truth_columns();
    let scols = out.sensor_columns();
    if sc.output.truth {
        write_atomically(&dir.join("truth.csv"), |w| {
            write_csv(w, &tcols, out.recorder.truth_rows.iter().cloned())?;
            Ok(())
        })?;
    }
    if sc.output.sensors {
        write_sensor_rows(&dir.join("sensors.csv"), &scols, &out.recorder.sensor_rows)?;
    }
    let mut entries: Vec<(&str, serde_json::Value)> = Vec::new();
    if !out.warnings.is_empty() {
        entries.push(("warnings", serde_json::json!(out.warnings)));
    }
    entries.extend(extra.iter().cloned());
    write_manifest(
        dir,
        sc,
        out.stop.as_ref(),
        out.steps,
        &tcols,
        &scols,
        &entries,
    )
}

/// Writes a run's `manifest.json` atomically: `railtwin_version`, `status`
/// (`partial` when the run stopped early), `stop_reason`, `steps_completed`,
/// `seed`, `scenario` as run, the column lists of the tables the scenario
/// writes, the anti-alias filter and the output samples it trims at the end
/// (`trimmed_end_samples`, `trimmed_end_s`), then the `extra` entries at the
/// top level.
/// Written last, so a run folder with a manifest is finished.
pub fn write_manifest(
    dir: &Path,
    sc: &Scenario,
    stop: Option<&sim::run::StopReason>,
    steps: usize,
    tcols: &[Column],
    scols: &[Column],
    extra: &[(&str, serde_json::Value)],
) -> Result<()> {
    // The last samples whose filter window would reach past the run's end.
    let trimmed = sim::output::trimmed_end_samples(steps, sc.decimation());
    let status = if stop.is_some() {
        "partial"
    } else {
        "complete"
    };
    let mut manifest = serde_json::json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "status": status,
        "stop_reason": stop.map(|s| s.to_string()),
        "steps_completed": steps,
        "seed": sc.track.seed,
        "scenario": sc.to_json(),
        "truth_columns": if sc.output.truth { columns_json(tcols) } else { serde_json::Value::Null },
        "sensor_columns": if sc.output.sensors { columns_json(scols) } else { serde_json::Value::Null },
        "anti_alias_filter": "zero-delay Blackman-windowed-sinc FIR, cut-off at half the output rate, transition +-0.1 output rate, >= 74 dB stop band (sim::output)",
        "trimmed_end_samples": trimmed,
        "trimmed_end_s": trimmed as f64 / sc.output_rate_hz,
    });
    for (k, v) in crate::provenance::manifest_entries(sc)? {
        manifest[k] = v;
    }
    for (k, v) in extra {
        manifest[*k] = v.clone();
    }
    write_atomically(&dir.join("manifest.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &manifest)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Writes sensor rows (`t_s` first, then the channels of `cols`) atomically.
pub fn write_sensor_rows(path: &Path, cols: &[Column], rows: &[Vec<f64>]) -> Result<()> {
    write_atomically(path, |w| {
        write_csv(
            w,
            cols,
            rows.iter().map(|r| r.iter().map(|v| Some(*v)).collect()),
        )?;
        Ok(())
    })
}

/// Writes a table of named columns (`t_s` first) atomically, numbers in
/// shortest round-trip form.
pub fn write_table(path: &Path, names: &[String], columns: &[Vec<f64>]) -> Result<()> {
    let cols: Vec<Column> = names
        .iter()
        .map(|n| Column {
            name: n.clone(),
            unit: String::new(),
            description: String::new(),
        })
        .collect();
    let n = columns.first().map_or(0, |c| c.len());
    write_atomically(path, |w| {
        write_csv(
            w,
            &cols,
            (0..n).map(|i| columns.iter().map(|c| Some(c[i])).collect()),
        )?;
        Ok(())
    })
}

/// For every time of `times`, the index of the time of `t` within a tenth of
/// `t`'s sample interval, in order; `Err(i)` names the index of the first time
/// that has none.
pub fn matching_rows(t: &[f64], times: &[f64]) -> Result<Vec<usize>, usize> {
    let tol = 0.1 * if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    let mut out = Vec::with_capacity(times.len());
    let mut j = 0;
    for (i, &ti) in times.iter().enumerate() {
        while j < t.len() && t[j] < ti - tol {
            j += 1;
        }
        if j >= t.len() || (t[j] - ti).abs() > tol {
            return Err(i);
        }
        out.push(j);
    }
    Ok(out)
}

/// A table read from a run folder: the time column and named value columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File it came from.
    pub path: PathBuf,
    /// Column names after `t_s`.
    pub names: Vec<String>,
    /// `t_s`, s.
    pub t: Vec<f64>,
    /// One vector per column of `names` (`NaN` = empty field, where the
    /// reader allowed them: truth files, and identified.csv in the report).
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        column_in(&self.names, &self.columns, name)
    }

    /// The column called `name`, or an error naming the file, the column and
    /// the columns there are.
    pub fn require(&self, name: &str) -> Result<&[f64], RunFolderError> {
        self.column(name)
            .ok_or_else(|| missing_column(&self.path, name, &self.names, Some("t_s")))
    }

    /// For every time of `times`, the index of the row with that `t_s` (within
    /// a tenth of this table's sample interval), in order; `Err(i)` names the
    /// index of the first time that has no row (the run-folder contract: one
    /// time base, rows trimmed only at the ends).
    pub fn rows_at(&self, times: &[f64]) -> Result<Vec<usize>, usize> {
        matching_rows(&self.t, times)
    }

    /// The sample interval, checked to be uniform within 1e-6 of itself
    /// (the simulator writes `k·dt`; a measured file may carry rounding).
    pub fn uniform_interval(&self) -> Result<f64, RunFolderError> {
        let bad = |line: usize, message: String| RunFolderError::Bad {
            path: self.path.clone(),
            line,
            column: Some("t_s".into()),
            message,
        };
        if self.t.len() < 2 {
            return Err(bad(
                1,
                format!(
                    "{} data rows; at least 2 are needed to know the sample rate",
                    self.t.len()
                ),
            ));
        }
        let dt = (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64;
        if dt.is_nan() || dt <= 0.0 {
            return Err(bad(2, "time does not increase".into()));
        }
        for i in 1..self.t.len() {
            let d = self.t[i] - self.t[i - 1];
            if (d - dt).abs() > 1e-6 * dt {
                return Err(bad(
                    i + 2,
                    format!(
                        "non-uniform time: step {d:e} s from the previous row, but the record's mean step is {dt:e} s (uniform sampling expected)"
                    ),
                ));
            }
        }
        Ok(dt)
    }
}

/// A numeric table without a time column (e.g. `lcurve.csv`): the header's
/// names and one column per name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedColumns {
    /// File it came from.
    pub path: PathBuf,
    /// Column names, in file order.
    pub names: Vec<String>,
    /// One vector per column of `names`.
    pub columns: Vec<Vec<f64>>,
}

impl NamedColumns {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        column_in(&self.names, &self.columns, name)
    }

    /// The column called `name`, or an error naming the file, the column and
    /// the columns there are.
    pub fn require(&self, name: &str) -> Result<&[f64], RunFolderError> {
        self.column(name)
            .ok_or_else(|| missing_column(&self.path, name, &self.names, None))
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.len())
    }
}

/// The column of `columns` whose name in `names` is `name`.
fn column_in<'a>(names: &[String], columns: &'a [Vec<f64>], name: &str) -> Option<&'a [f64]> {
    names
        .iter()
        .position(|n| n == name)
        .map(|i| columns[i].as_slice())
}

/// The error for a column the header lacks (line 1: the header).
fn missing_column(
    path: &Path,
    name: &str,
    names: &[String],
    first: Option<&str>,
) -> RunFolderError {
    let have: Vec<&str> = first
        .into_iter()
        .chain(names.iter().map(String::as_str))
        .collect();
    RunFolderError::Bad {
        path: path.to_path_buf(),
        line: 1,
        column: Some(name.to_string()),
        message: format!(
            "no such column; a column of that name is expected (the header has {})",
            have.join(",")
        ),
    }
}

/// Reads a CSV table whose first column is `t_s`. With `allow_empty`, empty
/// fields are read as NaN (undefined truth values); otherwise every field must
/// be a finite number. NaN and ±Inf written out are always an error, and so is
/// an empty `t_s`.
pub fn read_table(path: &Path, allow_empty: bool) -> Result<Table, RunFolderError> {
    let (mut names, mut columns) = read_csv(path, true, allow_empty)?;
    let t = columns.remove(0);
    names.remove(0);
    Ok(Table {
        path: path.to_path_buf(),
        names,
        t,
        columns,
    })
}

/// Reads a CSV table of named numeric columns (any names, e.g. `lcurve.csv`);
/// every field must be a finite number.
pub fn read_named_columns(path: &Path) -> Result<NamedColumns, RunFolderError> {
    let (names, columns) = read_csv(path, false, false)?;
    Ok(NamedColumns {
        path: path.to_path_buf(),
        names,
        columns,
    })
}

/// The one CSV parser of the run folder: a header line of distinct, non-empty
/// names (the first one `t_s` when `time_first`), then rows of as many fields.
/// Blank lines are skipped; errors give the file's line number. With
/// `allow_empty`, an empty field after the first column is NaN.
fn read_csv(
    path: &Path,
    time_first: bool,
    allow_empty: bool,
) -> Result<(Vec<String>, Vec<Vec<f64>>), RunFolderError> {
    use std::io::{BufRead, Read};
    use track_data::input_file::MAX_CSV_BYTES;
    // read line by line (a record is not held as text as well as numbers)
    let io_err = |message: String| RunFolderError::Io {
        path: path.to_path_buf(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| io_err(e.to_string()))?;
    let mut reader = std::io::BufReader::new(file.take(MAX_CSV_BYTES.saturating_add(1)));
    let mut consumed: u64 = 0;
    let mut buf = String::new();
    // the next line without its end (`\n` or `\r\n`), or None at the end of the file
    let mut next_line = |buf: &mut String| -> Result<bool, RunFolderError> {
        buf.clear();
        let n = reader.read_line(buf).map_err(|e| {
            if e.kind() == std::io::ErrorKind::InvalidData {
                io_err(format!("not UTF-8 text ({e})"))
            } else {
                io_err(e.to_string())
            }
        })?;
        consumed += n as u64;
        if consumed > MAX_CSV_BYTES {
            return Err(io_err(format!(
                "larger than {} MiB, the limit for this kind of file",
                MAX_CSV_BYTES >> 20
            )));
        }
        if n == 0 {
            return Ok(false);
        }
        if buf.ends_with('\n') {
            buf.pop();
            if buf.ends_with('\r') {
                buf.pop();
            }
        }
        Ok(true)
    };
    let bad = |line: usize, column: Option<String>, message: String| RunFolderError::Bad {
        path: path.to_path_buf(),
        line,
        column,
        message,
    };
    let mut line_no = 0usize;
    let header = loop {
        if !next_line(&mut buf)? {
            return Err(bad(1, None, "empty file; a header line is expected".into()));
        }
        line_no += 1;
        if !buf.trim().is_empty() {
            break (line_no - 1, buf.clone());
        }
    };
    let names: Vec<String> = header.1.split(',').map(|s| s.trim().to_string()).collect();
    if time_first && names[0] != "t_s" {
        return Err(bad(
            header.0 + 1,
            Some(names[0].clone()),
            "the first column must be `t_s` (time, s)".into(),
        ));
    }
    for (i, n) in names.iter().enumerate() {
        if n.is_empty() {
            return Err(bad(
                header.0 + 1,
                None,
                format!("column {} has an empty name", i + 1),
            ));
        }
        if names[..i].contains(n) {
            return Err(bad(
                header.0 + 1,
                Some(n.clone()),
                "duplicate column name".into(),
            ));
        }
    }
    let mut columns = vec![Vec::new(); names.len()];
    while next_line(&mut buf)? {
        let (i, l) = (line_no, buf.as_str());
        line_no += 1;
        if l.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = l.split(',').collect();
        if fields.len() != names.len() {
            return Err(bad(
                i + 1,
                None,
                format!(
                    "{} fields but the header has {} columns",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        for (c, f) in fields.iter().enumerate() {
            let f = f.trim();
            let v = if f.is_empty() && allow_empty && c > 0 {
                f64::NAN
            } else {
                let v: f64 = f.parse().map_err(|_| {
                    bad(
                        i + 1,
                        Some(names[c].clone()),
                        format!("{f:?} is not a number"),
                    )
                })?;
                if !v.is_finite() {
                    return Err(bad(
                        i + 1,
                        Some(names[c].clone()),
                        format!("{f} is not a finite number"),
                    ));
                }
                v
            };
            columns[c].push(v);
        }
    }
    Ok((names, columns))
}

/// `manifest.json` of a run folder: what `identify` and the report need.
#[derive(Debug, Clone)]
pub struct Manifest {
    /// The scenario as run (vehicle, speed, output rate), validated.
    pub scenario: Scenario,
    /// The whole JSON document (`scenario`, `seed`, `railtwin_version`, …).
    pub json: serde_json::Value,
}

/// Reads `manifest.json` of a run folder; its `scenario` must parse and pass
/// [`Scenario::validate`].
pub fn read_manifest(path: &Path) -> Result<Manifest, RunFolderError> {
    use track_data::input_file::{MAX_TOML_BYTES, read_text_capped};
    let text = read_text_capped(path, MAX_TOML_BYTES).map_err(|e| RunFolderError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |message: String| RunFolderError::Bad {
        path: path.to_path_buf(),
        line: 1,
        column: None,
        message,
    };
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
    let sc = json
        .get("scenario")
        .ok_or_else(|| bad("no `scenario` entry (the scenario as run) is present".into()))?;
    let scenario: Scenario = serde_json::from_value(sc.clone())
        .map_err(|e| bad(format!("field `scenario` is not a valid scenario: {e}")))?;
    scenario
        .validate("the scenario as run")
        .map_err(|e| bad(format!("field `scenario`: {e}")))?;
    Ok(Manifest { scenario, json })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn empty_truth_fields_are_nan_only_where_allowed() {
        let dir = tempfile::tempdir().unwrap();
        // the simulator leaves Y/Q empty while a wheel is unloaded
        let p = file(dir.path(), "truth.csv", "t_s,Q_N,YQ\n0,1.5,0.1\n0.5,0,\n");
        let t = read_table(&p, true).unwrap();
        assert_eq!(t.t, [0.0, 0.5]);
        assert_eq!(t.column("Q_N").unwrap(), [1.5, 0.0]);
        let yq = t.column("YQ").unwrap();
        assert_eq!(yq[0], 0.1);
        assert!(yq[1].is_nan());
        let e = read_table(&p, false).unwrap_err().to_string();
        assert!(
            e.contains("truth.csv") && e.contains("line 3") && e.contains("column `YQ`"),
            "{e}"
        );
        // an empty time is never allowed
        let p = file(dir.path(), "bad_t.csv", "t_s,a\n0,1\n,2\n");
        let e = read_table(&p, true).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("column `t_s`"), "{e}");
    }

    #[test]
    fn tables_without_time_and_missing_columns_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let text = "lambda,residual_norm,chosen\n1e-3,2.5,0\n1e-2,3.5,1\n";
        let p = file(dir.path(), "lcurve.csv", text);
        let l = read_named_columns(&p).unwrap();
        assert_eq!(l.rows(), 2);
        assert_eq!(l.column("chosen").unwrap(), [0.0, 1.0]);
        let e = l.require("solution_norm").unwrap_err().to_string();
        assert!(
            e.contains("lcurve.csv")
                && e.contains("line 1")
                && e.contains("column `solution_norm`")
                && e.contains("lambda,residual_norm,chosen"),
            "{e}"
        );
        // the same file is not a time table
        let e = read_table(&p, false).unwrap_err().to_string();
        assert!(e.contains("column `lambda`") && e.contains("`t_s`"), "{e}");
        let p = file(dir.path(), "l2.csv", "lambda,chosen\n1e-3,yes\n");
        let e = read_named_columns(&p).unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("column `chosen`") && e.contains("not a number"),
            "{e}"
        );
    }

    #[test]
    fn rows_are_matched_by_time_with_trimmed_ends_only() {
        let truth = Table {
            path: "truth.csv".into(),
            names: vec![],
            t: (0..10).map(|i| i as f64 * 0.5e-3).collect(),
            columns: vec![],
        };
        assert_eq!(truth.rows_at(&[1.0e-3, 1.5e-3, 2.0e-3]), Ok(vec![2, 3, 4]));
        // a time between two rows, or past the end, has no row
        assert_eq!(truth.rows_at(&[1.0e-3, 1.25e-3]), Err(1));
        assert_eq!(truth.rows_at(&[4.5e-3, 5.0e-3]), Err(1));
    }

    #[test]
    fn a_manifest_with_an_invalid_scenario_is_refused_naming_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let mut sc = Scenario::default_scenario().to_json();
        sc["speed_mps"] = serde_json::json!(-1.0);
        let text = serde_json::json!({"scenario": sc, "seed": 1}).to_string();
        let p = file(dir.path(), "manifest.json", &text);
        let e = read_manifest(&p).unwrap_err().to_string();
        assert!(
            e.contains("manifest.json") && e.contains("speed_mps") && e.contains("-1"),
            "{e}"
        );
        let p = file(dir.path(), "m2.json", "{\"seed\": 1}");
        let e = read_manifest(&p).unwrap_err().to_string();
        assert!(e.contains("m2.json") && e.contains("`scenario`"), "{e}");
    }
}
