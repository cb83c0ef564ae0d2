#!/bin/bash
# The checks to run once on a machine with a hardware GPU, in one go (docs/PERFORMANCE.md, "On a
# hardware GPU"): build, the GPU conformance tests, then robot-steps/s against batch size for both
# sensing layouts and for the CPU backend of the same machine. Results go to $OUT (default gpu-check/).
#   docs/gpu-check.sh            # about 5 minutes on an H100 machine, most of it the build
set -uo pipefail
OUT=${OUT:-gpu-check}
mkdir -p "$OUT"
(nvidia-smi -L; nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv) > "$OUT/device.txt" 2>&1
cargo build --release 2>&1 | tail -2
CTF_REQUIRE_GPU=1 timeout 300 cargo test --release --test gpu > "$OUT/tests.txt" 2>&1
echo "gpu tests: exit $?" | tee -a "$OUT/tests.txt"
SIZES=1,16,256,1024,4096,16384,65536
for layout in robot sector; do
  CTF_GPU_SENSE=$layout timeout 120 target/release/ctf bench --backend gpu --games $SIZES --repeats 3 \
    --csv "$OUT/gpu-$layout.csv" --json > "$OUT/gpu-$layout.json" 2> "$OUT/gpu-$layout.err"
  echo "gpu $layout: exit $?"
done
timeout 120 target/release/ctf bench --backend cpu --games 1024,16384 --repeats 1 --csv "$OUT/cpu.csv" --json > "$OUT/cpu.json" 2>&1
echo "cpu: exit $?"
cat "$OUT"/*.csv
