#!/usr/bin/env bash
# The paper's experiment with this program (README, "Reproducing the paper"): four populations with the
# paper method (--method paper) — two incremental, two all-in-one, seeds 1 and 2, population 400 — then each population's
# champion (champion.json: its validation pick in world 07) against the knowledge-based controller on the
# same 240 starts in the evaluation world.
# Usage: docs/reproduce.sh [OUT]   (default runs/reproduction; about 35 minutes on 2 cores)
set -euo pipefail
out=${1:-runs/reproduction}
ctf=${CTF:-target/release/ctf}
[ -x "$ctf" ] || cargo build --release
for mode in incremental all-in-one; do
  for seed in 1 2; do
    if [ -f "$out/$mode-$seed/checkpoint.json" ]; then resume=--resume; else resume=; fi
    "$ctf" evolve --method paper --pop 400 --generations 300 --mode "$mode" --seed "$seed" --out "$out/$mode-$seed" $resume
  done
done
"$ctf" tournament \
  --controller "$out/incremental-1/champion.json" "$out/incremental-2/champion.json" "$out/all-in-one-1/champion.json" "$out/all-in-one-2/champion.json" \
  --plot "$out/tournament.png" --json > "$out/tournament.json"
"$ctf" tournament \
  --controller "$out/incremental-1/champion.json" "$out/incremental-2/champion.json" "$out/all-in-one-1/champion.json" "$out/all-in-one-2/champion.json"
