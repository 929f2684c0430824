//! The root locus demo (`railtwin demo stability`): the root locus (eigenvalues of the running
//! vehicle versus speed, `sim::stability`) of the teaching `wheelset` model
//! and of `crh380a`, with their linear critical speeds, and a short
//! explanation of kinematic oscillation, of why creep damping falls with
//! speed and of what the yaw dampers do. Also home of the root-locus SVG
//! drawing that `railtwin critical-speed --method linear` uses.

use std::path::Path;

use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use sim::scenario::Scenario;
use sim::stability::{
    LinearCriticalSpeed, LocusPoint, StabilityOptions, critical_speed, root_locus, running_model,
    speed_grid,
};
use vehicle_models::schema::Element;

use twin::output::write_atomically;

/// Largest |Re s| shown, 1/s (heavily damped modes lie far to the left).
const RE_MIN_SHOWN: f64 = -30.0;
/// Highest frequency shown, Hz.
const F_MAX_SHOWN: f64 = 15.0;

/// Draws the root locus (Re s against the damped frequency, one dot per mode
/// and speed, coloured from blue at the lowest to red at the highest speed)
/// to an SVG file, with the imaginary axis and the critical point if any.
pub fn draw_root_locus(
    path: &Path,
    title: &str,
    points: &[LocusPoint],
    critical: Option<&LinearCriticalSpeed>,
) -> Result<()> {
    let (v0, v1) = match (points.first(), points.last()) {
        (Some(a), Some(b)) => (a.speed_mps, b.speed_mps.max(a.speed_mps + 1e-9)),
        _ => return Err(anyhow!("no root-locus points to draw for {title:?}")),
    };
    let shown: Vec<(f64, f64, f64)> = points
        .iter()
        .flat_map(|p| {
            p.modes
                .iter()
                .map(move |m| (m.eigenvalue.re, m.frequency_hz, p.speed_mps))
        })
        .filter(|(re, f, _)| *re >= RE_MIN_SHOWN && *f <= F_MAX_SHOWN && *f > 0.0)
        .collect();
    let re_max = shown.iter().fold(1.0f64, |m, p| m.max(p.0 * 1.1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| anyhow!("drawing the root locus {title:?}: {e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut cc = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(RE_MIN_SHOWN..re_max, 0.0..F_MAX_SHOWN)
            .map_err(|e| err(&e))?;
        cc.configure_mesh()
            .x_desc("real part of the eigenvalue, 1/s (right of 0: unstable)")
            .y_desc("damped frequency, Hz")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        cc.draw_series(LineSeries::new(
            [(0.0, 0.0), (0.0, F_MAX_SHOWN)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
        cc.draw_series(shown.iter().map(|&(re, f, v)| {
            let t = ((v - v0) / (v1 - v0)).clamp(0.0, 1.0);
            let c = RGBColor((255.0 * t) as u8, 40, (255.0 * (1.0 - t)) as u8);
            Circle::new((re, f), 2, c.filled())
        }))
        .map_err(|e| err(&e))?
        .label(format!(
            "modes from {:.0} km/h (blue) to {:.0} km/h (red)",
            v0 * 3.6,
            v1 * 3.6
        ))
        .legend(|(x, y)| Circle::new((x + 8, y), 3, RGBColor(128, 40, 128).filled()));
        if let Some(c) = critical {
            cc.draw_series(std::iter::once(Cross::new(
                (c.mode.eigenvalue.re, c.mode.frequency_hz),
                7,
                BLACK.stroke_width(2),
            )))
            .map_err(|e| err(&e))?
            .label(format!(
                "linear critical speed {:.1} km/h, {:.2} Hz",
                c.speed_mps * 3.6,
                c.mode.frequency_hz
            ))
            .legend(|(x, y)| Cross::new((x + 8, y), 5, BLACK.stroke_width(2)));
        }
        cc.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    write_atomically(path, |w| {
        w.write_all(svg.as_bytes())?;
        Ok(())
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// One demo case: root locus on `speeds_kmh` and the critical speed in it.
fn case(
    out: &Path,
    file: &str,
    title: &str,
    vehicle: &vehicle_models::Vehicle,
    contact: &Scenario,
    kmh: (f64, f64, f64),
) -> Result<(Option<LinearCriticalSpeed>, String)> {
    let mut sc = contact.clone();
    sc.vehicle = vehicle.name.clone();
    let mut notes = format!("  {}\n", sc.contact_summary(vehicle));
    for w in sc.contact_conflicts(vehicle) {
        notes.push_str(&format!("  warning: {w}\n"));
    }
    let (model, lin) = running_model(vehicle, &sc, &StabilityOptions::default())?;
    let speeds = speed_grid(kmh.0 / 3.6, kmh.1 / 3.6, kmh.2 / 3.6)?;
    let locus = root_locus(&model, &speeds)?;
    let crit = critical_speed(&model, kmh.0 / 3.6, kmh.1 / 3.6, kmh.2 / 3.6);
    let (crit, line) = match crit {
        Ok(c) => {
            let line = format!(
                "{title}: linear critical speed {:.1} km/h, onset {:.2} Hz, dominant {} (conicity {:.3})",
                c.speed_mps * 3.6,
                c.mode.frequency_hz,
                c.mode
                    .dominant
                    .iter()
                    .map(|(n, s)| format!("{n} {:.0} %", 100.0 * s))
                    .collect::<Vec<_>>()
                    .join(", "),
                lin[0].conicity
            );
            (Some(c), line)
        }
        Err(e) => (
            None,
            format!("{title}: {e} (conicity {:.3})", lin[0].conicity),
        ),
    };
    let path = out.join(file);
    draw_root_locus(&path, title, &locus, crit.as_ref())?;
    Ok((
        crit,
        format!("{line}\n{notes}  chart: {}\n", path.display()),
    ))
}

/// Runs the demo with the `[contact]` of `contact` (its vehicle, track and
/// speed are not used).
pub fn run(out: &Path, contact: &Scenario) -> Result<String> {
    let clock = std::time::Instant::now();
    let ws = vehicle_models::builtin::load("wheelset")?;
    let crh = vehicle_models::builtin::load("crh380a")?;
    let mut no_yd = crh.clone();
    no_yd.name = "crh380a".into();
    no_yd.elements.retain(|e| match e {
        Element::Damper { name, .. } => !name.starts_with("yaw_damper"),
        _ => true,
    });
    let c = &contact.contact;
    let mut text = format!(
        "Root locus of the running vehicle (linear stability, sim::stability): eigenvalues of the\n\
         lateral equations linearised about the centred position on straight perfect track, {} on\n\
         {} at each vehicle's rail inclination, Kalker linear creep (G = {:.1} GPa, nu = {}),\n\
         geometry linearised at 3 mm amplitude.\n\n",
        c.wheel_profile,
        c.rail_profile,
        c.shear_modulus_pa * 1e-9,
        c.poisson
    );
    let (_, t) = case(
        out,
        "stability_wheelset.svg",
        "wheelset on lateral and yaw springs",
        &ws,
        contact,
        (10.0, 600.0, 10.0),
    )?;
    text.push_str(&t);
    let (_, t) = case(
        out,
        "stability_crh380a.svg",
        "crh380a as given",
        &crh,
        contact,
        (50.0, 1000.0, 25.0),
    )?;
    text.push_str(&t);
    let (_, t) = case(
        out,
        "stability_crh380a_no_yaw_dampers.svg",
        "crh380a without yaw dampers",
        &no_yd,
        contact,
        (50.0, 1000.0, 25.0),
    )?;
    text.push_str(&t);
    text.push_str(
        "\nKinematic oscillation: a coned wheelset that rolls without slip steers itself back to the\n\
         centre and overshoots: y'' = -(lambda / (r0 b)) y along the track, a sine of wavelength\n\
         2 pi sqrt(r0 b / lambda) (Klingel), i.e. frequency V / wavelength, growing with speed.\n\
         Creep damping falls with speed: the creep forces are f11 xi and f22 eta with creepages\n\
         (velocity / V), so their damping coefficients are 2 f22 / V and 2 f11 b^2 / V; their stiffness-\n\
         like coupling (f22 psi, f11 b lambda y / r0) does not fall. Above the critical speed the\n\
         damping no longer balances the energy fed in by that coupling and the hunting pair crosses\n\
         into the right half-plane.\n\
         Yaw dampers (4.9 MN s/m in series with 10 MN/m on the CRH380A) act at hunting frequencies\n\
         as a stiff yaw spring plus damping between bogie and car body: they resist bogie yaw, which\n\
         hunting needs, and push the critical speed up - compare the two crh380a charts.\n",
    );
    text.push_str(&format!("({:.1} s)\n", clock.elapsed().as_secs_f64()));
    Ok(text)
}
