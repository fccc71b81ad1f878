#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds radcal and runs the main job on the bundled default:
# a simulated handheld scenario whose summary (ground truth and data counts) is printed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target radcal
out=build/demo
build/release/tools/radcal/radcal simulate --profile handheld --seed 1 --duration 30 --out "$out"
