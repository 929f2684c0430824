//! # track-data
//!
//! Everything about the track and the profiles that a rail-vehicle simulation
//! needs, independent of any vehicle or solver:
//!
//! * [`spectra`]: one-sided PSDs of track irregularities (German low/high
//!   interference, Chinese TB/T 3352-2014 ballastless, US FRA classes 1–6), all
//!   returned in SI with typed wavenumbers ([`wavenumber`]);
//! * [`synthesis`]: reproducible random profiles from a spectrum (random-phase
//!   cosine sum or IFFT), band-limited to a wavelength range;
//! * [`irregularity`]: the four standard components and the rail-wise values,
//!   evaluated at any position along the track with first and second
//!   derivatives;
//! * [`measured`]: import of measured irregularities from CSV;
//! * [`welch`]: Welch's PSD estimate, to check synthesized and measured profiles;
//! * [`profile`]: wheel (S1002) and rail (60E1) profiles, inclined rails and
//!   user profiles from CSV, as smooth curves with slope and curvature;
//! * [`spline`]: the C² cubic spline behind profiles and track evaluation;
//! * [`roughness`]: short-wave rail roughness (CNOSSOS-EU 1/3-octave spectra,
//!   random profiles of one rail, the contact filter);
//! * [`defects`]: rail welds and wheel out-of-roundness (polygons, flats);
//! * [`input_file`]: reading an input file with a cap on its size.
//! * [`line`]: the design layout of a line (straights, clothoid and
//!   cubic-parabola transitions, circular curves, cant, grade), from TOML or a
//!   survey CSV.
//!
//! ## Units and signs
//! SI throughout: positions in m, wavenumbers in rad/m ([`AngularWavenumber`])
//! or cycles/m ([`SpatialFrequency`]), PSDs in m² per unit wavenumber. Track
//! irregularities: x along the track, y lateral (positive to the left of the
//! running direction), z vertical (positive up); see [`irregularity`] for the
//! decomposition into rail-wise values.
//!
//! [`AngularWavenumber`]: wavenumber::AngularWavenumber
//! [`SpatialFrequency`]: wavenumber::SpatialFrequency

pub mod defects;
pub mod error;
pub mod input_file;
pub mod irregularity;
pub mod line;
pub mod measured;
pub mod profile;
pub mod roughness;
pub mod spectra;
pub mod spline;
pub mod synthesis;
pub mod table;
pub mod wavenumber;
pub mod welch;

pub use error::{Error, Result};
