#!/bin/bash
# The checks to run once on a machine with a hardware GPU, in one go (docs/PERFORMANCE.md, "On a
# hardware GPU"): build, the GPU conformance tests, then robot-steps/s against batch size for three
# layouts and for the CPU backend of the same machine. Results go to $OUT (default gpu-check/).
#   docs/gpu-check.sh            # about 5 minutes on an H100 machine, most of it the build
set -uo pipefail
OUT=${OUT:-gpu-check}
mkdir -p "$OUT"
(nvidia-smi -L; nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv) > "$OUT/device.txt" 2>&1
cargo build --release 2>&1 | tail -2
CTF_REQUIRE_GPU=1 timeout 300 cargo test --release --test gpu > "$OUT/tests.txt" 2>&1
echo "gpu tests: exit $?" | tee -a "$OUT/tests.txt"
SIZES=1,16,256,1024,4096,16384,65536
# sensing layout / lookup layout: the hardware default (robot, storage), lookups in uniform buffers
# (the software default, which divergent reads may serialise on a GPU), and sensing per sector
for v in robot/storage robot/uniform sector/storage; do
  layout=${v%/*}; lookup=${v#*/}
  CTF_GPU_SENSE=$layout CTF_GPU_LOOKUP=$lookup timeout 120 target/release/ctf bench --backend gpu --games $SIZES --repeats 3 \
    --csv "$OUT/gpu-$layout-$lookup.csv" --json > "$OUT/gpu-$layout-$lookup.json" 2> "$OUT/gpu-$layout-$lookup.err"
  echo "gpu $layout $lookup: exit $?"
done
timeout 120 target/release/ctf bench --backend cpu --games 1024,16384 --repeats 1 --csv "$OUT/cpu.csv" --json > "$OUT/cpu.json" 2>&1
echo "cpu: exit $?"
cat "$OUT"/*.csv
