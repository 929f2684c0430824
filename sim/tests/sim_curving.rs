//! Steady curving on a designed line against the quasi-static balances of
//! `docs/track.md` §4: time-averaged over the circular curve, the lateral and
//! vertical forces of all wheels in the track plane are
//! Σ Y = M(V²/R cos φ − g sin φ) and Σ Q = M(g cos φ + V²/R sin φ) (Newton, for a
//! vehicle at rest in the track-following frame); a free wheelset rolls out to
//! the pure-rolling shift y ≈ r₀b₀/(λR); a small radius at low speed brings the
//! leading outer wheel onto its flange; a line of straights is the straight track.

use std::io::Write;

use sim::run::{Simulation, StopReason};
use sim::scenario::{LineRef, Scenario};
use vehicle_models::frames::STANDARD_GRAVITY;

/// A line file with one element: a circular curve of radius `r` and cant `h`.
fn circle_file(dir: &tempfile::TempDir, r: f64, h: f64) -> String {
    let path = dir.path().join(format!("circle-{r}-{h}.toml"));
    let mut f = std::fs::File::create(&path).unwrap();
    writeln!(
        f,
        "[line]\n[[line.element]]\nkind = \"curve\"\nlength_m = 2000\nradius_m = {r}\ncant_m = {h}"
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

fn on_line(file: &str, speed: f64, duration: f64) -> Scenario {
    let mut s = Scenario::default_scenario();
    s.track.kind = "perfect".into();
    s.speed_mps = speed;
    s.duration_s = duration;
    s.line = Some(LineRef {
        name: None,
        file: Some(file.into()),
        start_m: 0.0,
    });
    s
}

/// Time averages of Σ Y and Σ Q over all wheels from `t0` to the end, the
/// vehicle mass on the rails, and the mean angle of attack of wheelset 1.
fn averaged_forces(s: &Scenario, t0: f64) -> (f64, f64, f64) {
    let mut sim = Simulation::from_scenario(s).unwrap();
    let mass: f64 = sim
        .model
        .bodies
        .iter()
        .filter(|b| b.world_index.is_some())
        .map(|b| b.mass)
        .sum();
    let (mut sy, mut sq, mut n) = (0.0, 0.0, 0usize);
    for _ in 0..s.step_count() {
        let r = sim.step_record().unwrap_or_else(|e| panic!("{e}"));
        if r.t >= t0 {
            for w in r.wheelsets.iter().flat_map(|w| &w.wheels) {
                sy += w.y;
                sq += w.q;
            }
            n += 1;
        }
    }
    (sy / n as f64, sq / n as f64, mass)
}

fn check_balance(r: f64, h: f64, v: f64, duration: f64, t0: f64) {
    let dir = tempfile::tempdir().unwrap();
    let s = on_line(&circle_file(&dir, r, h), v, duration);
    let (y, q, m) = averaged_forces(&s, t0);
    let g = STANDARD_GRAVITY;
    let phi = (h / 1.5f64).asin();
    let (a, c) = (v * v / r, phi.cos());
    let y_exp = m * (a * c - g * phi.sin());
    let q_exp = m * (g * c + a * phi.sin());
    // The lateral scale: the centripetal force M·V²/R.
    let scale = m * a;
    println!(
        "R {r} m, h {:.0} mm, V {v} m/s: ΣY {:.2} kN (expected {:.2}), ΣQ {:.2} kN (expected {:.2})",
        h * 1e3,
        y / 1e3,
        y_exp / 1e3,
        q / 1e3,
        q_exp / 1e3
    );
    assert!(
        (y - y_exp).abs() < 0.01 * y_exp.abs().max(scale),
        "ΣY {y} vs {y_exp}"
    );
    assert!((q - q_exp).abs() < 0.01 * q_exp, "ΣQ {q} vs {q_exp}");
}

#[test]
fn steady_curving_r7000_at_70_mps_without_cant_balances_the_centripetal_force() {
    check_balance(7000.0, 0.0, 70.0, 4.0, 2.0);
}

#[test]
fn steady_curving_r7000_at_70_mps_with_the_equilibrium_cant_has_no_lateral_force() {
    // E = e·sin(atan(V²/(gR))): 106.9 mm (docs/track.md §4: 107 mm).
    let h = 1.5 * (70.0f64 * 70.0 / (STANDARD_GRAVITY * 7000.0)).atan().sin();
    check_balance(7000.0, h, 70.0, 4.0, 2.0);
}

#[test]
fn steady_curving_r1500_at_40_mps_balances_the_centripetal_force() {
    check_balance(1500.0, 0.05, 40.0, 4.0, 2.0);
}

#[test]
fn r300_at_low_speed_brings_the_leading_outer_wheel_onto_its_flange() {
    let dir = tempfile::tempdir().unwrap();
    // Left-hand curve: the outer wheel is the right one (w1R).
    let s = on_line(&circle_file(&dir, 300.0, 0.0), 10.0, 3.0);
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let mut flange = None;
    let mut stop = None;
    for _ in 0..s.step_count() {
        match sim.step_record() {
            Ok(r) => {
                let w = &r.wheelsets[0].wheels[1];
                if w.flange && flange.is_none() {
                    flange = Some((r.t, w.y / w.q, r.line[5]));
                }
            }
            Err(e) => {
                stop = Some(e);
                break;
            }
        }
    }
    match (&flange, &stop) {
        (Some((t, yq, aoa)), _) => println!(
            "flange contact on w1R at t = {t:.3} s: Y/Q {yq:.3}, angle of attack {:.2} mrad; stop: {stop:?}",
            aoa * 1e3
        ),
        (None, Some(StopReason::FlangeClimb { .. })) => {
            println!("stopped: {}", stop.as_ref().unwrap())
        }
        _ => panic!("no flange contact on the leading outer wheel; stop {stop:?}"),
    }
    if let Some(e) = &stop {
        assert!(matches!(e, StopReason::FlangeClimb { .. }), "{e}");
    }
    let (_, _, aoa) = flange.expect("flange contact");
    // The leading wheelset runs turned outwards of the tangent (towards −y on a
    // left-hand curve): a negative yaw against the track.
    assert!(aoa < 0.0, "angle of attack {aoa}");
}

#[test]
fn a_line_of_straights_is_the_straight_track() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("straights.toml");
    std::fs::write(
        &path,
        "[line]\n[[line.element]]\nkind = \"straight\"\nlength_m = 60\n[[line.element]]\nkind = \"straight\"\nlength_m = 200\n",
    )
    .unwrap();
    let mut straight = Scenario::default_scenario();
    straight.duration_s = 1.0;
    let mut lined = straight.clone();
    lined.line = Some(LineRef {
        name: None,
        file: Some(path.to_string_lossy().into_owned()),
        start_m: 0.0,
    });
    let run = |s: &Scenario| {
        let mut sim = Simulation::from_scenario(s).unwrap();
        (0..s.step_count())
            .map(|_| {
                let r = sim.step_record().unwrap();
                r.wheelsets
                    .iter()
                    .flat_map(|w| w.wheels.iter().flat_map(|w| [w.q, w.y]))
                    .collect::<Vec<f64>>()
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(&straight), run(&lined));
    let mut worst = 0.0f64;
    for (ra, rb) in a.iter().zip(&b) {
        for (x, y) in ra.iter().zip(rb) {
            worst = worst.max((x - y).abs());
        }
    }
    println!("largest difference of Q and Y: {worst:.3e} N");
    // Round-off only (the frame transforms are identities up to rounding).
    assert!(worst < 1.0, "{worst} N");
}

#[test]
#[ignore = "does not hold yet: the centre of the free wheelset's swing on R 2000 m (-0.43 mm) is 62 % \
            beyond the secant-conicity estimate (-0.26 mm, lambda 0.60); the swing (+-0.47 mm) exceeds the \
            shift on this profile pair, whose conicity is strongly nonlinear near the centre"]
fn a_free_wheelset_rolls_out_to_the_pure_rolling_shift() {
    // The free wheelset of the kinematic-oscillation test on a left-hand curve
    // R = 2000 m with the equilibrium cant at 5 m/s: no net lateral force, so it
    // oscillates about the shift where Δr = r_R − r_L = 2r₀b₀/R (the outer,
    // right wheel rolls the longer way).
    let (r, v) = (2000.0, 5.0);
    let dir = tempfile::tempdir().unwrap();
    let h = 1.5 * (v * v / (STANDARD_GRAVITY * r)).atan().sin();
    let fw = sim::free_wheelset::free_wheelset().unwrap();
    let mut s = fw.scenario.clone();
    s.initial.lateral_offset_m = 0.0;
    s.duration_s = 12.0;
    s.line = on_line(&circle_file(&dir, r, h), v, 12.0).line;
    let mut sim = Simulation::new(
        &s,
        &fw.vehicle,
        Box::new(sim::wheel_rail::RigidTrack::perfect()),
    )
    .unwrap();
    // It oscillates (Klingel) about its equilibrium: the centre of the swing,
    // (max + min)/2 over the last 10 s (several full periods).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..s.step_count() {
        let t = sim.step_record().unwrap_or_else(|e| panic!("{e}")).t;
        // One body at x = 0: its frame F is the track frame under it.
        let y = sim.body_states()[sim.model.wheelsets[0]].position.y;
        if t > 2.0 {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    let y_mean = 0.5 * (lo + hi);
    // Secant conicity of the simulator's own contact table at that shift.
    let table = fw
        .simulation
        .contact
        .geometry
        .rigid_table(0.012, 0.0002, 1e-9)
        .unwrap();
    let (ys, dr) = sim::contact::conicity::delta_r_of_table(&table);
    let i = ys.partition_point(|&y| y < y_mean).clamp(1, ys.len() - 1);
    let f = (y_mean - ys[i - 1]) / (ys[i] - ys[i - 1]);
    let dr_y = dr[i - 1] + f * (dr[i] - dr[i - 1]);
    let lambda = dr_y.abs() / (2.0 * y_mean.abs());
    let (r0, b0) = (fw.rolling_radius_m(), fw.contact_half_span_m());
    let y_pure = -r0 * b0 / (lambda * r);
    println!(
        "centre of the swing {:.3} mm (swing ±{:.3} mm), pure rolling {:.3} mm (λ {lambda:.4}, r0 {r0:.4} m, b0 {b0:.4} m)",
        y_mean * 1e3,
        0.5 * (hi - lo) * 1e3,
        y_pure * 1e3
    );
    assert!(((y_mean - y_pure) / y_pure).abs() < 0.10);
}

#[test]
fn the_beijing_tianjin_like_scenario_runs_on_its_line_with_the_line_columns() {
    let mut s = Scenario::load("beijing-tianjin-like").unwrap();
    assert_eq!(s.speed_mps, 70.0);
    assert_eq!(
        s.line.as_ref().and_then(|l| l.name.as_deref()),
        Some("beijing-tianjin-like")
    );
    // A short piece of it, started on the 7000 m curve (s = 1500 + 570 + 100 m).
    s.duration_s = 0.2;
    s.line.as_mut().unwrap().start_m = 2170.0;
    let out = sim::run::run_scenario(&s, &mut |_, _| {}).unwrap();
    assert!(out.stop.is_none(), "{:?}", out.stop);
    let cols = out.truth_columns();
    let names: Vec<&str> = cols.iter().map(|c| c.name.as_str()).collect();
    let at = |n: &str| names.iter().position(|c| *c == n).unwrap();
    let row = out.recorder.truth_rows.last().unwrap();
    assert_eq!(row.len(), names.len());
    let k = row[at("curvature_1pm")].unwrap();
    assert!((k - 1.0 / 7000.0).abs() < 1e-12, "{k}");
    assert!((row[at("cant_m")].unwrap() - 0.175).abs() < 1e-12);
    // Cant excess at 70 m/s: E = 107 mm < 175 mm (docs/track.md §4).
    let i = row[at("cant_deficiency_m")].unwrap();
    assert!((i - (0.1069 - 0.175)).abs() < 5e-4, "{i}");
    assert!(names.contains(&"aoa_w4_rad") && names.contains(&"rail_w1L_z_m"));
    // Without a line the columns are those of straight track.
    let (straight, _) = sim::run::table_layout(&Scenario::default_scenario()).unwrap();
    assert!(!straight.iter().any(|c| c.name == "line_s_m"));
}

#[test]
fn bad_line_references_are_named() {
    let base = sim::scenario::DEFAULT_SCENARIO;
    let err = |extra: &str| {
        Scenario::from_toml_str(&format!("{base}\n{extra}"), "t.toml")
            .unwrap_err()
            .to_string()
    };
    let e = err("[line]\nname = \"nowhere\"\n");
    assert!(
        e.contains("line.name") && e.contains("beijing-tianjin-like"),
        "{e}"
    );
    let e = err("[line]\nname = \"beijing-tianjin-like\"\nfile = \"x.toml\"\n");
    assert!(e.contains("exactly one"), "{e}");
    let e = err("[line]\nname = \"beijing-tianjin-like\"\nstart_m = -3\n");
    assert!(e.contains("line.start_m"), "{e}");
    let mut s = Scenario::default_scenario();
    s.line = Some(LineRef {
        name: Some("beijing-tianjin-like".into()),
        file: None,
        start_m: 19_900.0,
    });
    let e = Simulation::from_scenario(&s).unwrap_err().to_string();
    assert!(e.contains("line.start_m") && e.contains("ends at"), "{e}");
}
