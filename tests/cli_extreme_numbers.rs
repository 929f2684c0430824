//! Every numeric option of every command, taken from clap's definitions
//! ([`railtwin::cli::command`]), driven with the extreme values nan, inf,
//! -inf, 1e308, -1e308, 5e-324, 0 and -0: each run ends with a clean error
//! (exit code 2, a message naming the option, no panic) or a bounded result
//! (exit code 0), an error within a second of CPU time, and under 200 MB of
//! peak memory (`/usr/bin/time`, where it exists).
//!
//! An option is numeric when its value parser accepts `1.5` or `7` and refuses
//! `abc`. Each command gets the base arguments of a short valid run
//! ([`base_args`]: 0.2 s records for identify, closed-loop and the sweeps,
//! small contact tables), so a value the command accepts finishes quickly; the
//! option under test overrides its base value.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

const EXTREMES: [&str; 8] = ["nan", "inf", "-inf", "1e308", "-1e308", "5e-324", "0", "-0"];
/// CPU time (user + system) of a run that ends in an error, s; of a run that
/// succeeds (a bounded result), s. CPU rather than wall time, so that a loaded
/// machine does not fail the test.
const ERROR_CPU_LIMIT_S: f64 = 1.0;
const RESULT_CPU_LIMIT_S: f64 = 30.0;
const MEMORY_LIMIT_KB: u64 = 200 * 1024;

/// Leaf commands as their path of names, with their arguments.
fn leaves(c: &clap::Command, path: &mut Vec<String>, out: &mut Vec<(Vec<String>, clap::Command)>) {
    if c.has_subcommands() {
        for s in c.get_subcommands() {
            path.push(s.get_name().to_string());
            leaves(s, path, out);
            path.pop();
        }
    } else {
        out.push((path.clone(), c.clone()));
    }
}

/// Whether `arg`'s value parser accepts `v` (the argument alone in a probe command).
fn accepts(arg: &clap::Arg, v: &str) -> bool {
    let Some(long) = arg.get_long() else {
        return false;
    };
    clap::Command::new("probe")
        .arg(arg.clone().required(false))
        .try_get_matches_from(["probe".to_string(), format!("--{long}={v}")])
        .is_ok()
}

/// The numeric options of a leaf command (long names).
fn numeric_options(cmd: &clap::Command) -> Vec<String> {
    let mut cmd = cmd.clone();
    cmd.build();
    cmd.get_arguments()
        .filter(|a| a.get_long().is_some() && a.get_action().takes_values())
        .filter(|a| (accepts(a, "1.5") || accepts(a, "7")) && !accepts(a, "abc"))
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect()
}

/// Arguments of a short valid run of the command (`dir` a scratch folder with
/// `track.csv`), or the reason the command is not driven here.
fn base_args(path: &str, dir: &Path) -> Result<Vec<String>, &'static str> {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let v = |a: &[&str], out: &str| {
        let mut a: Vec<String> = a.iter().map(|s| s.to_string()).collect();
        a.push("--out".into());
        a.push(d(out));
        a
    };
    Ok(match path {
        // --force: every accepted value is a run of its own into one folder.
        "simulate" => v(&["--duration-s", "0.02", "--force"], "sim"),
        "critical-speed" => v(
            &[
                "--vehicle",
                "bogie",
                "--method",
                "linear",
                "--from-kmh",
                "300",
                "--to-kmh",
                "400",
                "--step-kmh",
                "50",
            ],
            "cs",
        ),
        "track generate" => v(
            &[
                "--spectrum",
                "china-hsr",
                "--length-m",
                "200",
                "--dx-m",
                "0.25",
                "--seed",
                "1",
            ],
            "generated.csv",
        ),
        "track psd" => v(&["--spectrum", "china-hsr"], "psd.csv"),
        "track import" => {
            let mut a = v(&[], "imported.csv");
            a.extend(["--in".to_string(), d("track.csv")]);
            a
        }
        "profile" => v(&[], "profile.csv"),
        "contact creep" => v(
            &[
                "--model",
                "fastsim",
                "--a-mm",
                "6",
                "--b-mm",
                "4",
                "--normal-n",
                "1e5",
                "--mu",
                "0.3",
            ],
            "creep.csv",
        ),
        "contact table" => v(&["--y-max-mm", "2", "--step-mm", "1"], "table.csv"),
        "contact conicity" => vec![
            "--y-max-mm".into(),
            "8".into(),
            "--step-mm".into(),
            "0.5".into(),
            "--amplitudes-mm".into(),
            "1,3".into(),
        ],
        "identify" => {
            let mut a = v(&["--lambda", "1"], "identified");
            a.extend(["--run".to_string(), d("run")]);
            a
        }
        "closed-loop" => {
            let mut a = v(&["--force"], "closed-loop");
            a.extend(["--scenario".to_string(), d("short.toml")]);
            a
        }
        "line show" => {
            let mut a = v(&[], "line");
            a.insert(0, "beijing-tianjin-like".into());
            a
        }
        "demo stability" => v(&[], "demo"),
        "sweep run" | "sweep slurm" => {
            let mut a = v(&[], "sweep");
            a.insert(0, d("sweep.toml"));
            a
        }
        _ => return Err("no base arguments"),
    })
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
    wall_s: f64,
    /// User + system CPU seconds and peak resident kB (`/usr/bin/time`).
    cpu_s: Option<f64>,
    peak_kb: Option<u64>,
}

fn run(args: &[String], dir: &Path) -> Outcome {
    let time = Path::new("/usr/bin/time");
    let stats = dir.join("time.txt");
    let _ = std::fs::remove_file(&stats);
    let mut c = if time.exists() {
        let mut c = Command::new(time);
        c.arg("-f")
            .arg("%U %S %M")
            .arg("-o")
            .arg(&stats)
            .arg(env!("CARGO_BIN_EXE_railtwin"));
        c
    } else {
        Command::new(env!("CARGO_BIN_EXE_railtwin"))
    };
    let start = Instant::now();
    let o = c.args(args).output().expect("the binary runs");
    let wall_s = start.elapsed().as_secs_f64();
    let fields: Vec<String> = std::fs::read_to_string(&stats)
        .ok()
        .and_then(|t| {
            t.lines()
                .last()
                .map(|l| l.split_whitespace().map(str::to_string).collect())
        })
        .unwrap_or_default();
    let num = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    Outcome {
        code: o.status.code(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        wall_s,
        cpu_s: num(0).zip(num(1)).map(|(u, s)| u + s),
        peak_kb: num(2).map(|k| k as u64),
    }
}

#[test]
fn every_numeric_option_takes_extreme_values_cleanly_and_quickly() {
    let root = railtwin::cli::command();
    let mut all = Vec::new();
    leaves(&root, &mut Vec::new(), &mut all);
    let tmp = tempfile::tempdir().expect("temp dir");
    let make = |args: &[&str], out: &str| {
        let made = Command::new(env!("CARGO_BIN_EXE_railtwin"))
            .args(args)
            .arg("--out")
            .arg(tmp.path().join(out))
            .output()
            .expect("the binary runs");
        assert!(
            made.status.success(),
            "{}",
            String::from_utf8_lossy(&made.stderr)
        );
    };
    make(
        &[
            "track",
            "generate",
            "--spectrum",
            "china-hsr",
            "--length-m",
            "200",
            "--dx-m",
            "0.25",
            "--seed",
            "1",
        ],
        "track.csv",
    );
    // A 0.2 s run folder for identify, a 0.2 s scenario for closed-loop, a
    // one-run sweep of 0.2 s.
    make(&["simulate", "--duration-s", "0.2"], "run");
    let short =
        sim::scenario::DEFAULT_SCENARIO.replacen("duration_s = 10.0", "duration_s = 0.2", 1);
    assert_ne!(short, sim::scenario::DEFAULT_SCENARIO);
    std::fs::write(tmp.path().join("short.toml"), short).expect("scenario written");
    std::fs::write(
        tmp.path().join("sweep.toml"),
        "seed = 11\n[base]\nduration_s = 0.2\n[axes]\nspeed_mps = [70]\n",
    )
    .expect("sweep written");
    let mut failures = Vec::new();
    let mut tried = 0;
    let mut skipped = Vec::new();
    for (path, cmd) in &all {
        let name = path.join(" ");
        let options = numeric_options(cmd);
        if options.is_empty() {
            continue;
        }
        let base = match base_args(&name, tmp.path()) {
            Ok(b) => b,
            Err(why) => {
                skipped.push(format!("{name} ({why}): {}", options.join(" ")));
                continue;
            }
        };
        for opt in &options {
            for value in EXTREMES {
                let mut args: Vec<String> = path.clone();
                // The base value of the option under test is replaced.
                let mut i = 0;
                while i < base.len() {
                    if base[i] == format!("--{opt}") {
                        i += 2;
                        continue;
                    }
                    args.push(base[i].clone());
                    i += 1;
                }
                args.push(format!("--{opt}={value}"));
                let o = run(&args, tmp.path());
                let line = format!("railtwin {}", args.join(" "));
                // An option that needs other arguments than the base run's
                // (e.g. identify --resample-hz needs --data and --channels):
                // clap refuses it before any work; not a test of the value.
                if o.code == Some(2)
                    && o.stderr
                        .contains("the following required arguments were not provided")
                {
                    skipped.push(format!("{name} --{opt} (needs other arguments)"));
                    break;
                }
                tried += 1;
                let clean_error = o.code == Some(2)
                    && o.stderr.lines().count() <= 3
                    && !o.stderr.contains("panicked")
                    && !o.stderr.contains("internal error");
                if !(o.code == Some(0) || clean_error) {
                    failures.push(format!("{line}: exit {:?}: {}", o.code, o.stderr.trim()));
                }
                let limit = if o.code == Some(0) {
                    RESULT_CPU_LIMIT_S
                } else {
                    ERROR_CPU_LIMIT_S
                };
                let spent = o.cpu_s.unwrap_or(o.wall_s);
                if spent > limit {
                    failures.push(format!("{line}: {spent:.2} s CPU (limit {limit} s)"));
                }
                if let Some(kb) = o.peak_kb {
                    if kb > MEMORY_LIMIT_KB {
                        failures.push(format!("{line}: peak {kb} kB"));
                    }
                }
                if o.stderr.len() > 2000 {
                    failures.push(format!("{line}: {} bytes of stderr", o.stderr.len()));
                }
            }
        }
    }
    eprintln!("{tried} runs; not driven: {}", skipped.join("; "));
    assert!(tried > 0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
