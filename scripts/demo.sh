#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds radcal and runs the main job on the bundled default:
# an 8-minute simulated handheld recording (TI CAN-FD radar log, camera poses of unknown scale)
# whose radar mounting is knocked by 2 deg and 5 cm after 4 minutes is replayed through radcald,
# the on-vehicle service, with no initial calibration. It prints the calibration timeline (when
# radcald calibrated, when it saw the drift, what it adopted) next to the simulator's truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target radcal radcald
bin=build/release
out=build/demo
rm -rf "$out/state"
"$bin/tools/radcal/radcal" simulate --profile handheld --seed 2 --duration 480 \
  --knock-at 240 --knock-deg 2 --knock-m 0.05 --out "$out" >/dev/null
echo "radcald: replaying $out/radar_canfd.log and $out/camera_tum.txt (8 min, knock at 4 min)"
"$bin/daemon/radcald" --replay-radar "$out/radar_canfd.log" \
  --replay-camera-poses "$out/camera_tum.txt" --state-dir "$out/state" --quiet
echo
echo "calibration timeline, errors against the simulator's truth (the knocked mounting after 240 s):"
"$bin/tools/radcal/radcal" timeline --state-dir "$out/state" --reference "$out/truth.json"
