//! What a run was made with, carried in its manifest so that its results can
//! be reproduced and checked later whatever happens to the files it named:
//!
//! * `vehicle_parameters`: the vehicle's TOML text as it was read (a built-in's
//!   embedded file or the user's file), its source and the SHA-256 of the text;
//! * `contact_sha256`: the SHA-256 of the `[contact]` actually used (the
//!   scenario's after any command-line override, as JSON with sorted keys);
//! * `run_sha256`: the SHA-256 of the scenario as run (JSON with sorted keys)
//!   followed by the vehicle's hash: the identity of the run. An
//!   identification records the `run_sha256` of the run it identified, and
//!   `railtwin report` refuses to draw truth, sensors and identification of
//!   different runs on one page.
//!
//! SHA-256: FIPS 180-4 (the `sha2` crate), written as 64 lowercase hex digits.

use anyhow::{Context, Result, bail};
use sha2::{Digest, Sha256};

use sim::scenario::Scenario;

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The vehicle parameter set of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParameters {
    /// Where the text came from (`built-in vehicle "crh380a"` or a path).
    pub source: String,
    /// The TOML text, comments included.
    pub toml: String,
    /// SHA-256 of `toml`.
    pub sha256: String,
}

impl VehicleParameters {
    /// The parameters `vehicle_models::builtin::load(name_or_path)` reads.
    pub fn of(name_or_path: &str) -> Result<Self> {
        let (source, toml) = vehicle_models::builtin::source_text(name_or_path)?;
        let sha256 = sha256_hex(toml.as_bytes());
        Ok(Self {
            source,
            toml,
            sha256,
        })
    }

    /// The manifest entry.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "source": self.source,
            "toml": self.toml,
            "sha256": self.sha256,
        })
    }

    /// The entry `vehicle_parameters` of a manifest, if it has one, with its
    /// hash checked against its text (`what` names the manifest in errors).
    pub fn from_manifest(json: &serde_json::Value, what: &str) -> Result<Option<Self>> {
        let Some(v) = json.get("vehicle_parameters") else {
            return Ok(None);
        };
        let field = |k: &str| -> Result<String> {
            v.get(k)
                .and_then(|x| x.as_str())
                .map(str::to_string)
                .with_context(|| format!("{what}: `vehicle_parameters.{k}` is missing or not text"))
        };
        let p = Self {
            source: field("source")?,
            toml: field("toml")?,
            sha256: field("sha256")?,
        };
        let actual = sha256_hex(p.toml.as_bytes());
        if actual != p.sha256 {
            bail!(
                "{what}: `vehicle_parameters.toml` does not match its `sha256` ({} recorded, {actual} computed): the manifest was edited",
                p.sha256
            );
        }
        Ok(Some(p))
    }

    /// The validated vehicle of the text.
    pub fn vehicle(&self, what: &str) -> Result<vehicle_models::Vehicle> {
        Ok(vehicle_models::Vehicle::from_toml_str(
            &self.toml,
            &format!("{what}: vehicle_parameters (from {})", self.source),
        )?)
    }
}

/// The manifest entries of a run of `sc`: `vehicle_parameters`,
/// `contact_sha256`, `run_sha256`.
pub fn manifest_entries(sc: &Scenario) -> Result<Vec<(&'static str, serde_json::Value)>> {
    let vehicle = VehicleParameters::of(&sc.vehicle)?;
    let contact = serde_json::to_string(&serde_json::to_value(&sc.contact)?)?;
    Ok(vec![
        ("contact_sha256", sha256_hex(contact.as_bytes()).into()),
        ("run_sha256", run_sha256(sc, &vehicle.sha256).into()),
        ("vehicle_parameters", vehicle.to_json()),
    ])
}

/// The identity of a run of `sc` and the hash of its vehicle text, reading
/// the vehicle as [`VehicleParameters::of`] does.
pub fn run_identity(sc: &Scenario) -> Result<(String, String)> {
    let vehicle = VehicleParameters::of(&sc.vehicle)?.sha256;
    Ok((run_sha256(sc, &vehicle), vehicle))
}

/// The identity of a run of `sc` with a vehicle text of hash `vehicle_sha256`.
pub fn run_sha256(sc: &Scenario, vehicle_sha256: &str) -> String {
    let mut text = sc.to_json().to_string();
    text.push('\n');
    text.push_str(vehicle_sha256);
    sha256_hex(text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_the_fips_example() {
        // FIPS 180-4 / NIST CSRC example "abc".
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn an_edited_vehicle_text_is_refused_and_the_run_identity_follows_the_scenario() {
        let sc = Scenario::default_scenario();
        let entries = manifest_entries(&sc).unwrap();
        let mut json = serde_json::Map::new();
        for (k, v) in &entries {
            json.insert(k.to_string(), v.clone());
        }
        let mut json = serde_json::Value::Object(json);
        let p = VehicleParameters::from_manifest(&json, "m.json")
            .unwrap()
            .unwrap();
        assert_eq!(p.vehicle("m.json").unwrap().name, "crh380a");
        json["vehicle_parameters"]["toml"] = p.toml.replace("[[body]]", "[[body]] ").into();
        let e = VehicleParameters::from_manifest(&json, "m.json").unwrap_err();
        assert!(e.to_string().contains("was edited"), "{e}");
        let mut other = sc.clone();
        other.speed_mps += 1.0;
        assert_ne!(run_sha256(&sc, &p.sha256), run_sha256(&other, &p.sha256));
    }
}

/// The files a run folder's results may consist of (simulate, identify,
/// closed-loop, report): what `--force` removes before a new run.
pub const RESULT_FILES: &[&str] = &[
    "manifest.json",
    "truth.csv",
    "truth.parquet",
    "sensors.csv",
    "sensors.parquet",
    "sensors_noisy.csv",
    "identified.csv",
    "reconstructed.csv",
    "lcurve.csv",
    "summary.json",
    "report.html",
];

/// Makes `dir` ready for the results of the run `run_sha256`: a folder that
/// holds the results of another run (its `manifest.json` names another
/// `run_sha256`, or none) is refused, unless `force`, which removes the
/// files of [`RESULT_FILES`] first. A folder of the same run is rewritten
/// in place, file by file, atomically. `option` names the flag in errors.
pub fn claim_out_folder(
    dir: &std::path::Path,
    run_sha256: &str,
    force: bool,
    option: &str,
) -> Result<()> {
    let manifest = dir.join("manifest.json");
    if !manifest.is_file() {
        return Ok(());
    }
    let held = std::fs::read_to_string(&manifest)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|j| {
            j.get("run_sha256")
                .and_then(|v| v.as_str())
                .map(str::to_string)
        });
    if held.as_deref() == Some(run_sha256) {
        return Ok(());
    }
    if !force {
        bail!(
            "{option} {}: holds the results of another run ({}; this run is {}): give an empty folder, or --force to replace them",
            dir.display(),
            held.as_deref()
                .map_or("a manifest without run_sha256".to_string(), |h| format!(
                    "run_sha256 {}",
                    &h[..h.len().min(12)]
                )),
            &run_sha256[..run_sha256.len().min(12)]
        );
    }
    for f in RESULT_FILES {
        let p = dir.join(f);
        if p.is_file() {
            std::fs::remove_file(&p)
                .with_context(|| format!("--force: cannot remove {}", p.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod folder_tests {
    use super::*;

    #[test]
    fn a_folder_of_another_run_is_refused_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        claim_out_folder(d, "aaaa", false, "--out").unwrap();
        std::fs::write(d.join("manifest.json"), r#"{"run_sha256": "aaaa"}"#).unwrap();
        std::fs::write(d.join("summary.json"), "{}").unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        claim_out_folder(d, "aaaa", false, "--out").unwrap();
        let e = claim_out_folder(d, "bbbb", false, "--out").unwrap_err();
        assert!(
            e.to_string().contains("another run") && e.to_string().contains("--force"),
            "{e}"
        );
        claim_out_folder(d, "bbbb", true, "--out").unwrap();
        assert!(!d.join("manifest.json").exists() && !d.join("summary.json").exists());
        assert!(
            d.join("notes.txt").exists(),
            "a file that is not a result stays"
        );
    }
}
