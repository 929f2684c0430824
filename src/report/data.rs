//! Reading a closed-loop run folder for the report: the CSV tables
//! (`truth.csv`, `identified.csv`, `lcurve.csv`) and `manifest.json` with the
//! pipeline's readers ([`twin::run_folder`]), and `summary.json`,
//! as laid down in the run-folder contract (the `closed-loop` command's
//! documentation). Every error names the file, and for CSV data the line and
//! column.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use twin::run_folder::{
    Manifest, NamedColumns, RunFolderError, Table, read_manifest, read_named_columns, read_table,
};

/// `lambda` of summary.json.
#[derive(Debug, Clone, Deserialize)]
pub struct LambdaChoice {
    /// How λ was chosen (`l-curve`, `gcv`, …).
    pub choice: String,
    /// The chosen λ.
    pub value: f64,
}

/// One row of summary.json's `channels`.
#[derive(Debug, Clone, Deserialize)]
pub struct ChannelScore {
    /// Column name (as in truth.csv).
    pub name: String,
    /// wheel_vertical | wheelset_vertical | wheelset_lateral | wheel_lateral | acceleration.
    pub kind: String,
    /// Pearson correlation γ (study eq. 18).
    pub gamma: f64,
    /// Normalised RMS error.
    pub nrmse: f64,
    /// Peak |true|.
    pub peak_true: f64,
    /// Peak |identified|.
    pub peak_identified: f64,
}

/// A true/identified maximum pair. Either may be `null` in summary.json
/// (e.g. no per-wheel Y/Q in the truth).
#[derive(Debug, Clone, Deserialize)]
pub struct MaxPair {
    /// Maximum of the truth.
    #[serde(default)]
    pub max_true: Option<f64>,
    /// Maximum of the estimate.
    #[serde(default)]
    pub max_identified: Option<f64>,
}

/// summary.json of a closed-loop run.
#[derive(Debug, Clone, Deserialize)]
pub struct Summary {
    /// Version that wrote the run.
    pub railtwin_version: String,
    /// default | lab | highspeed.
    pub case: String,
    /// What --scenario said.
    pub scenario_name: String,
    /// Noise seed.
    pub seed: u64,
    /// Sensor noise, % of each channel's RMS.
    pub noise_pct: f64,
    /// Identification method.
    pub method: String,
    /// Inverse-model DOF set.
    pub dofs: String,
    /// Sensor groups.
    pub sensors: Vec<String>,
    /// Regularization.
    pub lambda: LambdaChoice,
    /// Filter applied identically to truth and estimate: `"none"` or an
    /// object with `kind`, `f_max_hz` and `reason` (see
    /// `twin::closed_loop::ScoreFilter::to_json`).
    pub filter: serde_json::Value,
    /// Scores per channel.
    pub channels: Vec<ChannelScore>,
    /// Maximum Y/Q; `null` when the identified channels do not allow it
    /// (the lab case identifies only wheelset sums P, no per-wheel Q or H).
    #[serde(default)]
    pub derailment_quotient: Option<MaxPair>,
    /// Maximum ΔQ/Q0; `null` when no per-wheel Q is identified.
    #[serde(default)]
    pub unloading_ratio: Option<MaxPair>,
    /// Timings of the phases, s.
    #[serde(default)]
    pub timings_s: serde_json::Map<String, serde_json::Value>,
    /// The identity of the run identified (`twin::provenance`).
    #[serde(default)]
    pub run_sha256: Option<String>,
}

/// Reads and parses a JSON file into `T`, naming the file on error.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not the expected JSON", path.display()))
}

/// The files of a run folder the report reads.
pub const RUN_FILES: [&str; 5] = [
    "summary.json",
    "manifest.json",
    "truth.csv",
    "identified.csv",
    "lcurve.csv",
];

/// Everything the report needs from a run folder.
#[derive(Debug, Clone)]
pub struct Run {
    /// The folder.
    pub dir: PathBuf,
    /// summary.json.
    pub summary: Summary,
    /// manifest.json (its scenario parsed and validated).
    pub manifest: Manifest,
    /// truth.csv (an empty field, e.g. `YQ_w1L` while the wheel is unloaded, is NaN).
    pub truth: Table,
    /// identified.csv (an empty field is NaN, as in truth.csv).
    pub identified: Table,
    /// lcurve.csv.
    pub lcurve: NamedColumns,
}

/// The error for a table without data rows (line 2 is the first data line).
fn no_rows(path: &Path) -> RunFolderError {
    RunFolderError::Bad {
        path: path.to_path_buf(),
        line: 2,
        column: None,
        message: "no data rows; at least one row after the header is expected".into(),
    }
}

impl Run {
    /// Reads the run folder; a missing file is named in the error.
    pub fn read(dir: &Path) -> Result<Run> {
        if !dir.is_dir() {
            bail!(
                "run folder {} does not exist or is not a folder",
                dir.display()
            );
        }
        for f in RUN_FILES {
            let p = dir.join(f);
            if !p.is_file() {
                bail!(
                    "run folder {} lacks {f} (a closed-loop run folder has {})",
                    dir.display(),
                    RUN_FILES.join(", ")
                );
            }
        }
        let summary: Summary = read_json(&dir.join("summary.json"))?;
        let manifest = read_manifest(&dir.join("manifest.json"))?;
        let of_run = manifest.json.get("run_sha256").and_then(|v| v.as_str());
        if let (Some(id), Some(run)) = (summary.run_sha256.as_deref(), of_run) {
            if id != run {
                bail!(
                    "run folder {}: summary.json is the identification of run {} but manifest.json describes run {} (run_sha256): truth, sensors and identification are not of one run; run closed-loop again into an empty folder",
                    dir.display(),
                    id.get(..12).unwrap_or(id),
                    run.get(..12).unwrap_or(run)
                );
            }
        }
        let truth = read_table(&dir.join("truth.csv"), true)?;
        let identified = read_table(&dir.join("identified.csv"), true)?;
        let lcurve = read_named_columns(&dir.join("lcurve.csv"))?;
        for t in [&truth, &identified] {
            if t.t.is_empty() {
                return Err(no_rows(&t.path).into());
            }
        }
        if lcurve.rows() == 0 {
            return Err(no_rows(&lcurve.path).into());
        }
        for c in ["lambda", "residual_norm", "solution_norm", "chosen"] {
            lcurve.require(c)?;
        }
        Ok(Run {
            dir: dir.to_path_buf(),
            summary,
            manifest,
            truth,
            identified,
            lcurve,
        })
    }

    /// For every row of identified.csv, the matching row of truth.csv (by `t_s`,
    /// [`Table::rows_at`]), or an error naming the first unmatched time.
    pub fn matched_rows(&self) -> Result<Vec<usize>> {
        self.truth.rows_at(&self.identified.t).map_err(|i| {
            anyhow::anyhow!(
                "{}: line {}: t_s = {} s has no matching row in truth.csv (the contract: same time base, rows trimmed only at the ends)",
                self.identified.path.display(),
                i + 2,
                self.identified.t[i]
            )
        })
    }
}
