#!/bin/bash
# The checks to run once on a machine with a hardware GPU, in one go (docs/PERFORMANCE.md, "On a
# hardware GPU"): which Vulkan driver is there, then `ctf gpu-check` (every adapter, the pinned games
# in every layout against the CPU, robot-steps/s against the CPU), robot-steps/s against batch size for
# the default layout, the GPU conformance tests, then the two other layouts and the CPU backend of the
# same machine. Results go to $OUT (default gpu-check/): device.txt, gpu-check.txt and .json, log.txt,
# tests.txt, four CSVs and bench.json.
#   bash docs/gpu-kit.sh first, on a machine with cargo; then on the GPU machine, with gpu-kit/ beside
#   the checkout: bash docs/gpu-check.sh      # at most BUDGET seconds (default 540)
# Without gpu-kit/ it builds with cargo, where there is one. Every step runs against one deadline, most
# important first, so that a time limit on the whole check still leaves gpu-check's verdicts, the
# default layout's figures and the tests.
set -uo pipefail
OUT=${OUT:-gpu-check}
BUDGET=${BUDGET:-540}
deadline=$((SECONDS + BUDGET))
left() { local l=$((deadline - SECONDS)); [ "$l" -gt "$1" ] && l=$1; [ "$l" -lt 1 ] && l=1; echo "$l"; }
mkdir -p "$OUT"

# The NVIDIA Vulkan driver is libGLX_nvidia.so.0; a container may hold it without the ICD file that
# names it to the Vulkan loader: then write one.
icds=$(ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json 2>/dev/null)
glx=$(timeout 30 find /usr /lib /lib64 /opt /etc \( -name 'libGLX_nvidia.so.0' -o -name 'nvidia_icd*.json' \) 2>/dev/null | head -5)
{
  nvidia-smi -L; nvidia-smi --query-gpu=name,memory.total,clocks.max.sm,driver_version --format=csv
  echo "ICD files: ${icds:-none}"; echo "found: ${glx:-nothing}"
  [ -f gpu-kit/commit ] && echo "kit built from: $(tr '\n' ' ' < gpu-kit/commit)"
} > "$OUT/device.txt" 2>&1
if ! grep -qi nvidia <<< "$icds"; then
  json=$(grep 'nvidia_icd.*json$' <<< "$glx" | head -1)
  lib=$(grep 'libGLX_nvidia.so.0$' <<< "$glx" | head -1)
  if [ -z "$json" ] && [ -n "$lib" ]; then
    json=/tmp/nvidia_icd.json
    printf '{"file_format_version":"1.0.0","ICD":{"library_path":"%s","api_version":"1.3.0"}}\n' "$lib" > "$json"
  fi
  [ -n "$json" ] && export VK_ICD_FILENAMES=$json
  # the driver's other libraries (libnvidia-glvkspirv, …) sit beside it, maybe outside ld.so's paths
  [ -n "$lib" ] && export LD_LIBRARY_PATH=$(dirname "$lib")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  echo "VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-unset}" >> "$OUT/device.txt"
fi

if [ -d gpu-kit ]; then
  export LD_LIBRARY_PATH=$PWD/gpu-kit${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  mkdir -p target/release && cp gpu-kit/ctf target/release/ctf
  # the test binary runs `ctf` at the path it was built with
  baked=$(cat gpu-kit/ctf-path)
  [ -e "$baked" ] || { mkdir -p "$(dirname "$baked")" && ln -s "$PWD/target/release/ctf" "$baked"; }
  tests=(gpu-kit/gpu-tests)
elif command -v cargo > /dev/null; then
  cargo build --release --tests 2>&1 | tail -2
  tests=(cargo test --release --test gpu)
else
  echo "no gpu-kit/ and no cargo here: run docs/gpu-kit.sh on a machine with cargo and copy gpu-kit/ here" | tee -a "$OUT/device.txt"
  exit 2
fi
CTF=target/release/ctf
LOG=$OUT/log.txt

# every adapter, each layout against the CPU, and speed against the CPU: the first thing to know
timeout "$(left 180)" $CTF gpu-check > "$OUT/gpu-check.txt" 2>&1
echo "gpu-check: exit $?" | tee -a "$OUT/gpu-check.txt"
timeout "$(left 180)" $CTF gpu-check --json --no-speed > "$OUT/gpu-check.json" 2>> "$OUT/gpu-check.txt"
# which adapter the GPU backend opens; a software one (lavapipe) means the GPU is not reachable by Vulkan
timeout "$(left 60)" $CTF bench --backend gpu --games 16 --max-steps 10 --repeats 1 > "$LOG" 2>&1
echo "adapter probe: exit $?" >> "$LOG"
grep -q "backend: gpu: .*(\(Vulkan\|Gl\), \(DiscreteGpu\|IntegratedGpu\)" "$LOG" || echo "NO HARDWARE ADAPTER: the GPU figures below are not the GPU's" | tee -a "$LOG"

SIZES=${SIZES:-1,16,256,1024,4096,16384,65536}
bench_gpu() { # sensing layout, lookup layout, seconds at most
  echo "== gpu $1 $2" >> "$LOG"
  CTF_GPU_SENSE=$1 CTF_GPU_LOOKUP=$2 timeout "$(left "$3")" $CTF bench --backend gpu --games $SIZES --repeats 3 \
    --csv "$OUT/gpu-$1-$2.csv" --json >> "$OUT/bench.json" 2>> "$LOG"
  echo "gpu $1 $2: exit $?" | tee -a "$LOG"
}
# the hardware default: sensing inside `think`, lookups in storage buffers
bench_gpu robot storage 120
CTF_REQUIRE_GPU=1 timeout "$(left 240)" "${tests[@]}" > "$OUT/tests.txt" 2>&1
echo "gpu tests: exit $?" | tee -a "$OUT/tests.txt"
# lookups in uniform buffers (the software default, which divergent reads may serialise on a GPU), and
# sensing per (robot, sector)
bench_gpu robot uniform 90
bench_gpu sector storage 90
echo "== cpu" >> "$LOG"
timeout "$(left 90)" $CTF bench --backend cpu --games 1024,16384 --repeats 1 --csv "$OUT/cpu.csv" --json >> "$OUT/bench.json" 2>> "$LOG"
echo "cpu: exit $?" | tee -a "$LOG"
cat "$OUT/gpu-check.txt" "$LOG" "$OUT"/*.csv
