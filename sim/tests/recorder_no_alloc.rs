//! Recording a step allocates nothing either: 200 steps of the default
//! scenario fed through the anti-alias decimators of [`Recorder::push_to`] to
//! sinks (after 20 warm-up steps and 200 more that produce rows, which size the
//! buffers) make no heap allocation on the stepping thread, and the rows
//! handed over equal those [`Recorder::push`] keeps in memory.

use sim::output::{Recorder, RowSink};
use sim::run::Simulation;
use sim::scenario::Scenario;

#[path = "../../test-support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{ACTIVE, COUNT};

/// Keeps the sum of the rows' values and their count (allocation-free).
#[derive(Default)]
struct Sum {
    rows: usize,
    sum: f64,
}

impl RowSink for Sum {
    fn write_row(&mut self, row: &[Option<f64>]) -> std::io::Result<()> {
        self.rows += 1;
        self.sum += row.iter().flatten().sum::<f64>();
        Ok(())
    }
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_recorded_step_allocates_nothing_and_streams_the_kept_rows() {
    let sc = Scenario::default_scenario();
    let mut sim = Simulation::from_scenario(&sc).expect("default scenario");
    let new_rec = |sim: &Simulation| {
        Recorder::new(
            sc.decimation(),
            sc.time_step_s,
            sim.model.wheelsets.len(),
            sim.sensor_names().len(),
            sim.static_loads.clone(),
        )
    };
    let mut streamed = new_rec(&sim);
    let mut kept = new_rec(&sim);
    let (mut truth, mut sensors) = (Sum::default(), Sum::default());
    for _ in 0..220 {
        let r = sim.step_record().expect("runs");
        streamed.push_to(r, &mut truth, &mut sensors).unwrap();
        kept.push(r);
    }
    COUNT.with(|c| c.set(0));
    let mut n = 0;
    for _ in 0..200 {
        let r = sim.step_record().expect("runs");
        ACTIVE.with(|a| a.set(true));
        streamed.push_to(r, &mut truth, &mut sensors).unwrap();
        ACTIVE.with(|a| a.set(false));
        n += COUNT.with(|c| c.get());
        COUNT.with(|c| c.set(0));
        kept.push(r);
    }
    assert_eq!(n, 0, "allocations in 200 recorded steps");
    // the decimation by 5 produced rows, the same as the in-memory recorder's
    assert_eq!(truth.rows, kept.truth_rows.len());
    assert!(truth.rows > 40, "{} rows", truth.rows);
    let sum = kept
        .truth_rows
        .iter()
        .fold(0.0, |a, r| a + r.iter().flatten().sum::<f64>());
    assert_eq!(truth.sum.to_bits(), sum.to_bits());
    assert_eq!(sensors.rows, kept.sensor_rows.len());
}
