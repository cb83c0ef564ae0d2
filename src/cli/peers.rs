//! `ctf bench --peers`: the side-by-side benchmark. ctf-evo's figures on the peers' workloads
//! (`ctf_evo::bench::peers`), then the peers themselves on the same files — neat-python's
//! `RecurrentNetwork` (benches/peers/neat-python/run.sh, which makes its virtual environment) and
//! parry2d's `cast_ray` (benches/peers/parry2d, built by cargo into target/peers) — and the six ratios:
//! ctf-evo's fastest path over the peer, per network and per maze.

use anyhow::{bail, Context, Result};
use ctf_evo::bench::peers::{read_and_run, Figure};
use std::path::Path;
use std::process::Command;

/// A peer's figure: its workload (the parenthesised part of `NAME (WORKLOAD): VALUE`) and its value.
#[derive(Debug, Clone, serde::Serialize)]
struct PeerFigure {
    peer: &'static str,
    workload: String,
    per_s: f64,
}

/// Run a peer's program and read its figures: every line `... (WORKLOAD): VALUE` (lines starting
/// with `#` are context, shown on stderr).
fn run_peer(peer: &'static str, cmd: &mut Command) -> Result<Vec<PeerFigure>> {
    eprintln!("running {peer} ...");
    let out = cmd.output().with_context(|| format!("cannot run {peer}'s benchmark ({cmd:?})"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!("{peer}'s benchmark failed ({}):\n{text}{}", out.status, String::from_utf8_lossy(&out.stderr));
    }
    let mut figures = Vec::new();
    for line in text.lines() {
        if let Some(context) = line.strip_prefix('#') {
            eprintln!("  {}", context.trim());
            continue;
        }
        let parsed = line.rsplit_once(": ").and_then(|(name, value)| {
            let workload = name.rsplit_once('(')?.1.strip_suffix(')')?;
            Some(PeerFigure { peer, workload: workload.to_string(), per_s: value.trim().parse().ok()? })
        });
        figures.push(parsed.with_context(|| format!("{peer}: not a figure line: {line:?}"))?);
    }
    Ok(figures)
}

/// ctf-evo's fastest figure (per second) on each workload the peers measured, and the ratio.
fn ratios(ours: &[Figure], peers: &[PeerFigure]) -> Result<Vec<serde_json::Value>> {
    peers
        .iter()
        .map(|p| {
            let best = ours
                .iter()
                .filter(|f| f.workload == p.workload)
                .max_by(|a, b| a.value.total_cmp(&b.value))
                .with_context(|| format!("ctf-evo has no figure for {}'s workload {:?}", p.peer, p.workload))?;
            let per_s = best.value * 1e6;
            Ok(serde_json::json!({
                "workload": p.workload, "peer": p.peer, "peer_per_s": p.per_s,
                "ctf_evo": best.name, "ctf_evo_per_s": per_s, "ratio": per_s / p.per_s,
            }))
        })
        .collect()
}

pub fn cmd_peers(dir: &Path, json: bool) -> Result<()> {
    if !dir.join("nets").is_dir() || !dir.join("mazes").is_dir() {
        bail!("{}: not a peers' folder (it needs nets/ and mazes/, as benches/peers has)", dir.display());
    }
    let ours = read_and_run(dir)?;
    if !json {
        for f in &ours {
            println!("{}: {:.3} {}", f.name, f.value, f.unit);
        }
    }
    let mut peers = run_peer("neat-python", Command::new("bash").arg(dir.join("neat-python/run.sh")))?;
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/peers");
    let manifest = dir.join("parry2d/Cargo.toml");
    peers.extend(run_peer(
        "parry2d",
        Command::new("cargo")
            .args(["run", "--release", "--locked", "--quiet", "--manifest-path"])
            .arg(&manifest)
            .env("CARGO_TARGET_DIR", &target),
    )?);
    let ratios = ratios(&ours, &peers)?;
    if json {
        let out = serde_json::json!({ "ctf_evo": ours, "peers": peers, "ratios": ratios });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!("\n{:<16} {:>14} {:>14} {:>8}  ctf-evo's path", "workload", "ctf-evo /s", "peer /s", "ratio");
    for r in &ratios {
        let name = r["ctf_evo"].as_str().unwrap_or_default();
        println!(
            "{:<16} {:>14.0} {:>14.0} {:>7.1}x  {} against {}",
            r["workload"].as_str().unwrap_or_default(),
            r["ctf_evo_per_s"].as_f64().unwrap_or(0.0),
            r["peer_per_s"].as_f64().unwrap_or(0.0),
            r["ratio"].as_f64().unwrap_or(0.0),
            name.rsplit_once(", ").map_or(name, |(_, path)| path),
            r["peer"].as_str().unwrap_or_default()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(workload: &str, name: &str, value: f64) -> Figure {
        Figure { workload: workload.into(), name: name.into(), value, unit: "M rays/s" }
    }

    #[test]
    fn a_peers_figures_are_read_from_its_lines_and_divided_into_the_fastest_path() {
        let script = "echo '# context'; echo 'parry2d rays/s (open): 4000000'; echo 'parry2d rays/s (maze): 2000000'";
        let peers = run_peer("parry2d", Command::new("sh").args(["-c", script])).unwrap();
        assert_eq!(peers.len(), 2);
        assert_eq!((peers[0].workload.as_str(), peers[0].per_s), ("open", 4e6));
        let ours = [
            figure("open", "open, scalar", 20.0),
            figure("open", "open, avx2", 60.0),
            figure("maze", "maze, scalar", 80.0),
        ];
        let r = ratios(&ours, &peers).unwrap();
        assert_eq!((r[0]["ratio"].as_f64(), r[0]["ctf_evo"].as_str()), (Some(15.0), Some("open, avx2")));
        assert_eq!(r[1]["ratio"].as_f64(), Some(40.0));
        // a workload ctf-evo did not measure, a line that is no figure, a failing peer: errors
        let rooms = [PeerFigure { peer: "parry2d", workload: "rooms".into(), per_s: 1.0 }];
        assert!(ratios(&ours, &rooms).unwrap_err().to_string().contains("\"rooms\""));
        let bad = run_peer("parry2d", Command::new("sh").args(["-c", "echo 'no figure here'"])).unwrap_err();
        assert!(bad.to_string().contains("not a figure line"), "{bad}");
        assert!(run_peer("parry2d", Command::new("sh").args(["-c", "exit 3"])).is_err());
    }
}
