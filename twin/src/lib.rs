//! # twin
//!
//! The closed-loop pipeline as a library: simulate → sensor noise → identify → score,
//! in memory (the run folder's files only when asked for).
//!
//! ```
//! use twin::closed_loop::{ClosedLoopSettings, run_in_memory};
//! use twin::identify::IdentifySettings;
//! let mut scenario = sim::scenario::Scenario::default_scenario();
//! scenario.duration_s = 0.5;
//! let d = IdentifySettings::default_for(vehicle_models::DofSet::Paper27);
//! let case = twin::cases::Case::parse("default", d.dofs, d.sensors, d.method).unwrap();
//! let s = ClosedLoopSettings { case, scenario_name: "default".into(), scenario, noise_pct: 5.0, seed: 1 };
//! let o = run_in_memory(&s).unwrap();
//! let q1 = o.scores.channels.iter().find(|c| c.name == "Q_w1L_N").unwrap();
//! assert!(q1.gamma > 0.5, "γ of Q_w1L {}", q1.gamma);
//! ```
//!
//! Modules:
//!
//! * [`records`] — in-memory sensor and force records (names, units, sample interval, samples);
//! * [`run_folder`] — the run folder's files (writing the simulator's output,
//!   reading sensor/truth tables and the manifest with located errors);
//! * [`identify`] — force identification with the linear twin (deviation form,
//!   weights, λ choice, end-effect trimming, identifiability);
//! * [`linearization`] — statistical linearization of nonlinear dampers for the twin;
//! * [`force_prior`] — the autoregressive force prior and its cross-validated weight;
//! * [`results`] — `identified.csv`, `reconstructed.csv`, `lcurve.csv`, scores;
//! * [`scoring`] — γ, NRMSE, peaks, Y/Q and ΔQ/Q₀;
//! * [`band_limit`] — the zero-phase band limit a case may score with;
//! * [`field`] — measured records in: channel map, timestamps, units, orientation, AC coupling, spikes;
//! * [`closed_loop`] — the whole loop;
//! * [`cases`] — `default`, `lab`, `highspeed`;
//! * [`inverse_model`] — the vehicle's state space as the inverse solver's model;
//! * [`output`] — atomic file writing;
//! * [`temp_files`] — the live temporary files a signal handler removes.

pub mod band_limit;
pub mod cases;
pub mod closed_loop;
pub mod field;
pub mod force_prior;
pub mod identify;
pub mod inverse_model;
pub mod ladder;
pub mod linearization;
pub mod output;
pub mod provenance;
pub mod records;
pub mod results;
pub mod run_folder;
pub mod scoring;
pub mod temp_files;
