//! `rehab`: the rehabilitation app (see `rehab_app::cli`).

fn main() -> anyhow::Result<()> {
    // Before any thread: zenoh's runtimes as a station runs them (inherited by the embedded device).
    rehab_device::zenoh_config::use_station_zenoh_runtime()?;
    rehab_app::cli::main()
}
