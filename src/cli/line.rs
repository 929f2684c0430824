//! `railtwin line show FILE|NAME`: the layout of a line (built-in name, TOML
//! line file or survey CSV; `track_data::line`) as a table of its elements on
//! stdout, and `line.svg` (plan, curvature and cant along s) and `line.csv`
//! (the same sampled every `--step-m`) in `--out`.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::{Args, Subcommand};
use plotters::prelude::*;
use track_data::line::{Line, builtin};

use twin::output::write_atomically;

#[derive(Debug, Subcommand)]
pub enum LineCommand {
    /// Print the layout table of a line and write its plan/curvature/cant plot.
    Show(ShowArgs),
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// A built-in line (beijing-tianjin-like), a TOML line file or a survey CSV
    /// (s_m,curvature_1pm,cant_m[,grade]).
    pub line: String,
    /// Output directory for line.svg and line.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Sample spacing of the plot and the CSV, m.
    #[arg(long, default_value_t = 10.0)]
    pub step_m: f64,
    /// Speed for the cant-rate column, m/s.
    #[arg(long, default_value_t = 70.0)]
    pub speed_mps: f64,
}

/// Most samples of the plot and the CSV (1e6 rows: 1 cm spacing over 10 km).
const MAX_SAMPLES: usize = 1_000_000;

/// Runs `railtwin line …`.
pub fn run(c: LineCommand) -> Result<()> {
    match c {
        LineCommand::Show(a) => show(a),
    }
}

/// Radius for the table: `∞` for zero curvature.
fn radius(k: f64) -> String {
    if k == 0.0 {
        "inf".into()
    } else {
        format!("{:.0}", 1.0 / k)
    }
}

fn show(a: ShowArgs) -> Result<()> {
    if !(a.step_m.is_finite() && a.step_m > 0.0) {
        bail!("--step-m {}: expected a spacing > 0 m", a.step_m);
    }
    if !(a.speed_mps.is_finite() && a.speed_mps > 0.0) {
        bail!("--speed-mps {}: expected a speed > 0 m/s", a.speed_mps);
    }
    let line = builtin::load(&a.line)?;
    let samples_wanted = line.length_m() / a.step_m;
    if samples_wanted > MAX_SAMPLES as f64 {
        bail!(
            "--step-m {}: {:.3e} samples over the {:.1} m of line {}, more than the limit {MAX_SAMPLES} (a spacing of at least {:.3} m)",
            sim::limits::show(a.step_m),
            samples_wanted,
            line.length_m(),
            line.name,
            line.length_m() / MAX_SAMPLES as f64
        );
    }
    println!(
        "line {}: {:.1} m, rail centres {} m, cant limit {} mm",
        line.name,
        line.length_m(),
        line.rail_centres_m,
        line.max_cant_m * 1e3
    );
    println!(
        "{:>3}  {:<15} {:>10} {:>9} {:>9} {:>9} {:>7} {:>7} {:>11}",
        "#",
        "kind",
        "s_start_m",
        "length_m",
        "R_start_m",
        "R_end_m",
        "h0_mm",
        "h1_mm",
        "dh/dt_mm/s"
    );
    for (i, p) in line.pieces().iter().enumerate() {
        let rate = (p.cant[1] - p.cant[0]) / p.segment.length * a.speed_mps;
        println!(
            "{:>3}  {:<15} {:>10.1} {:>9.2} {:>9} {:>9} {:>7.1} {:>7.1} {:>11.2}",
            i + 1,
            p.kind,
            p.s0,
            p.segment.length,
            radius(p.segment.kappa[0]),
            radius(p.segment.kappa[1]),
            p.cant[0] * 1e3,
            p.cant[1] * 1e3,
            rate * 1e3
        );
    }
    std::fs::create_dir_all(&a.out)?;
    let n = (line.length_m() / a.step_m).ceil() as usize;
    let samples: Vec<[f64; 7]> = (0..=n)
        .map(|i| {
            let s = (i as f64 * a.step_m).min(line.length_m());
            let [x, y] = line.plan(s);
            [
                s,
                x,
                y,
                line.curvature(s),
                line.cant(s),
                line.grade(s),
                line.elevation(s),
            ]
        })
        .collect();
    write_atomically(&a.out.join("line.csv"), |w| {
        writeln!(w, "s_m,x_m,y_m,curvature_1pm,cant_m,grade,elevation_m")?;
        for r in &samples {
            writeln!(
                w,
                "{},{:e},{:e},{:e},{:e},{:e},{:e}",
                r[0], r[1], r[2], r[3], r[4], r[5], r[6]
            )?;
        }
        Ok(())
    })?;
    let svg = plot(&line, &samples)?;
    write_atomically(&a.out.join("line.svg"), |w| {
        w.write_all(svg.as_bytes())?;
        Ok(())
    })?;
    println!("wrote {}", a.out.join("line.svg").display());
    Ok(())
}

/// Plan (y over x), curvature (1/km) and cant (mm) along s.
fn plot(line: &Line, samples: &[[f64; 7]]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| anyhow!("drawing the line: {e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((3, 1));
        let range = |f: &dyn Fn(&[f64; 7]) -> f64| {
            let (lo, hi) = samples
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(f(r)), h.max(f(r))));
            let pad = ((hi - lo) * 0.05).max(1e-9);
            (lo - pad)..(hi + pad)
        };
        let s_max = line.length_m();
        let series: [(&str, &str, &str, Box<dyn Fn(&[f64; 7]) -> (f64, f64)>); 3] = [
            (
                "plan",
                "x, m",
                "y, m",
                Box::new(|r: &[f64; 7]| (r[1], r[2])),
            ),
            (
                "curvature",
                "s, m",
                "curvature, 1/km",
                Box::new(|r: &[f64; 7]| (r[0], r[3] * 1e3)),
            ),
            (
                "cant",
                "s, m",
                "cant, mm",
                Box::new(|r: &[f64; 7]| (r[0], r[4] * 1e3)),
            ),
        ];
        for (area, (title, xd, yd, f)) in panels.iter().zip(series.iter()) {
            let xr = range(&|r| f(r).0);
            let yr = range(&|r| f(r).1);
            let xr = if *title == "plan" { xr } else { 0.0..s_max };
            let mut cc = ChartBuilder::on(area)
                .caption(format!("{}: {title}", line.name), ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(70)
                .build_cartesian_2d(xr, yr)
                .map_err(|e| err(&e))?;
            cc.configure_mesh()
                .x_desc(*xd)
                .y_desc(*yd)
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(|e| err(&e))?;
            cc.draw_series(LineSeries::new(
                samples.iter().map(|r| f(r)),
                BLACK.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
