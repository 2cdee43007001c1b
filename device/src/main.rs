//! `rehab-device`: the process that owns a rehabilitation robot (here: a simulated one) and
//! serves it over zenoh. See `docs/protocol.md` for the keys and messages.

use clap::Parser;
use rehab_device::cli::{AFTER_HELP, DeviceArgs, run};

/// Runs a rehabilitation robot (simulated) and serves it over zenoh.
#[derive(Debug, Parser)]
#[command(version, about, after_help = AFTER_HELP)]
struct Args {
    #[command(flatten)]
    device: DeviceArgs,
}

fn main() -> anyhow::Result<()> {
    // Before any thread: zenoh's runtimes as a station runs them.
    rehab_device::zenoh_config::use_station_zenoh_runtime()?;
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,zenoh=warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    run(&Args::parse().device)
}
