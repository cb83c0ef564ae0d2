#!/usr/bin/env bash
# Compare two builds' GPU backends (or one build's GPU and CPU backends) on this machine without its
# drift: both run at once, one thread each (LP_NUM_THREADS=1 / --threads 1), each pinned to its own
# core, the cores swapped every round; prints the per-round ratios B/A and their median.
# (docs/PERFORMANCE.md: ratios spread about ±2 % this way, ±15 % alternating.)
#
#   bash docs/bench-pinned.sh ROUNDS OLD_CTF NEW_CTF     # NEW's GPU path / OLD's
#   bash docs/bench-pinned.sh ROUNDS CTF cpu             # CTF's GPU path / its CPU backend (A = CPU)
#   bash docs/bench-pinned.sh ROUNDS OLD_CTF NEW_CTF cpu # NEW's CPU backend / OLD's
set -euo pipefail
rounds=$1 a=$2 b=$3 which=${4:-gpu}
args=(bench --games 500 --max-steps 300 --repeats 2)
rate() { grep -o "[0-9.]* M robot" | cut -d' ' -f1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  if (( r % 2 )); then ca=0 cb=1; else ca=1 cb=0; fi
  if [ "$which" = cpu ]; then
    taskset -c $ca "$a" "${args[@]}" --backend cpu --threads 1 2>/dev/null | rate > "$tmp/a" &
    taskset -c $cb "$b" "${args[@]}" --backend cpu --threads 1 2>/dev/null | rate > "$tmp/b" &
  elif [ "$b" = cpu ]; then
    taskset -c $ca "$a" "${args[@]}" --backend cpu --threads 1 2>/dev/null | rate > "$tmp/a" &
    LP_NUM_THREADS=1 taskset -c $cb "$a" "${args[@]}" --backend gpu 2>/dev/null | rate > "$tmp/b" &
  else
    LP_NUM_THREADS=1 taskset -c $ca "$a" "${args[@]}" --backend gpu 2>/dev/null | rate > "$tmp/a" &
    LP_NUM_THREADS=1 taskset -c $cb "$b" "${args[@]}" --backend gpu 2>/dev/null | rate > "$tmp/b" &
  fi
  wait
  echo "$(cat "$tmp/a") $(cat "$tmp/b")" >> "$tmp/rounds"
done
python3 - "$tmp/rounds" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
ratios = [b / a for a, b in rows]
print("A:", " ".join("%.3f" % a for a, _ in rows), " B:", " ".join("%.3f" % b for _, b in rows))
print("B/A per round:", " ".join("%.3f" % x for x in ratios))
print("B/A median %.3f, B faster in %d of %d" % (statistics.median(ratios), sum(x > 1 for x in ratios), len(ratios)))
PY
