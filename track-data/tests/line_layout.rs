//! The layout of a line against closed forms: clothoid positions against the
//! Fresnel integrals, the cubic parabola against its plan equation, curvature and
//! cant along transitions against the design, and the validation messages.

use std::path::Path;

use track_data::line::spec::LineSpec;
use track_data::line::survey::parse_survey_csv;
use track_data::line::{Line, builtin};

fn line(toml: &str) -> Line {
    LineSpec::from_toml_str(toml, "test.toml")
        .unwrap()
        .build("test.toml")
        .unwrap()
}

fn line_err(toml: &str) -> String {
    match LineSpec::from_toml_str(toml, "test.toml").and_then(|s| s.build("test.toml")) {
        Ok(_) => panic!("accepted:\n{toml}"),
        Err(e) => e.to_string(),
    }
}

/// Fresnel integrals C(t) = ∫₀ᵗ cos(πu²/2) du, S(t) = ∫₀ᵗ sin(πu²/2) du by their
/// power series (Abramowitz & Stegun 1964, 7.3.11–7.3.12), for |t| < 2.
fn fresnel(t: f64) -> (f64, f64) {
    let (mut c, mut s) = (0.0, 0.0);
    let h = std::f64::consts::FRAC_PI_2;
    let mut fact = 1.0; // k!
    for k in 0..40 {
        if k > 0 {
            fact *= k as f64;
        }
        let term = h.powi(k) * t.powi(2 * k + 1) / (fact * (2 * k + 1) as f64);
        match k % 4 {
            0 => c += term,
            1 => s += term,
            2 => c -= term,
            _ => s -= term,
        }
    }
    (c, s)
}

const CLOTHOID: &str = r#"
[line]
[[line.element]]
kind = "straight"
length_m = 100
[[line.element]]
kind = "transition"
length_m = 200
radius_end_m = 300
cant_end_m = 0.120
[[line.element]]
kind = "curve"
length_m = 150
radius_m = 300
cant_m = 0.120
[[line.element]]
kind = "transition"
length_m = 200
[[line.element]]
kind = "straight"
length_m = 100
"#;

#[test]
fn clothoid_positions_are_the_fresnel_integrals() {
    let l = line(CLOTHOID);
    // Clothoid κ = u/(R L): x = A√π C(t), y = A√π S(t), t = u/(A√π), A² = R L.
    let a = (300.0f64 * 200.0).sqrt();
    let k = a * std::f64::consts::PI.sqrt();
    for u in [10.0, 50.0, 123.4, 200.0] {
        let (c, s) = fresnel(u / k);
        let [x, y] = l.plan(100.0 + u);
        assert!((x - (100.0 + k * c)).abs() < 1e-9, "x at u = {u}: {x}");
        assert!((y - k * s).abs() < 1e-9, "y at u = {u}: {y} vs {}", k * s);
    }
}

#[test]
fn clothoid_curvature_and_cant_follow_the_design() {
    let l = line(CLOTHOID);
    for u in [1.0, 37.0, 100.0, 199.0] {
        let s = 100.0 + u;
        let k = u / (300.0 * 200.0);
        assert!((l.curvature(s) - k).abs() <= 1e-6 * k, "κ({s})");
        let h = 0.120 * u / 200.0;
        assert!((l.cant(s) - h).abs() <= 1e-6 * h, "h({s})");
        let rate = 0.120 / 200.0;
        assert!((l.cant_rate(s) - rate).abs() <= 1e-6 * rate);
        assert!((l.curvature_rate(s) - 1.0 / 60_000.0).abs() <= 1e-6 / 60_000.0);
    }
    // The circle, the exit and the straight after it.
    assert!((l.curvature(375.0) - 1.0 / 300.0).abs() < 1e-15);
    assert!((l.cant(375.0) - 0.12).abs() < 1e-15);
    let u = 50.0;
    let k = (1.0 / 300.0) * (1.0 - u / 200.0);
    assert!((l.curvature(450.0 + u) - k).abs() <= 1e-6 * k);
    assert_eq!(l.curvature(700.0), 0.0);
    assert_eq!(l.cant(700.0), 0.0);
    // Heading: 2 · L/(2R) + L_c/R over the whole curve.
    let total = 200.0 / 300.0 + 150.0 / 300.0;
    assert!((l.heading(760.0) - total).abs() < 1e-12);
}

/// Central differences: dθ/ds = κ and d(x, y)/ds = (cos θ, sin θ) everywhere,
/// and the plan is continuous at every join.
fn check_differential_geometry(l: &Line) {
    let h = 1e-3;
    let mut s = 0.37;
    while s < l.length_m() - 1.0 {
        let dtheta = (l.heading(s + h) - l.heading(s - h)) / (2.0 * h);
        let k = l.curvature(s);
        assert!(
            (dtheta - k).abs() < 1e-9 * (k.abs() + 1e-4),
            "dθ/ds {dtheta} vs κ {k} at s = {s}"
        );
        let (p, q) = (l.plan(s + h), l.plan(s - h));
        let th = l.heading(s);
        assert!(
            ((p[0] - q[0]) / (2.0 * h) - th.cos()).abs() < 1e-8,
            "x′ at {s}"
        );
        assert!(
            ((p[1] - q[1]) / (2.0 * h) - th.sin()).abs() < 1e-8,
            "y′ at {s}"
        );
        s += 7.3;
    }
    for p in l.pieces() {
        let (a, b) = (l.plan(p.s0 - 1e-9), l.plan(p.s0 + 1e-9));
        assert!(
            (a[0] - b[0]).abs() < 1e-7 && (a[1] - b[1]).abs() < 1e-7,
            "{}",
            p.label
        );
    }
}

const CUBIC: &str = r#"
[line]
[[line.element]]
kind = "straight"
length_m = 50
[[line.element]]
kind = "transition"
shape = "cubic-parabola"
length_m = 300
radius_end_m = -1500
cant_end_m = 0.150
[[line.element]]
kind = "curve"
length_m = 200
radius_m = -1500
cant_m = 0.150
[[line.element]]
kind = "transition"
shape = "cubic-parabola"
length_m = 300
[[line.element]]
kind = "straight"
length_m = 50
"#;

#[test]
fn cubic_parabola_is_its_plan_equation_with_the_design_curvature() {
    let l = line(CUBIC);
    let p = &l.pieces()[1];
    let (r, x_end) = (1500.0f64, 300.0f64);
    // Its arc length by chords (independent of the quadrature in the evaluator).
    let n = 200_000;
    let chord: f64 = (0..n)
        .map(|i| {
            let (a, b) = (
                i as f64 * x_end / n as f64,
                (i + 1) as f64 * x_end / n as f64,
            );
            let f = |x: f64| -x * x * x / (6.0 * r * x_end);
            ((b - a).powi(2) + (f(b) - f(a)).powi(2)).sqrt()
        })
        .sum();
    assert!(
        (p.segment.length - chord).abs() < 1e-6,
        "{} vs {chord}",
        p.segment.length
    );
    for u in [5.0, 60.0, 150.0, 250.0, p.segment.length - 1e-6] {
        let [x, y] = l.plan(50.0 + u);
        let x = x - 50.0;
        // Right-hand curve: y = −x³/(6RX).
        let y_design = -x.powi(3) / (6.0 * r * x_end);
        assert!(
            (y - y_design).abs() < 1e-9,
            "y at u = {u}: {y} vs {y_design}"
        );
        let q = (x * x / (2.0 * r * x_end)).powi(2);
        let k_design = -(x / (r * x_end)) / (1.0 + q).powf(1.5);
        let k = l.curvature(50.0 + u);
        assert!(
            (k - k_design).abs() <= 1e-6 * k_design.abs(),
            "κ at u = {u}"
        );
        let h = -0.150 * u / p.segment.length;
        assert!((l.cant(50.0 + u) - h).abs() <= 1e-6 * h.abs());
    }
    // The curve is the circle of the design, reached with the cubic parabola's
    // own small curvature step (1 + (X/2R)²)^{-3/2}.
    assert_eq!(l.curvature(p.s0 + p.segment.length + 1.0), -1.0 / 1500.0);
    check_differential_geometry(&l);
    // The exit mirrors the entry: the same curvature at the same distance from
    // the straight.
    let exit = &l.pieces()[3];
    let end = exit.s0 + exit.segment.length;
    for w in [10.0, 100.0, 290.0] {
        let (a, b) = (l.curvature(p.s0 + w), l.curvature(end - w));
        assert!((a - b).abs() < 1e-12 * a.abs(), "{a} vs {b}");
    }
}

#[test]
fn clothoid_line_has_consistent_differential_geometry() {
    check_differential_geometry(&line(CLOTHOID));
}

#[test]
fn a_300_m_transition_to_107_mm_at_70_mps_ramps_the_cant_at_25_mm_per_s() {
    // docs/track.md §4, "What a curving test asserts", item 4.
    let l = line(
        r#"[line]
[[line.element]]
kind = "transition"
length_m = 300
radius_end_m = 7000
cant_end_m = 0.107
"#,
    );
    let rate = l.cant_rate(150.0) * 70.0;
    assert!((rate - 0.107 * 70.0 / 300.0).abs() < 1e-15);
    assert!((rate * 1e3 - 25.0).abs() < 0.1, "{} mm/s", rate * 1e3);
}

#[test]
fn vertical_curves_are_parabolas_in_s() {
    let l = line(
        r#"[line]
[[line.element]]
kind = "straight"
length_m = 3000
[[line.vertical]]
kind = "grade"
length_m = 1000
grade = 0.002
[[line.vertical]]
kind = "vertical-curve"
length_m = 500
grade_end = -0.003
"#,
    );
    assert!((l.elevation(1000.0) - 2.0).abs() < 1e-12);
    let u = 200.0;
    let z = 2.0 + 0.002 * u + (-0.005) * u * u / 1000.0;
    assert!((l.elevation(1000.0 + u) - z).abs() < 1e-12);
    assert!((l.grade(1000.0 + u) - (0.002 - 0.005 * u / 500.0)).abs() < 1e-15);
    assert!((l.grade_rate(1100.0) + 0.005 / 500.0).abs() < 1e-18);
    assert!((l.grade(2000.0) + 0.003).abs() < 1e-15);
}

#[test]
fn bad_elements_are_named() {
    let base = "[line]\n[[line.element]]\nkind = \"straight\"\nlength_m = 100\n";
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"transition\"\nlength_m = 100\nradius_end_m = 0\n"
    ));
    assert!(
        e.contains("line.element #2 (transition).radius_end_m") && e.contains("got 0"),
        "{e}"
    );
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"straight\"\nlength_m = -5\n"
    ));
    assert!(
        e.contains("line.element #2 (straight).length_m") && e.contains("-5"),
        "{e}"
    );
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"curve\"\nlength_m = 100\nradius_m = 7000\n"
    ));
    assert!(
        e.contains("line.element #2 (curve)")
            && e.contains("jump")
            && e.contains("line.element #1"),
        "{e}"
    );
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"transition\"\nlength_m = 300\nradius_end_m = 7000\ncant_end_m = 0.2\n"
    ));
    assert!(
        e.contains("line.element #2 (transition).cant_end_m") && e.contains("0.175"),
        "{e}"
    );
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"transition\"\nlength_m = 300\nradius_end_m = 7000\ncant_end_m = 0.1\n\
         [[line.element]]\nkind = \"curve\"\nlength_m = 100\nradius_m = 7000\ncant_m = 0.12\n"
    ));
    assert!(
        e.contains("line.element #3 (curve)") && e.contains("cant may not jump"),
        "{e}"
    );
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"spiral\"\nlength_m = 5\n"
    ));
    assert!(e.contains("line.element #2") && e.contains("spiral"), "{e}");
    let e = line_err(&format!(
        "{base}[[line.element]]\nkind = \"straight\"\nlength_m = 5\nradius_m = 7000\n"
    ));
    assert!(e.contains("line.element #2 (straight).radius_m"), "{e}");
    let e = line_err("[line]\n[[line.element]]\nkind = \"straight\"\nlength_m = 5\nradius = 1\n");
    assert!(e.contains("test.toml") && e.contains("radius"), "{e}");
}

#[test]
fn survey_files_are_linear_between_rows_and_errors_name_the_line() {
    let path = Path::new("survey.csv");
    let text = "# surveyed\ns_m,curvature_1pm,cant_m,grade\n100,0,0,0\n200,1e-4,0.05,0.001\n400,1e-4,0.05,0.001\n";
    let l = parse_survey_csv(text, path, 1.5, 0.175).unwrap();
    assert_eq!(l.length_m(), 300.0);
    assert!((l.curvature(50.0) - 0.5e-4).abs() < 1e-18);
    assert!((l.cant(50.0) - 0.025).abs() < 1e-15);
    assert!((l.grade(150.0) - 0.001).abs() < 1e-15);
    let bad = |t: &str| {
        parse_survey_csv(t, path, 1.5, 0.175)
            .unwrap_err()
            .to_string()
    };
    let e = bad("s_m,curvature_1pm,cant_m\n0,0,0\n10,0,0.3\n");
    assert!(e.contains("survey.csv:3") && e.contains("cant_m"), "{e}");
    let e = bad("s_m,curvature_1pm,cant_m\n0,0,0\n0,0,0\n");
    assert!(e.contains("survey.csv:3") && e.contains("increase"), "{e}");
    let e = bad("s_m,kappa,cant_m\n0,0,0\n");
    assert!(
        e.contains("survey.csv:1") && e.contains("curvature_1pm"),
        "{e}"
    );
    let e = bad("s_m,curvature_1pm,cant_m\n0,0,0\n");
    assert!(e.contains("two rows"), "{e}");
}

#[test]
fn the_builtin_line_is_about_20_km_of_chinese_hsr_geometry() {
    let l = builtin::load("beijing-tianjin-like").unwrap();
    assert!((l.length_m() - 20_000.0).abs() < 5.0, "{}", l.length_m());
    let mut k_max = 0.0f64;
    let mut s = 0.0;
    while s < l.length_m() {
        k_max = k_max.max(l.curvature(s).abs());
        assert!(l.cant(s).abs() <= 0.175 + 1e-12);
        assert!(l.cant_rate(s).abs() * 70.0 <= 0.025, "cant rate at {s}");
        s += 10.0;
    }
    assert!((k_max - 1.0 / 7000.0).abs() < 1e-12);
    check_differential_geometry(&l);
    assert!(
        builtin::load("no-such-line")
            .unwrap_err()
            .to_string()
            .contains("beijing-tianjin-like")
    );
}
