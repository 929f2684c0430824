//! `railtwin track generate` and `railtwin track psd`: synthesize an irregular
//! track from a standard spectrum, and write a spectrum's target PSD.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use track_data::spectra::{Component, Spectrum, WavelengthBand};
use track_data::synthesis::{SynthesisMethod, SynthesisOptions, synthesize};
use track_data::wavenumber::AngularWavenumber;

use twin::output::write_atomically;

/// Most wavenumbers of `track psd` (a log-spaced PSD table; 200 by default).
const MAX_PSD_POINTS: usize = 1_000_000;
#[derive(Debug, Subcommand)]
pub enum TrackCommand {
    /// Synthesize a random irregular track from a standard spectrum.
    ///
    /// Writes the four standard components (vertical profile, alignment, cross
    /// level as the height difference z_left − z_right, gauge deviation
    /// y_left − y_right, positive = wider) and the rail-wise values, all in m,
    /// at x = 0, dx, 2dx, … with columns
    /// x_m,vertical_m,alignment_m,cross_level_m,gauge_m,z_left_m,z_right_m,y_left_m,y_right_m.
    /// y is positive to the left of the running direction, z up. The same seed
    /// gives the same track bit for bit.
    Generate(GenerateArgs),
    /// Write the one-sided target PSD of a spectrum (all four components, or one).
    Psd(PsdArgs),
    /// Validate a measured irregularity CSV and resample it to a uniform grid.
    ///
    /// The input has a column x_m (strictly increasing) and any of
    /// vertical, alignment, cross_level, gauge (or the rail-wise z_left, z_right,
    /// y_left, y_right), each with its unit in the name (_m or _mm). Missing
    /// components are zero. The output has the columns of `track generate`.
    Import(ImportArgs),
    /// Vertical point receptance of a track parameter set: co-moving model and closed form (CSV + SVG).
    Receptance(super::track_receptance::ReceptanceArgs),
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// Measured irregularity CSV file.
    #[arg(long = "in")]
    pub input: PathBuf,
    /// Resampling step in m (default: the file's median spacing).
    #[arg(long = "dx-m", allow_negative_numbers = true)]
    pub dx_m: Option<f64>,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Spectrum: german-low, german-high, china-hsr, fra-1 … fra-6.
    #[arg(long)]
    pub spectrum: String,
    /// Length of track to synthesize, in m.
    #[arg(long = "length-m", allow_negative_numbers = true)]
    pub length_m: f64,
    /// Sample spacing along the track, in m (at most λ_min/4).
    #[arg(long = "dx-m", allow_negative_numbers = true)]
    pub dx_m: f64,
    /// Random seed (same seed, same track).
    #[arg(long)]
    pub seed: u64,
    /// Shortest wavelength kept, in m (default per spectrum: German 0.5, China 2, FRA 1.5).
    #[arg(long = "lambda-min-m", allow_negative_numbers = true)]
    pub lambda_min_m: Option<f64>,
    /// Longest wavelength kept, in m (default per spectrum: German 80, China 200, FRA 300).
    #[arg(long = "lambda-max-m", allow_negative_numbers = true)]
    pub lambda_max_m: Option<f64>,
    /// Synthesis method: cosine (random-phase sum of cosines) or ifft.
    #[arg(long, default_value = "cosine")]
    pub method: String,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct PsdArgs {
    /// Spectrum: german-low, german-high, china-hsr, fra-1 … fra-6.
    #[arg(long)]
    pub spectrum: String,
    /// Only this component: vertical, alignment, cross-level or gauge (default: all four).
    #[arg(long)]
    pub component: Option<String>,
    /// Shortest wavelength, in m (default: the spectrum's band).
    #[arg(long = "lambda-min-m", allow_negative_numbers = true)]
    pub lambda_min_m: Option<f64>,
    /// Longest wavelength, in m (default: the spectrum's band).
    #[arg(long = "lambda-max-m", allow_negative_numbers = true)]
    pub lambda_max_m: Option<f64>,
    /// Number of log-spaced wavenumbers.
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(command: TrackCommand) -> Result<()> {
    match command {
        TrackCommand::Generate(a) => generate(a),
        TrackCommand::Psd(a) => psd(a),
        TrackCommand::Import(a) => import(a),
        TrackCommand::Receptance(a) => super::track_receptance::run(a),
    }
}

/// The band from the spectrum's default, overridden by the user's limits.
fn band_for(spectrum: &Spectrum, min: Option<f64>, max: Option<f64>) -> Result<WavelengthBand> {
    let default = spectrum.default_band();
    Ok(WavelengthBand::new(
        min.unwrap_or(default.lambda_min_m),
        max.unwrap_or(default.lambda_max_m),
    )?)
}

fn generate(a: GenerateArgs) -> Result<()> {
    let spectrum: Spectrum = a.spectrum.parse()?;
    let mut options = SynthesisOptions::new(spectrum, a.length_m, a.dx_m, a.seed);
    options.band = band_for(&spectrum, a.lambda_min_m, a.lambda_max_m)?;
    options.method = a.method.parse::<SynthesisMethod>()?;
    let track = synthesize(&options)?;
    write_atomically(&a.out, |w| Ok(track.write_csv(w)?))?;
    eprintln!(
        "wrote {} samples of {} track ({:.1} m, band {}–{} m, seed {}) to {}",
        track.len(),
        spectrum.name(),
        a.length_m,
        options.band.lambda_min_m,
        options.band.lambda_max_m,
        a.seed,
        a.out.display()
    );
    Ok(())
}

fn import(a: ImportArgs) -> Result<()> {
    let track = track_data::measured::read_measured_csv(&a.input, a.dx_m)?;
    write_atomically(&a.out, |w| Ok(track.write_csv(w)?))?;
    eprintln!(
        "resampled {} to {} samples at dx = {} m, wrote {}",
        a.input.display(),
        track.len(),
        track.dx_m(),
        a.out.display()
    );
    Ok(())
}

fn psd(a: PsdArgs) -> Result<()> {
    let spectrum: Spectrum = a.spectrum.parse()?;
    let components: Vec<Component> = match &a.component {
        Some(c) => vec![c.parse()?],
        None => Component::ALL.to_vec(),
    };
    let band = band_for(&spectrum, a.lambda_min_m, a.lambda_max_m)?;
    if !(2..=MAX_PSD_POINTS).contains(&a.points) {
        anyhow::bail!(
            "invalid --points: got {}, expected 2 to {MAX_PSD_POINTS}",
            a.points
        );
    }
    let k_min = AngularWavenumber::from_wavelength_m(band.lambda_max_m).rad_per_m();
    let k_max = AngularWavenumber::from_wavelength_m(band.lambda_min_m).rad_per_m();
    let ratio = (k_max / k_min).ln();
    write_atomically(&a.out, |w| {
        write!(
            w,
            "wavenumber_rad_per_m,spatial_frequency_per_m,wavelength_m"
        )?;
        for c in &components {
            let stem = c.name().replace('-', "_");
            write!(
                w,
                ",{stem}_psd_m2_per_rad_per_m,{stem}_psd_m2_per_cycle_per_m"
            )?;
        }
        writeln!(w)?;
        for i in 0..a.points {
            let k = AngularWavenumber(k_min * (ratio * i as f64 / (a.points - 1) as f64).exp());
            let f = k.to_spatial_frequency();
            write!(
                w,
                "{:e},{:e},{:e}",
                k.rad_per_m(),
                f.cycles_per_m(),
                k.wavelength_m()
            )?;
            for &c in &components {
                write!(
                    w,
                    ",{:e},{:e}",
                    spectrum.psd(c, k),
                    spectrum.psd_per_cycle(c, f)
                )?;
            }
            writeln!(w)?;
        }
        Ok(())
    })
    .with_context(|| format!("writing the PSD of {}", spectrum.name()))?;
    for &c in &components {
        if !spectrum.is_verified(c) {
            eprintln!(
                "note: the {} {} spectrum formula is from memory and not verified in a source",
                spectrum.name(),
                c.name()
            );
        }
    }
    Ok(())
}
