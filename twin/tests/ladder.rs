//! The realism ladder end to end on short records: every rung changes what the
//! twin is given, and on T2 (co-moving `slab-crts2` track, EN ISO 3095
//! roughness, welds every 100 m; 5 % noise, default sensors, `dp` with the
//! `paper33` twin) the identification reaches the accuracy a user of on-board
//! force monitoring needs: per-wheel vertical γ ≥ 0.90 in 0–20 Hz and ≥ 0.80
//! full band, per-wheelset vertical sums ≥ 0.97 and lateral H ≥ 0.85 in 0–20 Hz.

use sim::scenario::Scenario;
use twin::identify::MethodName;
use twin::ladder::table::group_min;
use twin::ladder::{LadderRow, LadderSettings, Rung, run_ladder};
use twin::scoring::ChannelKind;

fn settings(duration_s: f64, rungs: &[Rung]) -> LadderSettings {
    let mut s = LadderSettings::default_ladder();
    s.base = Scenario::default_scenario();
    s.base.duration_s = duration_s;
    s.rungs = rungs.to_vec();
    s
}

#[test]
fn every_rung_changes_what_the_twin_is_given() {
    let s = settings(1.0, &Rung::ALL);
    let o = run_ladder(&s, &|_, _| {}).unwrap();
    // Every rung runs, the curved one (T4) included.
    assert!(o.skipped.is_empty(), "{:?}", o.skipped);
    let ran: Vec<Rung> = o.runs.iter().map(|r| r.rung).collect();
    assert_eq!(ran, Rung::ALL.to_vec());
    for w in o.runs.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let rel = (b.axlebox_z_rms_mps2 - a.axlebox_z_rms_mps2).abs() / a.axlebox_z_rms_mps2;
        let relq = (b.q_dynamic_sd_n - a.q_dynamic_sd_n).abs() / a.q_dynamic_sd_n;
        assert!(
            rel > 1e-3 || relq > 1e-3,
            "{} -> {}: axle-box z RMS {} -> {} m/s2, Q sd {} -> {} N",
            a.rung.name(),
            b.rung.name(),
            a.axlebox_z_rms_mps2,
            b.axlebox_z_rms_mps2,
            a.q_dynamic_sd_n,
            b.q_dynamic_sd_n
        );
        assert!(
            !b.rows.is_empty() && b.failures.is_empty(),
            "{:?}",
            b.failures
        );
    }
    // The flexible track and the short waves raise the axle-box level.
    let lvl = |r: Rung| {
        o.runs
            .iter()
            .find(|x| x.rung == r)
            .unwrap()
            .axlebox_z_rms_mps2
    };
    assert!(lvl(Rung::T2) > 2.0 * lvl(Rung::T0));
    // T6 draws a truth vehicle; the draws are recorded.
    assert!(
        o.runs
            .iter()
            .find(|x| x.rung == Rung::T6)
            .unwrap()
            .mismatch
            .is_some()
    );
}

#[test]
fn on_t2_the_identification_meets_the_accuracy_thresholds() {
    let s = settings(3.0, &[Rung::T2]);
    let o = run_ladder(&s, &|_, _| {}).unwrap();
    let rows: Vec<&LadderRow> = o.rows().collect();
    let min = |band: &str, kind| group_min(&rows, Rung::T2, MethodName::Dp, band, kind).unwrap();
    let q20 = min("0-20Hz", ChannelKind::WheelVertical);
    let qfull = min("full", ChannelKind::WheelVertical);
    let p20 = min("0-20Hz", ChannelKind::WheelsetVertical);
    let h20 = min("0-20Hz", ChannelKind::WheelsetLateral);
    println!(
        "T2 minimum gamma: Q 0-20 Hz {q20:.4}, Q full {qfull:.4}, P 0-20 Hz {p20:.4}, H 0-20 Hz {h20:.4}"
    );
    assert!(q20 >= 0.90, "per-wheel Q 0-20 Hz {q20}");
    assert!(qfull >= 0.80, "per-wheel Q full band {qfull}");
    assert!(p20 >= 0.97, "wheelset P 0-20 Hz {p20}");
    assert!(h20 >= 0.85, "wheelset H 0-20 Hz {h20}");
}
