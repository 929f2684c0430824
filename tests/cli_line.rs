//! Command-line contract of `railtwin line show`: the layout table on stdout,
//! `line.svg` and `line.csv` in `--out`, and a clear error for a bad line.

mod common;
use common::{railtwin, stderr};

#[test]
fn line_show_prints_the_elements_and_writes_the_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = railtwin(&[
        "line",
        "show",
        "beijing-tianjin-like",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("cubic-parabola") && text.contains("7000"),
        "{text}"
    );
    // 13 elements, one row each.
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("13 ")),
        "{text}"
    );
    let svg = std::fs::read_to_string(out.join("line.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("curvature") && svg.contains("cant"));
    let csv = std::fs::read_to_string(out.join("line.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "s_m,x_m,y_m,curvature_1pm,cant_m,grade,elevation_m"
    );
    // The largest |curvature| is the 7000 m curve's.
    let k_max = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap().abs())
        .fold(0.0, f64::max);
    assert!((k_max - 1.0 / 7000.0).abs() < 1e-12, "{k_max}");
}

#[test]
fn line_show_names_the_bad_element() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(
        &file,
        "[line]\n[[line.element]]\nkind = \"straight\"\nlength_m = 10\n[[line.element]]\nkind = \"curve\"\nlength_m = 10\nradius_m = 0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = railtwin(&[
        "line",
        "show",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("line.element #2 (curve).radius_m"), "{e}");
    assert!(!out.join("line.svg").exists());
}
