//! A simulator run written to its folder while it runs: `truth` and `sensors`
//! as CSV (`.csv`, the run-folder contract of [`twin::run_folder`])
//! or Apache Parquet (`.parquet`, [`sim::output::parquet`]), streamed row by
//! row into temporary files of the folder and renamed into place at the end,
//! then `manifest.json`, written last and atomically. Memory stays bounded by
//! the filter window and one Parquet row group, whatever the duration.
//!
//! The rows are those of [`sim::run::run_scenario`], bit for bit, and a CSV
//! file is byte-identical to the one [`twin::run_folder::write_simulation`]
//! writes for the same run.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use sim::output::parquet::ParquetSink;
use sim::output::{Column, CsvSink, RowSink, sensor_columns_with};
use sim::run::{StreamedRun, run_scenario_streaming, table_layout};
use sim::scenario::Scenario;
use sim::sensors::SensorChannels;

use twin::run_folder::write_manifest;
use twin::temp_files::RegisteredTemp;

/// File format of the truth and sensor tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    /// Comma-separated text, a header line of column names.
    Csv,
    /// Apache Parquet, zstd, one DOUBLE column per channel.
    Parquet,
}

impl TableFormat {
    /// File extension.
    pub fn extension(self) -> &'static str {
        match self {
            TableFormat::Csv => "csv",
            TableFormat::Parquet => "parquet",
        }
    }
}

/// Seconds of output per Parquet row group.
pub const ROW_GROUP_SECONDS: f64 = 2.0;

/// A table being written into a temporary file of its folder.
struct TableFile {
    tmp: RegisteredTemp,
    path: PathBuf,
    sink: Box<dyn RowSink>,
}

/// Discards rows (a table the scenario's `[output]` turns off).
struct NoTable;

impl RowSink for NoTable {
    fn write_row(&mut self, _: &[Option<f64>]) -> std::io::Result<()> {
        Ok(())
    }
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn open_table(
    path: PathBuf,
    format: TableFormat,
    columns: &[Column],
    nullable: bool,
    group_rows: usize,
    metadata: &[(String, String)],
) -> Result<TableFile> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = RegisteredTemp::new_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    let file = tmp
        .as_file()
        .try_clone()
        .with_context(|| format!("while writing {}", path.display()))?;
    let w = BufWriter::with_capacity(1 << 16, file);
    let sink: Box<dyn RowSink> = match format {
        TableFormat::Csv => Box::new(CsvSink::new(w, columns)?),
        TableFormat::Parquet => Box::new(ParquetSink::new(
            w, columns, nullable, group_rows, metadata,
        )?),
    };
    Ok(TableFile { tmp, path, sink })
}

impl TableFile {
    fn persist(self) -> Result<()> {
        drop(self.sink);
        self.tmp
            .as_file()
            .sync_all()
            .with_context(|| format!("while writing {}", self.path.display()))?;
        self.tmp
            .persist(&self.path)
            .with_context(|| format!("cannot move the finished file to {}", self.path.display()))?;
        Ok(())
    }
}

/// Runs `sc` writing `truth.<ext>` and `sensors.<ext>` (as its `[output]`
/// asks) while it runs, then `manifest.json` (the fields of
/// [`twin::run_folder::write_simulation`] plus `format`, and
/// `extra`). `truth` sees every truth row on its way to the file (for
/// statistics); `progress(done, total)` as in [`run_scenario_streaming`].
pub fn simulate_into(
    dir: &Path,
    sc: &Scenario,
    format: TableFormat,
    truth_tap: &mut dyn FnMut(&[Option<f64>]),
    progress: &mut dyn FnMut(usize, usize),
    extra: &[(&str, serde_json::Value)],
) -> Result<StreamedRun> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let channels = SensorChannels {
        displacement: sc.output.displacement,
        velocity: sc.output.velocity,
    };
    let (tcols, names) = table_layout(sc)?;
    let scols = sensor_columns_with(&names, channels);
    let group_rows = (ROW_GROUP_SECONDS * sc.output_rate_hz).ceil() as usize;
    let metadata = vec![
        ("railtwin.scenario".to_string(), sc.to_json().to_string()),
        (
            "railtwin.version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ];
    let ext = format.extension();
    let mut truth = if sc.output.truth {
        let p = dir.join(format!("truth.{ext}"));
        Some(open_table(p, format, &tcols, true, group_rows, &metadata)?)
    } else {
        None
    };
    let mut sensors = if sc.output.sensors {
        let p = dir.join(format!("sensors.{ext}"));
        Some(open_table(p, format, &scols, false, group_rows, &metadata)?)
    } else {
        None
    };
    let mut no_truth = NoTable;
    let mut no_sensors = NoTable;
    let run = {
        let inner: &mut dyn RowSink = match truth.as_mut() {
            Some(t) => t.sink.as_mut(),
            None => &mut no_truth,
        };
        let mut tapped = Tap {
            inner,
            tap: truth_tap,
        };
        let s: &mut dyn RowSink = match sensors.as_mut() {
            Some(t) => t.sink.as_mut(),
            None => &mut no_sensors,
        };
        run_scenario_streaming(sc, channels, &mut tapped, s, progress)?
    };
    for t in [truth, sensors].into_iter().flatten() {
        t.persist()?;
    }
    let mut entries = vec![("format", serde_json::json!(ext))];
    if !run.warnings.is_empty() {
        entries.push(("warnings", serde_json::json!(run.warnings)));
    }
    entries.extend(extra.iter().cloned());
    write_manifest(
        dir,
        sc,
        run.stop.as_ref(),
        run.steps,
        &tcols,
        &scols,
        &entries,
    )?;
    Ok(run)
}

/// A sink that shows every row to `tap` before passing it on.
struct Tap<'a> {
    inner: &'a mut dyn RowSink,
    tap: &'a mut dyn FnMut(&[Option<f64>]),
}

impl RowSink for Tap<'_> {
    fn write_row(&mut self, row: &[Option<f64>]) -> std::io::Result<()> {
        (self.tap)(row);
        self.inner.write_row(row)
    }
    fn finish(&mut self) -> std::io::Result<()> {
        self.inner.finish()
    }
}
