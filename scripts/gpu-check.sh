#!/usr/bin/env bash
# GPU check: builds the GPU tests and benchmark, runs them, and writes the results to OUTDIR.
# Meant for a machine with an NVIDIA GPU (EGL_EXT_platform_device); on Mesa it runs on
# llvmpipe as a smoke test. No network. Under 5 minutes on a 16-core machine.
#
#   scripts/gpu-check.sh OUTDIR [BUILD_DIR]      (BUILD_DIR default: build-gpu-check in the source tree)
#
# OUTDIR gets: version.txt, gpu.json (envmap info --gpu), tests.txt/tests.json (GPU tests),
# bench.txt/bench.json (GPU and CPU conversion, same run), nvidia-smi.txt if present, and
# summary.txt. Exit status: 0 if the GPU context was made and every GPU test passed.
set -euo pipefail

if [[ $# -lt 1 ]]; then
    echo "usage: $0 OUTDIR [BUILD_DIR]" >&2
    exit 2
fi
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$1"
out="$(cd "$1" && pwd)"
build="${2:-$src/build-gpu-check}"
jobs="$(nproc 2>/dev/null || echo 4)"
start=$SECONDS

step() { echo "== $* ($((SECONDS - start)) s)" | tee -a "$out/summary.txt"; }
: > "$out/summary.txt"

step "configure $build"
timeout 120 cmake -B "$build" -DCMAKE_BUILD_TYPE=Release -DENVMAP_WITH_GL=ON "$src" > "$out/configure.log" 2>&1
grep -E "back-ends" "$out/configure.log" | tee -a "$out/summary.txt" || true

step "build envmap_cli envmap_tests envmap_bench (-j$jobs)"
timeout 240 cmake --build "$build" -j"$jobs" --target envmap_cli envmap_tests envmap_bench > "$out/build.log" 2>&1

if command -v nvidia-smi > /dev/null 2>&1; then
    nvidia-smi > "$out/nvidia-smi.txt" 2>&1 || true
fi

step "GPU description"
"$build/bin/envmap" --version > "$out/version.txt" 2>&1 || true
status=0
"$build/bin/envmap" info --gpu --json > "$out/gpu.json" 2>&1 || status=$?
cat "$out/version.txt" >> "$out/summary.txt"
if [[ $status -ne 0 ]]; then
    echo "no GPU context (envmap info --gpu exit $status): see $out/gpu.json" | tee -a "$out/summary.txt"
fi

step "GPU tests"
tests=0
timeout 120 "$build/bin/envmap_tests" --gtest_filter='Gpu*:*GpuMapping*:IblGpu*' \
    --gtest_output="json:$out/tests.json" > "$out/tests.txt" 2>&1 || tests=$?
grep -E "^\[ gpu \]|texels differ|GPU vs CPU relative RMSE|seamless cube map|PASSED|FAILED|SKIPPED" "$out/tests.txt" | tee -a "$out/summary.txt" || true

step "GPU and CPU conversion benchmark"
timeout 150 "$build/bin/envmap_bench" --benchmark_filter='BM_Convert(Gpu|Cpu)/' \
    --benchmark_out="$out/bench.json" --benchmark_out_format=json > "$out/bench.txt" 2>&1 || true
grep -E "^BM_" "$out/bench.txt" | tee -a "$out/summary.txt" || true

step "GPU and CPU specular prefilter (envmap ibl --size 128)"
for device in gpu cpu; do
    timeout 60 "$build/bin/envmap" ibl "$src/data/forest.exr" --specular "$out/specular-$device.ktx2" --size 128 \
        --device "$device" --json --quiet > "$out/ibl-$device.json" 2>&1 || true
    echo "ibl --device $device: $(grep -oE '"specular": [0-9][0-9.e-]*' "$out/ibl-$device.json" | head -1)" | tee -a "$out/summary.txt"
done

step "done"
if [[ $status -ne 0 || $tests -ne 0 ]]; then exit 1; fi
