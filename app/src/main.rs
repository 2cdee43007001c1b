//! `rehab`: the rehabilitation app (see `rehab_app::cli`).

fn main() -> anyhow::Result<()> {
    rehab_app::cli::main()
}
