//! # railtwin
//!
//! The command-line program's library half, a thin layer over the `twin`
//! crate (the closed loop): the subcommands ([`cli`]), the HTML report of a
//! run folder with its plots ([`report`]), the teaching demos ([`demos`]) and
//! how the process ends on signals, closed pipes and panics ([`process`]); the
//! memory budget of the big commands ([`memory_budget`]).
//! The physics lives in the workspace crates `track-data`, `vehicle-models`,
//! `sim` and `inverse`.

pub mod cli;
pub mod demos;
pub mod memory_budget;
pub mod process;
pub mod progress_bar;
pub mod report;
pub mod streamed_run;
pub mod sweep;
