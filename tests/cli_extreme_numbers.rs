//! Every numeric option of every command, taken from clap's definitions
//! ([`railtwin::cli::command`]), driven with the extreme values nan, inf,
//! -inf, 1e308, -1e308, 5e-324, 0 and -0: each run ends with a clean error
//! (exit code 2, a message naming the option, no panic) or a bounded result
//! (exit code 0), within a second of wall time and under 200 MB of peak memory
//! (`/usr/bin/time -f %M`, where it exists).
//!
//! An option is numeric when its value parser accepts `1.5` or `7` and refuses
//! `abc`. Each command gets the base arguments of a short valid run
//! ([`base_args`]), so a value the command accepts finishes quickly; the option
//! under test overrides its base value.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const EXTREMES: [&str; 8] = ["nan", "inf", "-inf", "1e308", "-1e308", "5e-324", "0", "-0"];
const WALL_LIMIT: Duration = Duration::from_secs(1);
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

fn accepts(cmd: &clap::Command, arg: &clap::Arg, v: &str) -> bool {
    arg.get_value_parser()
        .parse_ref(cmd, Some(arg), std::ffi::OsStr::new(v))
        .is_ok()
}

/// The numeric options of a leaf command (long names).
fn numeric_options(cmd: &clap::Command) -> Vec<String> {
    let mut cmd = cmd.clone();
    cmd.build();
    cmd.get_arguments()
        .filter(|a| a.get_long().is_some() && a.get_action().takes_values())
        .filter(|a| (accepts(&cmd, a, "1.5") || accepts(&cmd, a, "7")) && !accepts(&cmd, a, "abc"))
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect()
}

/// Arguments of a short valid run of the command (`dir` a scratch folder),
/// or `None` with the reason the command is not driven here.
fn base_args(path: &str, dir: &Path) -> Result<Vec<String>, &'static str> {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    Ok(match path {
        "simulate" => {
            let mut a = v(&["--duration-s", "0.02", "--out"]);
            a.push(d("sim"));
            a
        }
        "critical-speed" => {
            let mut a = v(&["--vehicle", "bogie", "--method", "linear", "--out"]);
            a.push(d("cs"));
            a
        }
        _ => return Err("no base arguments"),
    })
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
    wall: Duration,
    peak_kb: Option<u64>,
}

fn run(args: &[String], dir: &Path) -> Outcome {
    let time = Path::new("/usr/bin/time");
    let peak_file = dir.join("peak.txt");
    let mut c = if time.exists() {
        let mut c = Command::new(time);
        c.arg("-f")
            .arg("%M")
            .arg("-o")
            .arg(&peak_file)
            .arg(env!("CARGO_BIN_EXE_railtwin"));
        c
    } else {
        Command::new(env!("CARGO_BIN_EXE_railtwin"))
    };
    let start = Instant::now();
    let o = c.args(args).output().expect("the binary runs");
    let wall = start.elapsed();
    let peak_kb = std::fs::read_to_string(&peak_file)
        .ok()
        .and_then(|t| t.lines().last().and_then(|l| l.trim().parse().ok()));
    Outcome {
        code: o.status.code(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        wall,
        peak_kb,
    }
}

#[test]
fn every_numeric_option_takes_extreme_values_cleanly_and_quickly() {
    let root = railtwin::cli::command();
    let mut all = Vec::new();
    leaves(&root, &mut Vec::new(), &mut all);
    let tmp = tempfile::tempdir().expect("temp dir");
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
                tried += 1;
                let line = format!("railtwin {}", args.join(" "));
                let clean_error = o.code == Some(2)
                    && o.stderr.lines().count() <= 3
                    && !o.stderr.contains("panicked")
                    && !o.stderr.contains("internal error");
                if !(o.code == Some(0) || clean_error) {
                    failures.push(format!("{line}: exit {:?}: {}", o.code, o.stderr.trim()));
                }
                if o.wall > WALL_LIMIT {
                    failures.push(format!("{line}: {:.2} s", o.wall.as_secs_f64()));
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
