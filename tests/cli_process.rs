//! How the `railtwin` process ends: a reader that closed standard output ends
//! it quietly with exit code 0; SIGINT/SIGTERM remove the unfinished
//! `.railtwin-*.tmp` files and leave the output folder as it was.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary with a standard output whose reader is already closed, so
/// its first write fails with EPIPE.
fn run_into_closed_pipe(args: &[&str]) -> std::process::Output {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_railtwin"))
        .args(args)
        .stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .output()
        .expect("the railtwin binary runs")
}

#[test]
fn a_closed_standard_output_ends_the_program_quietly_with_exit_code_0() {
    for args in [
        &["model", "modes"][..],
        &["vehicle", "list"],
        &["vehicle", "show", "crh380a"],
        &["contact", "conicity"],
    ] {
        let o = run_into_closed_pipe(args);
        let e = common::stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: stderr {e}");
        // Nothing about the pipe: the only stderr a command may print is its
        // own informational line (the contact values it used).
        let other: Vec<&str> = e.lines().filter(|l| !l.starts_with("contact: ")).collect();
        assert!(other.is_empty(), "{args:?} printed to stderr: {e}");
        assert!(
            !e.contains("Broken pipe") && !e.contains("panicked"),
            "{args:?}: {e}"
        );
    }
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(".railtwin-") && n.ends_with(".tmp"))
                .collect()
        })
        .unwrap_or_default()
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read the output folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Starts a long `simulate` into `dir`, waits until its temporary tables
/// exist, sends `signal` and returns the exit code.
fn interrupt_simulate(dir: &Path, signal: &str) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_railtwin"))
        .args([
            "simulate",
            "--out",
            dir.to_str().expect("utf-8 path"),
            "--duration-s",
            "60",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the railtwin binary starts");
    let start = Instant::now();
    while temporaries(dir).len() < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary tables appeared in {}",
            dir.display()
        );
        assert!(
            child.try_wait().expect("poll the child").is_none(),
            "simulate ended before it was interrupted"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    let o = child.wait_with_output().expect("the child ends");
    let e = common::stderr(&o);
    assert!(
        e.contains(&format!("SIG{signal}")),
        "stderr names the signal: {e}"
    );
    o.status.code()
}

#[test]
fn sigint_and_sigterm_remove_the_unfinished_files_and_leave_the_folder_as_it_was() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let tmp = tempfile::tempdir().expect("temp dir");
        let dir = tmp.path().join("run");
        std::fs::create_dir_all(&dir).expect("create the output folder");
        std::fs::write(dir.join("notes.txt"), "kept").expect("write a user file");
        let before = listing(&dir);
        let got = interrupt_simulate(&dir, signal);
        assert_eq!(got, Some(code), "exit code after SIG{signal}");
        assert_eq!(listing(&dir), before, "the folder after SIG{signal}");
        assert_eq!(
            std::fs::read_to_string(dir.join("notes.txt")).expect("the user file"),
            "kept"
        );
    }
}

/// A folder holding the results of another run is refused before any work;
/// the same run may be rewritten; `--force` replaces the other run's files.
#[test]
fn an_out_folder_of_another_run_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let sim = |seed: &str, force: bool| {
        let mut a = vec![
            "simulate",
            "--duration-s",
            "0.05",
            "--seed",
            seed,
            "--out",
            out.to_str().unwrap(),
        ];
        if force {
            a.push("--force");
        }
        common::railtwin(&a)
    };
    assert!(sim("1", false).status.success());
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    assert!(sim("1", false).status.success(), "the same run again");
    let o = sim("2", false);
    assert!(!o.status.success());
    let e = common::stderr(&o);
    assert!(
        e.contains("holds the results of another run") && e.contains("--force"),
        "{e}"
    );
    assert!(out.join("summary.json").exists(), "nothing was touched");
    let o = sim("2", true);
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(
        !out.join("summary.json").exists(),
        "--force removed the old run's files"
    );
}
