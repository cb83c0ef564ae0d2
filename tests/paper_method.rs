//! `evolve.method = "paper"` is the paper's whole pipeline as it was before coevolution's options
//! existed: one reciprocal pair against one random peer, Table 1, truncation selection, the champion
//! validated against kb, the original CSV columns. A small run's files are pinned here, so that no later
//! change to evolution alters it by accident.

use ctf_evo::fixed::{fnv1a, FNV_OFFSET};
use std::path::PathBuf;
use std::process::Command;

fn run(mode: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ctf-paper-pin-{}-{mode}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    let o = Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args([
            "evolve",
            "--method",
            "paper",
            "--mode",
            mode,
            "--pop",
            "12",
            "--generations",
            "6",
            "--max-steps",
            "200",
        ])
        .args(["--champion-games", "8", "--quiet", "--backend", "cpu", "--out", d.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    d
}

/// FNV-1a of a file, with the wall-clock `seconds` column cut from a CSV.
fn digest(d: &std::path::Path, file: &str) -> u64 {
    let bytes = std::fs::read(d.join(file)).unwrap();
    if file.ends_with(".csv") {
        let text = String::from_utf8(bytes).unwrap();
        let cut: String = text.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n").collect();
        return fnv1a(cut.as_bytes(), FNV_OFFSET);
    }
    fnv1a(&bytes, FNV_OFFSET)
}

#[test]
fn a_small_paper_run_gives_its_pinned_files() {
    let mut all = Vec::new();
    for (mode, want) in [
        ("incremental", [0xcf11384d7b8a0f28, 0x37ac3b9022bcc81a, 0x37ac3b9022bcc81a]),
        ("all-in-one", [0x10ccf8b3dc30aafb, 0xd09e93186673094c, 0x609f6e57b22da2ce]),
    ] {
        let d = run(mode);
        let got = [digest(&d, "generations.csv"), digest(&d, "best.json"), digest(&d, "champion.json")];
        let header = std::fs::read_to_string(d.join("generations.csv")).unwrap();
        assert_eq!(
            header.lines().next(),
            Some("generation,world,best,mean,worst,wins,draws,games,seconds"),
            "the paper's columns"
        );
        let runj: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
        assert_eq!(runj["champion"]["world"], "07-maze", "the champion validated against kb in 07-maze");
        std::fs::remove_dir_all(&d).ok();
        all.push((mode, got, want));
    }
    for (mode, got, want) in all {
        assert_eq!(got, want, "{mode}: {got:#x?}");
    }
}
