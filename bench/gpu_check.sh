#!/usr/bin/env bash
# The prepared GPU check (issue 19): one script, about 10 minutes on one H100, writing gpu_check.json and
# gpu_check.md into OUT (default: $OUT when set, as on the device machine, else ./gpu-check).
#
#   bash bench/gpu_check.sh [OUT]          # on a GPU machine
#   GPU_CHECK_SMOKE=1 bash bench/gpu_check.sh /tmp/gpu-smoke   # tiny sizes on the CPU: checks the script itself
#
# Steps (each records its time or its error; a step that does not fit in the remaining budget is skipped and
# says so): the bunny at the paper preset (fit time, CD at 256^3 against the closed scan); the Gram at N = 10^7;
# a cold and a warm edit; `study compare ear-models` at the paper's training steps if the time allows, else one
# model; random slider moves through the narrow-band mesher at 256^3 (band mat-vec on the device).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-${OUT:-gpu-check}}"
mkdir -p "$out"
export PYTHONPATH="$PWD/src${PYTHONPATH:+:$PYTHONPATH}"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$out/nvidia-smi.txt" 2>&1 || true
args=(--out "$out")
if [ "${GPU_CHECK_SMOKE:-0}" = 1 ]; then args+=(--smoke); fi
python bench/gpu_check.py "${args[@]}"
