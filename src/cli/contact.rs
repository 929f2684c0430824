//! `railtwin contact table|conicity|creep`: rigid wheel/rail contact tables,
//! EN 15302 equivalent conicity and creep forces, on top of `sim::contact`
//! (formulas, frames and signs documented there: y lateral positive to the
//! left, z up, forces exerted by the rail on the wheel).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use sim::contact::conicity::{delta_r_of_table, equivalent_conicity};
use sim::contact::creep::{
    CreepInput, CreepModel, Fastsim, LinearKalker, Polach, ShenHedrickElkins,
};
use sim::contact::creepage::Creepages;
use sim::contact::geometry::{
    ContactPoint, RigidContact, TrackWheelsetDimensions, WheelsetGeometry,
};
use sim::contact::hertz::Material;
use track_data::profile::{Inclination, ProfileKind};

use super::profile::load_profile;
use twin::output::write_atomically;

#[derive(Debug, Subcommand)]
pub enum ContactCommand {
    /// Rigid-contact table of a wheelset versus its lateral shift.
    ///
    /// For y = −y_max … y_max (yaw 0) the roll and vertical position at which
    /// both wheels touch their rails are solved; columns
    /// y_m,roll_rad,z_m,r_left_m,r_right_m,delta_r_m,angle_left_rad,angle_right_rad,
    /// ycp_wheel_left_m,ycp_rail_left_m,ycp_wheel_right_m,ycp_rail_right_m, then
    /// r_left_m_2,angle_left_rad_2,ycp_wheel_left_m_2,ycp_rail_left_m_2,
    /// r_right_m_2,angle_right_rad_2,ycp_wheel_right_m_2,ycp_rail_right_m_2 for a
    /// second contact point within --second-point-gap-mm of touching (empty
    /// where there is none). roll is positive left side up, z is the axle
    /// height change from r0; r are rolling radii, angles the contact angles
    /// (positive on the left tread, negative on the right one); ycp are the
    /// contact positions in the wheel and (inclined) rail profile frames,
    /// positive towards the field side.
    Table(TableArgs),
    /// EN 15302 equivalent conicity (Annex B, non-linear Δr method).
    ///
    /// Prints amplitude_mm,tan_gamma_e on stdout, from the rigid-contact Δr(y)
    /// of the profiles or, with --delta-r, from a given Δr(y) CSV file.
    Conicity(ConicityArgs),
    /// Creep forces of one Hertz ellipse for lists of creepages.
    ///
    /// Writes xi,eta,phi_per_m,Fx_N,Fy_N,Mz_Nm, one row per combination of the
    /// three lists (ξ outermost, φ innermost). Forces are in the contact
    /// frame, exerted by the rail on the wheel (F_x = −G ab C11 ξ in the linear
    /// range). Mz_Nm is empty where the law gives none (Polach; linear and SHE
    /// with spin, as no sourced C33 is available).
    Creep(CreepArgs),
}

/// Wheel, rail and wheelset/track dimensions: from `--scenario` (its
/// `[contact]` on its vehicle, as the simulator sees them) or from the
/// profile and dimension options (defaults: the Manchester contact benchmark,
/// S1002 on 60E1 at 1:40, 1435/1360 mm, flange back −70 mm, r0 0.46 m).
#[derive(Debug, Args)]
pub struct GeometryArgs {
    /// Scenario TOML file (or `default`): its `[contact]` profiles, gauge,
    /// flange back and back-to-back distance, with its vehicle's rail
    /// inclination, r0 (and back-to-back distance unless `[contact]` sets one).
    /// `--gauge-mm` and `--back-to-back-mm` override it.
    #[arg(long, conflicts_with_all = ["wheel", "rail", "inclination", "flange_back_mm", "r0_m"])]
    pub scenario: Option<String>,
    /// Wheel profile: `s1002` or a CSV file with header y_mm,z_mm or y_m,z_m [default: s1002].
    #[arg(long)]
    pub wheel: Option<String>,
    /// Rail profile: `60e1` (alias `uic60`) or a CSV file with header y_mm,z_mm or y_m,z_m [default: 60e1].
    #[arg(long)]
    pub rail: Option<String>,
    /// Rail inclination: none, 1:40, 1:20 or 1:N [default: 1:40].
    #[arg(long)]
    pub inclination: Option<String>,
    /// Track gauge in mm, measured 14 mm below the top of rail (EN 13848-1) [default: 1435, or the scenario's].
    #[arg(long = "gauge-mm", allow_negative_numbers = true)]
    pub gauge_mm: Option<f64>,
    /// Back-to-back distance of the wheels in mm [default: 1360, or the scenario's].
    #[arg(long = "back-to-back-mm", allow_negative_numbers = true)]
    pub back_to_back_mm: Option<f64>,
    /// Flange-back position in the wheel profile frame, mm [default: −70, S1002].
    #[arg(long = "flange-back-mm", allow_negative_numbers = true)]
    pub flange_back_mm: Option<f64>,
    /// Nominal rolling radius at the tape circle, m [default: 0.46].
    #[arg(long = "r0-m", allow_negative_numbers = true)]
    pub r0_m: Option<f64>,
    /// Half-range of the lateral shift of the table, mm.
    #[arg(
        long = "y-max-mm",
        default_value_t = 12.0,
        allow_negative_numbers = true
    )]
    pub y_max_mm: f64,
    /// Step of the lateral shift, mm.
    #[arg(long = "step-mm", default_value_t = 0.1, allow_negative_numbers = true)]
    pub step_mm: f64,
    /// A candidate within this gap of touching counts as a second contact point, mm.
    #[arg(
        long = "second-point-gap-mm",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    pub second_point_gap_mm: f64,
}

#[derive(Debug, Args)]
pub struct TableArgs {
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ConicityArgs {
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Amplitudes ŷ in mm, comma-separated.
    #[arg(long = "amplitudes-mm", default_value = "1,2,3,4,5,6")]
    pub amplitudes_mm: String,
    /// Δr(y) CSV file with columns y_m,delta_r_m (y increasing) to use instead
    /// of the profiles.
    #[arg(long = "delta-r")]
    pub delta_r: Option<PathBuf>,
}

/// The creep-force law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CreepLaw {
    /// Kalker's linear theory (unsaturated).
    Linear,
    /// Shen–Hedrick–Elkins saturation of the linear law.
    She,
    /// Polach (1999), constant friction.
    Polach,
    /// Kalker's FASTSIM, 44 × 44 cells, elliptic traction bound.
    Fastsim,
}

#[derive(Debug, Args)]
pub struct CreepArgs {
    /// Creep-force law.
    #[arg(long, value_enum)]
    pub model: CreepLaw,
    /// Semi-axis of the contact ellipse in the rolling direction, mm.
    #[arg(long = "a-mm", allow_negative_numbers = true)]
    pub a_mm: f64,
    /// Lateral semi-axis of the contact ellipse, mm.
    #[arg(long = "b-mm", allow_negative_numbers = true)]
    pub b_mm: f64,
    /// Normal force, N.
    #[arg(long = "normal-n", allow_negative_numbers = true)]
    pub normal_n: f64,
    /// Coefficient of friction.
    #[arg(long, allow_negative_numbers = true)]
    pub mu: f64,
    /// Shear modulus G, Pa.
    #[arg(long = "g-pa", default_value_t = 82e9, allow_negative_numbers = true)]
    pub g_pa: f64,
    /// Poisson's ratio ν.
    #[arg(long, default_value_t = 0.28, allow_negative_numbers = true)]
    pub poisson: f64,
    /// Longitudinal creepages ξ, comma-separated.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub xi: String,
    /// Lateral creepages η, comma-separated.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub eta: String,
    /// Spin creepages φ in 1/m, comma-separated.
    #[arg(long = "phi-per-m", default_value = "0", allow_hyphen_values = true)]
    pub phi_per_m: String,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(c: ContactCommand) -> Result<()> {
    match c {
        ContactCommand::Table(a) => table(a),
        ContactCommand::Conicity(a) => conicity(a),
        ContactCommand::Creep(a) => creep(a),
    }
}

/// Parses a comma-separated list of finite numbers given to option `name`.
fn parse_list(name: &str, s: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (i, item) in s.split(',').enumerate() {
        let item = item.trim();
        match item.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            _ => bail!(
                "invalid {name}: item {} is {item:?}, expected a comma-separated list of finite numbers",
                i + 1
            ),
        }
    }
    Ok(out)
}

fn check_positive(name: &str, v: f64, unit: &str) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        bail!(
            "invalid {name}: got {}, expected a positive number of {unit}",
            sim::limits::show(v)
        );
    }
    Ok(())
}

/// The geometry the options describe, in SI units, and what it is called.
struct ResolvedGeometry {
    geometry: WheelsetGeometry,
    /// "wheel X on rail Y" for messages.
    name: String,
    gauge_mm: f64,
    back_to_back_mm: f64,
}

/// Builds the wheelset geometry from the options (or the scenario) and prints
/// the values used on stderr.
fn build_geometry(g: &GeometryArgs) -> Result<ResolvedGeometry> {
    if let Some(name) = &g.scenario {
        return scenario_geometry(name, g);
    }
    let wheel_name = g.wheel.clone().unwrap_or_else(|| "s1002".into());
    let rail_name = g.rail.clone().unwrap_or_else(|| "60e1".into());
    let incl = g.inclination.clone().unwrap_or_else(|| "1:40".into());
    let gauge_mm = g.gauge_mm.unwrap_or(1435.0);
    let back_to_back_mm = g.back_to_back_mm.unwrap_or(1360.0);
    let flange_back_mm = g.flange_back_mm.unwrap_or(-70.0);
    let r0_m = g.r0_m.unwrap_or(0.46);
    check_positive("--gauge-mm", gauge_mm, "mm")?;
    check_positive("--back-to-back-mm", back_to_back_mm, "mm")?;
    check_positive("--r0-m", r0_m, "m")?;
    if !flange_back_mm.is_finite() {
        bail!("invalid --flange-back-mm: got {flange_back_mm}, expected a finite number of mm");
    }
    if back_to_back_mm >= gauge_mm {
        bail!(
            "impossible geometry: gauge {gauge_mm} mm is too narrow for the back-to-back distance {back_to_back_mm} mm (it must be larger)"
        );
    }
    let inclination: Inclination = incl.parse()?;
    let wheel =
        load_profile(&wheel_name, ProfileKind::Wheel).context("loading the wheel profile")?;
    let rail = load_profile(&rail_name, ProfileKind::Rail)
        .context("loading the rail profile")?
        .inclined(inclination)
        .context("inclining the rail profile")?;
    let dims = TrackWheelsetDimensions {
        gauge: gauge_mm * 1e-3,
        back_to_back: back_to_back_mm * 1e-3,
        flange_back_y: flange_back_mm * 1e-3,
        nominal_radius: r0_m,
        ..TrackWheelsetDimensions::default()
    };
    let geometry = WheelsetGeometry::new(&wheel, &rail, dims).with_context(|| {
        format!(
            "placing wheel {wheel_name} and rail {rail_name} (gauge {gauge_mm} mm, back-to-back {back_to_back_mm} mm, flange back {flange_back_mm} mm, r0 {r0_m} m)"
        )
    })?;
    eprintln!(
        "contact: wheel {wheel_name} on rail {rail_name} at {incl}, gauge {gauge_mm:.1} mm, \
         back-to-back {back_to_back_mm:.1} mm, flange back {flange_back_mm:.1} mm, r0 {r0_m:.4} m"
    );
    Ok(ResolvedGeometry {
        geometry,
        name: format!("wheel {wheel_name} on rail {rail_name}"),
        gauge_mm,
        back_to_back_mm,
    })
}

/// The geometry of scenario `name` on its vehicle, `--gauge-mm` and
/// `--back-to-back-mm` overriding it.
fn scenario_geometry(name: &str, g: &GeometryArgs) -> Result<ResolvedGeometry> {
    let mut sc = sim::scenario::Scenario::load(name)?;
    sim::scenario::ContactOverrides {
        gauge_mm: g.gauge_mm,
        back_to_back_mm: g.back_to_back_mm,
        ..Default::default()
    }
    .apply(&mut sc.contact)?;
    let vehicle = vehicle_models::builtin::load(&sc.vehicle)?;
    super::contact_overrides::report_contact(&sc, &vehicle);
    let gauge_mm = sc.contact.gauge_m * 1e3;
    let back_to_back_mm = sc.back_to_back_m(&vehicle) * 1e3;
    let geometry = sc.wheelset_geometry(&vehicle).with_context(|| {
        format!(
            "placing the contact of scenario {name} (vehicle {}, gauge {gauge_mm} mm, back-to-back {back_to_back_mm} mm)",
            sc.vehicle
        )
    })?;
    Ok(ResolvedGeometry {
        geometry,
        name: format!(
            "wheel {} on rail {}",
            sc.contact.wheel_profile, sc.contact.rail_profile
        ),
        gauge_mm,
        back_to_back_mm,
    })
}

/// The rigid-contact table over ±y_max.
fn rigid_table(g: &GeometryArgs) -> Result<(Vec<RigidContact>, String)> {
    check_positive("--step-mm", g.step_mm, "mm")?;
    check_positive("--second-point-gap-mm", g.second_point_gap_mm, "mm")?;
    if !(g.y_max_mm.is_finite() && g.y_max_mm >= 0.0) {
        bail!(
            "invalid --y-max-mm: got {}, expected a finite number ≥ 0 of mm",
            g.y_max_mm
        );
    }
    let r = build_geometry(g)?;
    r.geometry
        .rigid_table(
            g.y_max_mm * 1e-3,
            g.step_mm * 1e-3,
            g.second_point_gap_mm * 1e-3,
        )
        .with_context(|| {
            format!(
                "rigid contact of {} (gauge {} mm, back-to-back {} mm) over ±{} mm",
                r.name, r.gauge_mm, r.back_to_back_mm, g.y_max_mm
            )
        })
        .map(|rows| (rows, r.name))
}

fn point_fields(c: Option<&ContactPoint>) -> [String; 4] {
    match c {
        Some(c) => [
            format!("{:e}", c.rolling_radius),
            format!("{:e}", c.contact_angle),
            format!("{:e}", c.y_wheel),
            format!("{:e}", c.y_rail),
        ],
        None => Default::default(),
    }
}

fn table(a: TableArgs) -> Result<()> {
    let (rows, name) = rigid_table(&a.geometry)?;
    write_atomically(&a.out, |w| {
        writeln!(
            w,
            "y_m,roll_rad,z_m,r_left_m,r_right_m,delta_r_m,angle_left_rad,angle_right_rad,\
             ycp_wheel_left_m,ycp_rail_left_m,ycp_wheel_right_m,ycp_rail_right_m,\
             r_left_m_2,angle_left_rad_2,ycp_wheel_left_m_2,ycp_rail_left_m_2,\
             r_right_m_2,angle_right_rad_2,ycp_wheel_right_m_2,ycp_rail_right_m_2"
        )?;
        for r in &rows {
            let (l, rt) = (&r.left[0], &r.right[0]);
            let l2 = point_fields(r.left.get(1)).join(",");
            let r2 = point_fields(r.right.get(1)).join(",");
            writeln!(
                w,
                "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{l2},{r2}",
                r.pose.y,
                r.pose.roll,
                r.pose.z,
                l.rolling_radius,
                rt.rolling_radius,
                r.delta_r(),
                l.contact_angle,
                rt.contact_angle,
                l.y_wheel,
                l.y_rail,
                rt.y_wheel,
                rt.y_rail
            )?;
        }
        Ok(())
    })?;
    eprintln!(
        "wrote {} rigid-contact rows of {name} to {}",
        rows.len(),
        a.out.display()
    );
    Ok(())
}

/// Reads a Δr(y) CSV file with columns y_m and delta_r_m.
fn read_delta_r(path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot open Δr file {}", path.display()))?;
    let headers = rdr
        .headers()
        .with_context(|| format!("cannot read the header of {}", path.display()))?
        .clone();
    let col = |name: &str| -> Result<usize> {
        headers.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}: no column {name} (found {:?}, expected y_m,delta_r_m)",
                path.display(),
                headers.iter().collect::<Vec<_>>()
            )
        })
    };
    let (iy, id) = (col("y_m")?, col("delta_r_m")?);
    let (mut y, mut dr) = (Vec::new(), Vec::new());
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec =
            rec.with_context(|| format!("{} line {line}: unreadable record", path.display()))?;
        for (idx, name, dst) in [(iy, "y_m", &mut y), (id, "delta_r_m", &mut dr)] {
            let s = rec.get(idx).unwrap_or("");
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => dst.push(v),
                _ => bail!(
                    "{} line {line}: {name} is {s:?}, expected a finite number",
                    path.display()
                ),
            }
        }
        if y.len() >= 2 && y[y.len() - 1] <= y[y.len() - 2] {
            bail!(
                "{} line {line}: y_m = {} does not increase (previous {})",
                path.display(),
                y[y.len() - 1],
                y[y.len() - 2]
            );
        }
    }
    if y.len() < 2 {
        bail!(
            "{}: {} data rows, expected at least 2",
            path.display(),
            y.len()
        );
    }
    Ok((y, dr))
}

fn conicity(a: ConicityArgs) -> Result<()> {
    let amplitudes = parse_list("--amplitudes-mm", &a.amplitudes_mm)?;
    for &v in &amplitudes {
        check_positive("--amplitudes-mm item", v, "mm")?;
    }
    let (y, dr, source) = match &a.delta_r {
        Some(path) => {
            let (y, dr) = read_delta_r(path)?;
            (y, dr, path.display().to_string())
        }
        None => {
            let (rows, name) = rigid_table(&a.geometry)?;
            let (y, dr) = delta_r_of_table(&rows);
            (y, dr, name)
        }
    };
    let mut lines = vec!["amplitude_mm,tan_gamma_e".to_string()];
    let y_reach_mm = 1e3 * y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for &amp in &amplitudes {
        if amp > y_reach_mm {
            bail!(
                "--amplitudes-mm item {} mm: beyond the Δr table of {source}, which reaches ±{y_reach_mm:.2} mm",
                sim::limits::show(amp)
            );
        }
        let t = equivalent_conicity(&y, &dr, amp * 1e-3)
            .with_context(|| format!("equivalent conicity of {source} at amplitude {amp} mm"))?;
        lines.push(format!("{amp},{t:e}"));
    }
    println!("{}", lines.join("\n"));
    Ok(())
}

/// Largest contact-ellipse semi-axis, mm: wheel/rail contact patches have
/// semi-axes of a few mm (docs/rail.md §3.2); 100 mm is wider than a rail head.
const MAX_SEMI_AXIS_MM: f64 = 100.0;

/// Most creep-force rows (ξ × η × φ values) of one call.
const MAX_CREEP_ROWS: usize = 1_000_000;

fn creep(a: CreepArgs) -> Result<()> {
    check_positive("--a-mm", a.a_mm, "mm")?;
    check_positive("--b-mm", a.b_mm, "mm")?;
    for (name, v) in [("--a-mm", a.a_mm), ("--b-mm", a.b_mm)] {
        if v > MAX_SEMI_AXIS_MM {
            bail!(
                "invalid {name}: {} mm is above the limit {MAX_SEMI_AXIS_MM} mm (wider than a rail head)",
                sim::limits::show(v)
            );
        }
    }
    check_positive("--g-pa", a.g_pa, "Pa")?;
    if !(a.normal_n.is_finite() && a.normal_n >= 0.0) {
        bail!(
            "invalid --normal-n: got {} N, expected a finite force ≥ 0 (a negative load is impossible)",
            a.normal_n
        );
    }
    check_positive("--mu", a.mu, "(friction coefficient)")?;
    let xi = parse_list("--xi", &a.xi)?;
    let eta = parse_list("--eta", &a.eta)?;
    let phi = parse_list("--phi-per-m", &a.phi_per_m)?;
    let model = match a.model {
        CreepLaw::Linear => CreepModel::Linear(LinearKalker::default()),
        CreepLaw::She => CreepModel::ShenHedrickElkins(ShenHedrickElkins::default()),
        CreepLaw::Polach => CreepModel::Polach(Polach::default()),
        CreepLaw::Fastsim => CreepModel::Fastsim(Fastsim::default()),
    };
    let material = Material {
        shear_modulus: a.g_pa,
        poisson: a.poisson,
    };
    let n_rows = xi.len().saturating_mul(eta.len()).saturating_mul(phi.len());
    if n_rows > MAX_CREEP_ROWS {
        bail!("--xi × --eta × --phi-per-m give {n_rows} rows, more than {MAX_CREEP_ROWS}");
    }
    let mut rows = Vec::with_capacity(n_rows);
    for &x in &xi {
        for &e in &eta {
            for &p in &phi {
                let input = CreepInput {
                    a: a.a_mm * 1e-3,
                    b: a.b_mm * 1e-3,
                    normal_force: a.normal_n,
                    mu: a.mu,
                    material,
                    creepages: Creepages {
                        xi: x,
                        eta: e,
                        phi: p,
                    },
                    rolling_speed: 0.0,
                };
                let f = model
                    .forces(&input)
                    .with_context(|| format!("creep forces at ξ = {x}, η = {e}, φ = {p} 1/m"))?;
                if !(f.fx.is_finite() && f.fy.is_finite() && f.mz.is_none_or(f64::is_finite)) {
                    bail!(
                        "creep forces at ξ = {x}, η = {e}, φ = {p} 1/m are not finite for a = {} mm, b = {} mm, N = {} N: the inputs are outside the law's range",
                        sim::limits::show(a.a_mm),
                        sim::limits::show(a.b_mm),
                        sim::limits::show(a.normal_n)
                    );
                }
                rows.push((x, e, p, f));
            }
        }
    }
    write_atomically(&a.out, |w| {
        writeln!(w, "xi,eta,phi_per_m,Fx_N,Fy_N,Mz_Nm")?;
        for (x, e, p, f) in &rows {
            let mz = f.mz.map_or(String::new(), |m| format!("{:e}", m + 0.0));
            // `+ 0.0` turns a −0 into 0.
            writeln!(
                w,
                "{x:e},{e:e},{p:e},{:e},{:e},{mz}",
                f.fx + 0.0,
                f.fy + 0.0
            )?;
        }
        Ok(())
    })?;
    eprintln!(
        "wrote {} creep-force rows to {}",
        rows.len(),
        a.out.display()
    );
    Ok(())
}
