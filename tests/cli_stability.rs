//! `railtwin critical-speed --method linear` and `railtwin demo stability` end
//! to end: the root-locus CSV has the documented columns, its grid brackets
//! the printed critical speed (largest real part < 0 just below it, > 0 just
//! above), the SVG is written; a range without a crossing fails with a message
//! that says so, while the default range of a vehicle stable over all of it is
//! an answer ("above 600 km/h", with its root locus as evidence); bad options
//! are refused.

mod common;
use common::{railtwin, stderr};

/// Rows of root_locus.csv: (speed, re).
fn read_locus(path: &std::path::Path) -> (String, Vec<(f64, f64, String)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            assert_eq!(c.len(), 7, "{l}");
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                c[6].to_string(),
            )
        })
        .collect();
    (header, rows)
}

#[test]
fn linear_critical_speed_is_bracketed_by_its_root_locus() {
    let dir = tempfile::tempdir().unwrap();
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--from-kmh",
        "100",
        "--to-kmh",
        "400",
        "--step-kmh",
        "20",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    eprintln!("{out}");
    let kmh = parse_linear_kmh(&out);
    assert!(
        out.contains("onset frequency") && out.contains("dominant DOFs"),
        "{out}"
    );
    let (header, rows) = read_locus(&dir.path().join("root_locus.csv"));
    assert_eq!(
        header,
        "speed_mps,mode,re_per_s,im_rad_per_s,f_hz,zeta,dominant_dof"
    );
    // 16 grid speeds (100, 120, …, 400 km/h), the same number of modes at each.
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.0).collect();
    speeds.dedup();
    assert_eq!(speeds.len(), 16);
    let max_re = |v: f64| {
        rows.iter()
            .filter(|r| r.0 == v)
            .map(|r| r.1)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let v = kmh / 3.6;
    let below = speeds
        .iter()
        .copied()
        .filter(|&s| s < v)
        .fold(0.0, f64::max);
    let above = speeds
        .iter()
        .copied()
        .filter(|&s| s > v)
        .fold(f64::INFINITY, f64::min);
    assert!(above - below <= 20.0 / 3.6 + 1e-9, "{below} {above}");
    assert!(max_re(below) < 0.0, "stable below: {}", max_re(below));
    assert!(max_re(above) > 0.0, "unstable above: {}", max_re(above));
    assert!(rows.iter().all(|r| !r.2.is_empty()));
    let svg = std::fs::read_to_string(dir.path().join("root_locus.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("linear critical speed"));
}

#[test]
fn range_without_a_crossing_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--from-kmh",
        "50",
        "--to-kmh",
        "150",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("does not bracket a crossing"), "{e}");
    assert!(e.contains("least-damped mode at 50.00 km/h"), "{e}");
    // The root locus of the range is still written, for inspection.
    assert!(dir.path().join("root_locus.csv").exists());
}

#[test]
fn default_arguments_give_an_answer_for_the_default_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    // Bare command: the default scenario's vehicle (crh380a) by the ramp-down.
    let o = railtwin(&["critical-speed"]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("vehicle crh380a: no nonlinear critical speed up to 600.0 km/h"),
        "{out}"
    );
    // The linear method on the default range: stable throughout, and the
    // written root locus shows it (every real part < 0).
    let o = railtwin(&["critical-speed", "--method", "linear", "--out", d]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("no linear critical speed up to 600.0 km/h"),
        "{out}"
    );
    let (_, rows) = read_locus(&dir.path().join("root_locus.csv"));
    assert!(rows.len() > 40);
    assert!(rows.iter().all(|r| r.1 < 0.0));
    let speeds: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let top = speeds.iter().cloned().fold(f64::MIN, f64::max);
    assert!((top - 600.0 / 3.6).abs() < 1e-9, "{top}");
    // The same range given explicitly must bracket a crossing: an error.
    let o = railtwin(&[
        "critical-speed",
        "--method",
        "linear",
        "--from-kmh",
        "600",
        "--to-kmh",
        "100",
        "--out",
        d,
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("does not bracket a crossing"));
    // The Manchester coach has its critical speed inside the default range.
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "manchester-coach",
        "--method",
        "linear",
        "--out",
        d,
    ]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("linear critical speed 29"), "{out}");
}

#[test]
fn bad_options_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = railtwin(&["critical-speed", "--vehicle", "bogie", "--method", "eigen"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("eigen"), "{}", stderr(&o));
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--step-kmh",
        "0",
        "--out",
        d,
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--step-kmh"), "{}", stderr(&o));
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--amplitude-mm=-1",
        "--out",
        d,
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--amplitude-mm"), "{}", stderr(&o));
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "tram",
        "--method",
        "linear",
        "--out",
        d,
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("tram"), "{}", stderr(&o));
    assert!(!dir.path().join("root_locus.csv").exists());
}

#[test]
fn demo_stability_writes_its_charts_and_explains() {
    let dir = tempfile::tempdir().unwrap();
    let o = railtwin(&["demo", "stability", "--out", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    eprintln!("{out}");
    for f in [
        "stability_wheelset.svg",
        "stability_crh380a.svg",
        "stability_crh380a_no_yaw_dampers.svg",
    ] {
        let svg = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(svg.starts_with("<svg"), "{f}");
    }
    assert!(out.contains("Kinematic oscillation") && out.contains("Yaw dampers"));
    assert!(out.contains("wheelset on lateral and yaw springs: linear critical speed"));
}

/// The critical speed printed by a `critical-speed --method linear` run in `dir`.
fn linear_kmh(extra: &[&str], dir: &std::path::Path) -> f64 {
    let mut args = vec![
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--from-kmh",
        "200",
        "--to-kmh",
        "400",
        "--step-kmh",
        "10",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = railtwin(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    parse_linear_kmh(&String::from_utf8_lossy(&o.stdout))
}

/// The number after "linear critical speed " in the command's output, km/h.
fn parse_linear_kmh(out: &str) -> f64 {
    out.split("linear critical speed ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no critical speed in {out}"))
}

/// `--contact chain` linearises the simulator's own contact chain: its
/// critical speed is bracketed by its own root locus and differs from the
/// rigid-contact one (the elastic patches' creep coefficients and conicity
/// are not the rigid point's; sim/tests/stability_contact_chain.rs), and a
/// bad value is refused.
#[test]
fn contact_chain_option_gives_its_own_bracketed_critical_speed() {
    let (dr, dc) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let rigid = linear_kmh(&[], dr.path());
    let chain = linear_kmh(&["--contact", "chain"], dc.path());
    eprintln!("bogie: rigid {rigid} km/h, chain {chain} km/h");
    assert!((chain / rigid - 1.0).abs() > 0.02, "{rigid} vs {chain}");
    let (_, rows) = read_locus(&dc.path().join("root_locus.csv"));
    let v = chain / 3.6;
    let max_re = |pred: &dyn Fn(f64) -> bool| {
        rows.iter()
            .filter(|r| pred(r.0))
            .map(|r| r.1)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let below = rows
        .iter()
        .map(|r| r.0)
        .filter(|&s| s < v)
        .fold(0.0, f64::max);
    let above = rows
        .iter()
        .map(|r| r.0)
        .filter(|&s| s > v)
        .fold(f64::INFINITY, f64::min);
    assert!(above - below <= 10.0 / 3.6 + 1e-9, "{below} {above}");
    assert!(max_re(&|s| s == below) < 0.0);
    assert!(max_re(&|s| s == above) > 0.0);
    let o = railtwin(&[
        "critical-speed",
        "--vehicle",
        "bogie",
        "--method",
        "linear",
        "--contact",
        "elastic",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--contact"), "{}", stderr(&o));
}
