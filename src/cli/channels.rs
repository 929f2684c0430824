//! `railtwin channels template`: a channel map (`channels.toml`) to edit for
//! `railtwin identify --data`: one entry per accelerometer axis of the chosen
//! sensors that the twin of the DOF set has (`twin::field::channel_map`).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use vehicle_models::DofSet;

use twin::field::channel_map::{ChannelMap, template};
use twin::identify::{SensorList, build_twin, resolve_sensor_axes};
use twin::output::write_atomically;

#[derive(Debug, Subcommand)]
pub enum ChannelsCommand {
    /// Write a channels.toml to edit: one [[channel]] per sensor axis of the twin.
    Template(TemplateArgs),
}

/// Options of `railtwin channels template`.
#[derive(Debug, Args)]
pub struct TemplateArgs {
    /// Vehicle (built-in name or TOML file).
    #[arg(long, default_value = "crh380a")]
    pub vehicle: String,
    /// Sensors: groups (axlebox, bogie, bogie_end, carbody) or sensor names, optionally with axes.
    #[arg(long, default_value = "axlebox,bogie,carbody")]
    pub sensors: SensorList,
    /// DOF set of the twin (its outputs decide which axes are listed).
    #[arg(long, default_value = "paper27", value_parser = super::dofs_parser())]
    pub dofs: DofSet,
    /// Output file (default: standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(c: ChannelsCommand) -> Result<()> {
    let ChannelsCommand::Template(a) = c;
    let vehicle = vehicle_models::builtin::load(&a.vehicle)
        .with_context(|| format!("vehicle {:?}", a.vehicle))?;
    let wanted = resolve_sensor_axes(&a.sensors, &vehicle)?;
    let (_, kept) = build_twin(&vehicle, a.dofs, &wanted)?;
    let text = template(&a.vehicle, &vehicle, &kept);
    // the template must read back as a valid map
    let here = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("channels.toml"));
    ChannelMap::from_toml_str(&text, &here).context("the written template")?;
    match &a.out {
        Some(p) => write_atomically(p, |w| {
            w.write_all(text.as_bytes())?;
            Ok(())
        })?,
        None => print!("{text}"),
    }
    Ok(())
}
