//! Property tests of the input parsers: the embedded files with their numbers
//! replaced by extreme values (nan, inf, -inf, ±1e308, 5e-324, 0, -0, and
//! huge or tiny literals) must parse to a validated value or a located error,
//! never a panic, a hang or an allocation beyond the limits. A bounded number
//! of cases per parser keeps the whole file within seconds.
//!
//! Targets: vehicle TOML, scenario TOML, measured track CSV, profile CSV, the
//! run folder's manifest and sensor table, the sweep file, the line TOML, the
//! field channel map, and an exported identification problem (JSON, read back
//! and solved when it passes).

use proptest::prelude::*;
use std::path::Path;

/// The extreme-number dictionary.
const DICTIONARY: [&str; 12] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "5e-324",
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1e-300",
    "123456789012345678901234567890",
];

/// Byte ranges of the numeric literals of `text` (a digit run with its sign,
/// point and exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let mut j = i;
            while j < b.len()
                && (b[j].is_ascii_digit()
                    || b[j] == b'.'
                    || b[j] == b'e'
                    || b[j] == b'E'
                    || ((b[j] == b'-' || b[j] == b'+') && (b[j - 1] == b'e' || b[j - 1] == b'E')))
            {
                j += 1;
            }
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            spans.push((s, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// `text` with up to three of its numbers replaced by dictionary entries.
fn mutated(text: &'static str) -> impl Strategy<Value = String> {
    let spans = number_spans(text);
    prop::collection::vec((any::<prop::sample::Index>(), 0..DICTIONARY.len()), 1..=3).prop_map(
        move |edits| {
            let mut chosen: Vec<(usize, usize, &str)> = edits
                .iter()
                .map(|(i, d)| {
                    let (a, b) = spans[i.index(spans.len())];
                    (a, b, DICTIONARY[*d])
                })
                .collect();
            chosen.sort_by_key(|c| std::cmp::Reverse(c.0));
            chosen.dedup_by_key(|c| c.0);
            let mut t = text.to_string();
            for (a, b, v) in chosen {
                t.replace_range(a..b, v);
            }
            t
        },
    )
}

/// 48 cases per target. A failing case's seed is saved in
/// `tests/regressions/parsers_fuzz.txt` (commit it: every later run replays it
/// first), and the minimal failing input is printed.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..ProptestConfig::default()
    }
}

const MEASURED_TRACK: &str = "# measured track\nx_m,vertical_mm,alignment_mm,cross_level_mm,gauge_mm\n0,0.1,0.2,0.3,0.4\n0.25,0.2,0.1,0.0,0.5\n0.5,0.3,0.0,-0.1,0.4\n0.75,0.1,-0.2,0.2,0.3\n1.0,0.0,0.1,0.1,0.2\n";

const SWEEP: &str =
    "seed = 11\n[base]\nduration_s = 0.2\n[axes]\nspeed_mps = [60, 70, 5]\nseed = \"1..2\"\n";

/// A profile of 21 points on a 460 mm circle around the tape circle.
fn profile_csv() -> &'static str {
    "y_mm,z_mm\n-50,2.7\n-45,2.2\n-40,1.7\n-35,1.3\n-30,0.98\n-25,0.68\n-20,0.43\n-15,0.24\n-10,0.11\n-5,0.027\n0,0\n5,0.027\n10,0.11\n15,0.24\n20,0.43\n25,0.68\n30,0.98\n35,1.3\n40,1.7\n45,2.2\n50,2.7\n"
}

fn scratch(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = dir.path().join(name);
    std::fs::write(&p, text).expect("write the case");
    (dir, p)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn vehicle_toml(text in mutated(vehicle_models::builtin::builtin_text("crh380a").expect("built-in"))) {
        let _ = vehicle_models::Vehicle::from_toml_str(&text, "fuzz.toml");
    }

    #[test]
    fn scenario_toml(text in mutated(sim::scenario::DEFAULT_SCENARIO)) {
        if let Ok(s) = sim::scenario::Scenario::from_toml_str(&text, "fuzz.toml") {
            // What passes is within the limits that size the work.
            prop_assert!(s.time_step_s >= sim::limits::MIN_TIME_STEP_S);
            prop_assert!(s.speed_mps <= sim::limits::MAX_SPEED_MPS);
            prop_assert!((s.step_count() as f64) <= sim::limits::MAX_STEPS);
            prop_assert!(s.decimation() <= sim::limits::MAX_DECIMATION);
        }
    }

    #[test]
    fn measured_track_csv(text in mutated(MEASURED_TRACK), dx in prop::sample::select(vec![None, Some(0.25), Some(1e-9), Some(f64::NAN), Some(1e308)])) {
        let r = track_data::measured::parse_measured_csv(&text, Path::new("fuzz.csv"), dx);
        if let Ok(t) = r {
            prop_assert!(t.len() >= 2 && t.len() <= track_data::synthesis::MAX_SAMPLES);
        }
    }

    #[test]
    fn profile_csv_text(text in mutated(profile_csv())) {
        let _ = track_data::profile::Profile::from_csv_str(&text, "fuzz.csv", track_data::profile::ProfileKind::Wheel);
    }

    #[test]
    fn sweep_file(text in mutated(SWEEP)) {
        if let Ok(f) = railtwin::sweep::file::SweepFile::parse(&text, Path::new("fuzz.toml")) {
            let _ = f.runs();
        }
    }
}

/// A channel map of a few axle-box and bogie channels of crh380a.
fn channel_map_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let v = vehicle_models::builtin::load("crh380a").expect("built-in");
        let names: Vec<String> = ["acc_ab1L_z_mps2", "acc_ab1R_z_mps2", "acc_bf1_y_mps2"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        twin::field::channel_map::template("crh380a", &v, &names)
    })
}

/// The export of a small identification problem (a 1-DOF oscillator seen by
/// an accelerometer, 50 samples).
fn problem_json() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        use nalgebra::DMatrix;
        let cm = inverse::ContinuousModel::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e4, -20.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::zeros(2, 0),
            DMatrix::from_row_slice(1, 2, &[-1e4, -20.0]),
            DMatrix::from_row_slice(1, 1, &[1.0]),
            DMatrix::zeros(1, 0),
            vec!["x_m".into(), "v_m/s".into()],
            vec!["f_N".into()],
            vec![],
            vec!["acc_mps2".into()],
        )
        .expect("model");
        let dm = inverse::discretize(&cm, 1e-3, inverse::Hold::Zoh).expect("sampled");
        let y = DMatrix::from_fn(1, 50, |_, c| (0.06 * c as f64).sin());
        let p = inverse::Problem::new(
            dm,
            y,
            DMatrix::zeros(0, 50),
            inverse::Weights::from_noise_std(&[0.01], &[1e-8]).expect("weights"),
            inverse::InitialState::Given(nalgebra::DVector::zeros(2)),
        )
        .expect("problem");
        p.export_json().expect("export")
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn line_toml(text in mutated(track_data::line::builtin::BUILTIN[0].1)) {
        if let Ok(spec) = track_data::line::LineSpec::from_toml_str(&text, "fuzz.toml") {
            if let Ok(line) = spec.build("fuzz.toml") {
                prop_assert!(line.length_m().is_finite() && line.length_m() > 0.0);
            }
        }
    }

    #[test]
    fn channel_map(text in mutated(channel_map_text())) {
        let _ = twin::field::channel_map::ChannelMap::from_toml_str(&text, Path::new("dir/channels.toml"));
    }

    #[test]
    fn exported_problem(text in mutated(problem_json())) {
        if let Ok(p) = inverse::Problem::from_export_json(&text, "fuzz.json") {
            // What passes is solvable: finite forces or a clean error.
            if let Ok(sol) = inverse::solve(&p, &inverse::SolveOptions::new(inverse::Method::Dp)) {
                prop_assert!(sol.forces.iter().all(|f| f.is_finite()));
            }
        }
    }
}

/// The run folder of a short simulation, read once for the two run-folder targets.
fn run_folder_texts() -> &'static (String, String) {
    static TEXTS: std::sync::OnceLock<(String, String)> = std::sync::OnceLock::new();
    TEXTS.get_or_init(|| {
        let mut sc = sim::scenario::Scenario::default_scenario();
        sc.duration_s = 0.02;
        let out = sim::run::run_scenario(&sc, &mut |_, _| {}).expect("a short run");
        let dir = tempfile::tempdir().expect("temp dir");
        twin::run_folder::write_simulation(dir.path(), &sc, &out, &[]).expect("written");
        let manifest = std::fs::read_to_string(dir.path().join("manifest.json")).expect("manifest");
        let sensors = std::fs::read_to_string(dir.path().join("sensors.csv")).expect("sensors");
        // Ten rows are enough to mutate.
        let sensors: String = sensors.lines().take(11).map(|l| format!("{l}\n")).collect();
        (manifest, sensors)
    })
}

fn leak(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn run_folder_manifest(text in mutated(leak(&run_folder_texts().0))) {
        let (_d, p) = scratch("manifest.json", &text);
        if let Ok(m) = twin::run_folder::read_manifest(&p) {
            prop_assert!(m.scenario.time_step_s >= sim::limits::MIN_TIME_STEP_S);
        }
    }

    #[test]
    fn run_folder_sensors(text in mutated(leak(&run_folder_texts().1))) {
        let (_d, p) = scratch("sensors.csv", &text);
        let _ = twin::run_folder::read_table(&p, false);
    }
}
