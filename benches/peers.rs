//! `cargo bench --bench peers`: the peers' workloads run by ctf-evo ([`ctf_evo::bench::peers`]), one
//! thread, in the test build (its arithmetic checked: `ctf bench --peers` measures the build users
//! run, and the peers beside it). `CTF_PEERS` names the peers' folder (default `benches/peers`).
//! Prints `NAME: VALUE UNIT`.

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    // `cargo bench` passes --bench; built by `cargo test --benches` it would run nothing
    if !std::env::args().any(|a| a == "--bench") {
        return Ok(());
    }
    let dir =
        std::env::var_os("CTF_PEERS").map_or_else(|| PathBuf::from(ctf_evo::bench::peers::PEERS_DIR), PathBuf::from);
    for f in ctf_evo::bench::peers::read_and_run(&dir)? {
        println!("{}: {:.3} {}", f.name, f.value, f.unit);
    }
    Ok(())
}
