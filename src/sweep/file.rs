//! The sweep file (TOML): a base scenario plus axes, crossed or zipped, and the
//! runs it expands to, each with a stable id and a seed of its own.
//!
//! ```toml
//! seed = 7                  # the sweep seed (required)
//! combine = "cross"         # "cross": every combination (default); "zip": the i-th values together
//! closed_loop = false       # true: identify and score every run (railtwin closed-loop)
//! [base]
//! scenario = "default"      # "default" or a scenario TOML, relative to the sweep file
//! duration_s = 2.0          # any scenario key overrides the base ([base.track] etc. too)
//! [axes]
//! speed_mps = [50, 60, 70, 83]
//! seed = "1..100"           # the track seed; "a..b" is every integer from a to b inclusive
//! "track.spectrum" = ["china-hsr", "sperling-high"]
//! noise_pct = [1, 5]        # sensor noise of the closed loop, % of RMS
//! ```
//! An axis is any scenario key by its dotted path (as in the scenario file),
//! `seed` (the track seed, `track.seed`) or `noise_pct`.
//!
//! # Run id and run seed
//! The canonical form of a run is its axis assignments `key=value` (value in
//! compact JSON), sorted by key and joined by `;`. The run id is `r` and the 16
//! hex digits of the 64-bit FNV-1a hash of that text (Fowler, Noll & Vo,
//! draft-eastlake-fnv-17, §2, offset basis 0xcbf29ce484222325, prime
//! 0x100000001b3); the run seed is SplitMix64 (Steele, Lea & Flood 2014,
//! "Fast splittable pseudorandom number generators", OOPSLA) of the sweep seed
//! XOR that hash. Both depend only on the sweep seed and the run's own axis
//! values: the same on any machine, in any order, whatever other runs exist.
//! The run seed seeds the closed loop's sensor noise; the track seed is the
//! `seed` axis (or the base scenario's).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use sim::scenario::Scenario;

/// How the axes combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// Every combination (Cartesian product), the first axis slowest.
    Cross,
    /// The i-th values of every axis together (all axes the same length).
    Zip,
}

/// A parsed sweep file.
#[derive(Debug, Clone)]
pub struct SweepFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// The sweep seed.
    pub seed: u64,
    /// How the axes combine.
    pub combine: Combine,
    /// Identify and score each run.
    pub closed_loop: bool,
    /// The base scenario as JSON (the axes are set into it).
    pub base: serde_json::Value,
    /// What the base scenario was (`default` or a path).
    pub base_name: String,
    /// Axes in key order (alphabetical, as the TOML table holds them): key and values.
    pub axes: Vec<(String, Vec<serde_json::Value>)>,
}

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct Run {
    /// Position in the expanded list (0-based).
    pub index: usize,
    /// Stable id (see the module doc).
    pub id: String,
    /// The run seed.
    pub seed: u64,
    /// Axis assignments in axis order.
    pub axes: Vec<(String, serde_json::Value)>,
    /// The scenario to run, validated.
    pub scenario: Result<Scenario, String>,
    /// Sensor noise of the closed loop, % of RMS.
    pub noise_pct: f64,
}

/// Sensor noise of a closed-loop run without a `noise_pct` axis, % of RMS
/// (the default of `railtwin closed-loop`).
pub const DEFAULT_NOISE_PCT: f64 = 5.0;

/// 64-bit FNV-1a of `bytes` (draft-eastlake-fnv-17 §2).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64's output function of `x` (Steele, Lea & Flood 2014).
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The canonical text of axis assignments (see the module doc).
pub fn canonical(axes: &[(String, serde_json::Value)]) -> String {
    let mut kv: Vec<String> = axes.iter().map(|(k, v)| format!("{k}={v}")).collect();
    kv.sort();
    kv.join(";")
}

fn toml_to_json(v: &toml::Value) -> serde_json::Value {
    match v {
        toml::Value::String(s) => serde_json::Value::String(s.clone()),
        toml::Value::Integer(i) => serde_json::json!(i),
        toml::Value::Float(f) => serde_json::json!(f),
        toml::Value::Boolean(b) => serde_json::Value::Bool(*b),
        toml::Value::Datetime(d) => serde_json::Value::String(d.to_string()),
        toml::Value::Array(a) => serde_json::Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => serde_json::Value::Object(
            t.iter()
                .map(|(k, v)| (k.clone(), toml_to_json(v)))
                .collect(),
        ),
    }
}

/// Sets `path` (dotted) in `doc` to `value`; the key must exist there.
fn set_path(
    doc: &mut serde_json::Value,
    path: &str,
    value: serde_json::Value,
) -> Result<(), String> {
    let mut cur = doc;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        let obj = cur
            .as_object_mut()
            .ok_or_else(|| format!("`{}` is not a table", parts[..i].join(".")))?;
        if !obj.contains_key(*p) {
            let have: Vec<&String> = obj.keys().collect();
            return Err(format!(
                "no scenario key `{path}` (at `{p}`; the keys there are {have:?})"
            ));
        }
        if i + 1 == parts.len() {
            obj.insert(p.to_string(), value);
            return Ok(());
        }
        cur = obj.get_mut(*p).ok_or("unreachable")?;
    }
    Ok(())
}

/// Merges the table `over` into `doc` key by key (tables recursively).
fn merge(doc: &mut serde_json::Value, over: &serde_json::Value, at: &str) -> Result<(), String> {
    let Some(o) = over.as_object() else {
        return Err(format!("`{at}` must be a table"));
    };
    for (k, v) in o {
        let path = if at.is_empty() {
            k.clone()
        } else {
            format!("{at}.{k}")
        };
        let target = doc
            .as_object_mut()
            .ok_or_else(|| format!("`{at}` is not a table"))?;
        match target.get_mut(k) {
            Some(t) if t.is_object() && v.is_object() => merge(t, v, &path)?,
            Some(t) => *t = v.clone(),
            None => {
                return Err(format!("no scenario key `{path}`"));
            }
        }
    }
    Ok(())
}

/// The values of an axis: an array, or a string `a..b` (integers a to b inclusive).
fn axis_values(key: &str, v: &toml::Value) -> Result<Vec<serde_json::Value>, String> {
    match v {
        toml::Value::Array(a) if !a.is_empty() => Ok(a.iter().map(toml_to_json).collect()),
        toml::Value::Array(_) => Err(format!("axis `{key}`: an empty list of values")),
        toml::Value::String(s) => {
            let (a, b) = s.split_once("..").ok_or_else(|| {
                format!("axis `{key}`: {s:?} is neither a list nor a range \"a..b\"")
            })?;
            let b = b.strip_prefix('=').unwrap_or(b);
            let (a, b): (i64, i64) = match (a.trim().parse(), b.trim().parse()) {
                (Ok(a), Ok(b)) if a <= b => (a, b),
                _ => {
                    return Err(format!(
                        "axis `{key}`: {s:?} is not a range \"a..b\" of integers a <= b"
                    ));
                }
            };
            if b - a >= 1_000_000 {
                return Err(format!(
                    "axis `{key}`: {s:?} has more than a million values"
                ));
            }
            Ok((a..=b).map(|i| serde_json::json!(i)).collect())
        }
        _ => Err(format!(
            "axis `{key}`: expected a list of values or a range \"a..b\""
        )),
    }
}

impl SweepFile {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<SweepFile> {
        let text =
            track_data::input_file::read_text_capped(path, track_data::input_file::MAX_TOML_BYTES)
                .with_context(|| format!("cannot read the sweep file {}", path.display()))?;
        Self::parse(&text, path)
    }

    /// Parses sweep text read from `path` (relative scenario paths resolve against its folder).
    pub fn parse(text: &str, path: &Path) -> Result<SweepFile> {
        let bad = |m: String| anyhow::anyhow!("{}: {m}", path.display());
        let doc: toml::Table =
            toml::from_str(text).map_err(|e| bad(format!("not valid TOML: {e}")))?;
        for k in doc.keys() {
            if !["seed", "combine", "closed_loop", "base", "axes"].contains(&k.as_str()) {
                return Err(bad(format!(
                    "unknown key `{k}` (expected seed, combine, closed_loop, [base], [axes])"
                )));
            }
        }
        let seed = match doc.get("seed") {
            Some(toml::Value::Integer(i)) if *i >= 0 => *i as u64,
            Some(v) => return Err(bad(format!("`seed` = {v}: expected an integer >= 0"))),
            None => return Err(bad("`seed` (the sweep seed, an integer) is missing".into())),
        };
        let combine = match doc.get("combine").map(|v| v.as_str()) {
            None | Some(Some("cross")) => Combine::Cross,
            Some(Some("zip")) => Combine::Zip,
            Some(_) => return Err(bad("`combine`: expected \"cross\" or \"zip\"".into())),
        };
        let closed_loop = match doc.get("closed_loop") {
            None => false,
            Some(toml::Value::Boolean(b)) => *b,
            Some(v) => return Err(bad(format!("`closed_loop` = {v}: expected true or false"))),
        };
        let base_t = match doc.get("base") {
            Some(toml::Value::Table(t)) => t.clone(),
            None => toml::Table::new(),
            Some(_) => return Err(bad("`base` must be a table".into())),
        };
        let base_name = match base_t.get("scenario") {
            None => "default".to_string(),
            Some(toml::Value::String(s)) => s.clone(),
            Some(_) => return Err(bad("`base.scenario`: expected \"default\" or a file".into())),
        };
        let scenario_src = if base_name == "default" {
            base_name.clone()
        } else {
            let p = Path::new(&base_name);
            let p = if p.is_relative() {
                path.parent().unwrap_or(Path::new(".")).join(p)
            } else {
                p.to_path_buf()
            };
            p.display().to_string()
        };
        let scenario =
            Scenario::load(&scenario_src).map_err(|e| bad(format!("`base.scenario`: {e}")))?;
        let mut base = scenario.to_json();
        let mut over = toml_to_json(&toml::Value::Table(base_t));
        if let Some(o) = over.as_object_mut() {
            o.remove("scenario");
        }
        merge(&mut base, &over, "").map_err(|e| bad(format!("[base]: {e}")))?;
        let mut axes = Vec::new();
        match doc.get("axes") {
            None => {}
            Some(toml::Value::Table(t)) => {
                for (k, v) in t {
                    // a dotted key written without quotes is a nested table
                    flatten_axis(k, v, &mut axes).map_err(&bad)?;
                }
            }
            Some(_) => return Err(bad("`axes` must be a table".into())),
        }
        for (k, _) in &axes {
            if k == "seed" || k == "noise_pct" {
                continue;
            }
            let mut probe = base.clone();
            let current = k.split('.').try_fold(&base, |v, p| v.get(p));
            let current = current.cloned().unwrap_or(serde_json::Value::Null);
            set_path(&mut probe, k, current).map_err(|e| bad(format!("axis `{k}`: {e}")))?;
        }
        if combine == Combine::Zip {
            if let Some((k0, v0)) = axes.first() {
                for (k, v) in &axes {
                    if v.len() != v0.len() {
                        return Err(bad(format!(
                            "combine = \"zip\": axis `{k}` has {} values but `{k0}` has {}",
                            v.len(),
                            v0.len()
                        )));
                    }
                }
            }
        }
        Ok(SweepFile {
            path: path.to_path_buf(),
            seed,
            combine,
            closed_loop,
            base,
            base_name,
            axes,
        })
    }

    /// Every run, in order (crossed: the axes in key order, the first slowest).
    pub fn runs(&self) -> Result<Vec<Run>> {
        let n_axes = self.axes.len();
        let lens: Vec<usize> = self.axes.iter().map(|(_, v)| v.len()).collect();
        let count = match self.combine {
            _ if n_axes == 0 => 1,
            Combine::Zip => lens[0],
            Combine::Cross => lens
                .iter()
                .try_fold(1usize, |a, b| a.checked_mul(*b))
                .unwrap_or(usize::MAX),
        };
        if count > 10_000_000 {
            bail!(
                "{}: the axes give {count} runs; at most 10 000 000 are allowed",
                self.path.display()
            );
        }
        let mut out = Vec::with_capacity(count);
        let mut ids = std::collections::HashMap::new();
        for index in 0..count {
            let mut pick = vec![0; n_axes];
            match self.combine {
                Combine::Zip => pick.iter_mut().for_each(|p| *p = index),
                Combine::Cross => {
                    let mut r = index;
                    for a in (0..n_axes).rev() {
                        pick[a] = r % lens[a];
                        r /= lens[a];
                    }
                }
            }
            let axes: Vec<(String, serde_json::Value)> = self
                .axes
                .iter()
                .zip(&pick)
                .map(|((k, v), &i)| (k.clone(), v[i].clone()))
                .collect();
            let text = canonical(&axes);
            let h = fnv1a64(text.as_bytes());
            let id = format!("r{h:016x}");
            if let Some(j) = ids.insert(id.clone(), index) {
                bail!(
                    "{}: runs {j} and {index} have the same axis values ({text}); every run must differ",
                    self.path.display()
                );
            }
            let (scenario, noise_pct) = self.scenario_of(&axes);
            out.push(Run {
                index,
                id,
                seed: splitmix64(self.seed ^ h),
                axes,
                scenario,
                noise_pct,
            });
        }
        Ok(out)
    }

    /// The scenario and noise of one assignment; a bad value is the run's error.
    fn scenario_of(&self, axes: &[(String, serde_json::Value)]) -> (Result<Scenario, String>, f64) {
        let mut doc = self.base.clone();
        let mut noise = DEFAULT_NOISE_PCT;
        for (k, v) in axes {
            let r = match k.as_str() {
                "noise_pct" => match v.as_f64() {
                    Some(x) if x.is_finite() && x >= 0.0 => {
                        noise = x;
                        Ok(())
                    }
                    _ => Err(format!(
                        "noise_pct = {v}: expected a finite percentage >= 0"
                    )),
                },
                "seed" => set_path(&mut doc, "track.seed", v.clone()),
                _ => set_path(&mut doc, k, v.clone()),
            };
            if let Err(e) = r {
                return (Err(format!("axis `{k}`: {e}")), noise);
            }
        }
        let name = format!("{} with the sweep's axes", self.base_name);
        let sc = serde_json::from_value::<Scenario>(doc)
            .map_err(|e| format!("{name}: {e}"))
            .and_then(|sc| sc.validate(&name).map(|_| sc).map_err(|e| e.to_string()));
        (sc, noise)
    }
}

/// Axis `key = value`; a nested table (an unquoted dotted key) gives dotted keys.
fn flatten_axis(
    key: &str,
    v: &toml::Value,
    out: &mut Vec<(String, Vec<serde_json::Value>)>,
) -> Result<(), String> {
    if let toml::Value::Table(t) = v {
        for (k, v) in t {
            flatten_axis(&format!("{key}.{k}"), v, out)?;
        }
        return Ok(());
    }
    out.push((key.to_string(), axis_values(key, v)?));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepFile> {
        SweepFile::parse(text, Path::new("s.toml"))
    }

    #[test]
    fn fnv_and_splitmix_match_their_published_values() {
        // FNV-1a 64 test vectors (draft-eastlake-fnv-17, appendix C): "" and "a".
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        // SplitMix64 seeded with 0: the first output is 0xe220a8397b1dcdaf
        // (Vigna's reference splitmix64.c).
        assert_eq!(splitmix64(0), 0xe220a8397b1dcdaf);
    }

    #[test]
    fn crossed_axes_give_every_combination_with_ids_independent_of_order() {
        let s = parse(
            "seed = 3\n[base]\nduration_s = 1.0\n[axes]\nspeed_mps = [50, 60]\nseed = \"1..3\"\n",
        )
        .unwrap();
        let runs = s.runs().unwrap();
        assert_eq!(runs.len(), 6);
        let sc = runs[4].scenario.as_ref().unwrap();
        // key order: seed (slowest), then speed_mps
        assert_eq!(
            (sc.speed_mps, sc.track.seed, sc.duration_s),
            (50.0, Some(3), 1.0)
        );
        // the same runs with the axes in the other order: the same ids and seeds
        let t = parse(
            "seed = 3\n[base]\nduration_s = 1.0\n[axes]\nseed = \"1..3\"\nspeed_mps = [60, 50]\n",
        )
        .unwrap();
        let mut a: Vec<(String, u64)> = runs.iter().map(|r| (r.id.clone(), r.seed)).collect();
        let mut b: Vec<(String, u64)> = t
            .runs()
            .unwrap()
            .iter()
            .map(|r| (r.id.clone(), r.seed))
            .collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
        // another sweep seed: the same ids, other run seeds
        let u = parse("seed = 4\n[axes]\nspeed_mps = [50, 60]\nseed = \"1..3\"\n").unwrap();
        let ru = u.runs().unwrap();
        assert_eq!(ru[0].id, runs[0].id);
        assert_ne!(ru[0].seed, runs[0].seed);
    }

    #[test]
    fn zipped_axes_and_bad_input_are_reported_by_key() {
        let s = parse("seed = 1\ncombine = \"zip\"\n[axes]\nspeed_mps = [50, 60]\n\"track.spectrum\" = [\"china-hsr\", \"nope\"]\n").unwrap();
        let runs = s.runs().unwrap();
        assert_eq!(runs.len(), 2);
        assert!(runs[0].scenario.is_ok());
        // a bad value fails that run only
        let e = runs[1].scenario.as_ref().unwrap_err();
        assert!(e.contains("nope") || e.contains("spectrum"), "{e}");
        let e = parse("seed = 1\ncombine = \"zip\"\n[axes]\nspeed_mps = [50, 60]\nseed = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml") && e.contains("`speed_mps` has 2 values but `seed` has 1"),
            "{e}"
        );
        let e = parse("seed = 1\n[axes]\n\"track.nonsense\" = [1]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("track.nonsense"), "{e}");
        let e = parse("[axes]\nspeed_mps = [50]\n").unwrap_err().to_string();
        assert!(e.contains("`seed`") && e.contains("missing"), "{e}");
        let e = parse("seed = 1\n[axes]\nseed = \"5..2\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a <= b"), "{e}");
    }
}
