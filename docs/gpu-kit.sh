#!/bin/bash
# Build on a machine with Rust (no GPU needed) what docs/gpu-check.sh needs on a GPU machine that has no
# Rust toolchain and no network: the release `ctf`, the GPU test binary and the Vulkan loader, stripped
# of debug information, in gpu-kit/ (ignored by git; about 25 MB). Then copy gpu-kit/ beside the checkout
# on the GPU machine and run `bash docs/gpu-check.sh` there.
#   bash docs/gpu-kit.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
tests=$(cargo test --release --test gpu --no-run 2>&1 | grep -o 'target/release/deps/gpu-[0-9a-f]*' | tail -1)
[ -n "$tests" ] || { echo "gpu-kit: cannot find the GPU test binary" >&2; exit 1; }
loader=$(ldconfig -p | grep -o '/[^ ]*/libvulkan.so.1$' | head -1)
[ -n "$loader" ] || { echo "gpu-kit: no libvulkan.so.1 here (apt-get install libvulkan1)" >&2; exit 1; }
rm -rf gpu-kit && mkdir gpu-kit
objcopy --strip-debug target/release/ctf gpu-kit/ctf
objcopy --strip-debug "$tests" gpu-kit/gpu-tests
cp -L "$loader" gpu-kit/libvulkan.so.1
# the test binary runs `ctf` at the path it was built with (env!("CARGO_BIN_EXE_ctf"))
echo "$PWD/target/release/ctf" > gpu-kit/ctf-path
# which commit the figures will belong to ("dirty" where the tree had uncommitted changes)
{ git rev-parse HEAD; git diff --quiet HEAD || echo dirty; } > gpu-kit/commit 2>/dev/null || true
du -sh gpu-kit
