#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds radcal and runs the main job on the bundled default:
# a simulated handheld recording (radar detections as CSV and CAN-FD, camera poses of unknown
# scale) is calibrated with no initial guess, and the recovered extrinsic, time offset and scale
# are printed next to the simulator's truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target radcal
radcal=build/release/tools/radcal/radcal
out=build/demo
"$radcal" simulate --profile handheld --seed 1 --duration 30 --out "$out"
echo
"$radcal" calibrate --radar "$out/radar_canfd.log" --camera-poses "$out/camera_tum.txt" \
  --reference "$out/truth.json" --out "$out/result.json"
