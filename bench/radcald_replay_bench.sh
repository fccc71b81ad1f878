#!/usr/bin/env bash
# The replay benchmark of radcald: how much faster than real time a recording is replayed at speed
# `max` (camera poses as input, recalibrating as often as the monitor allows), how much CPU that
# takes, and whether the resident memory stays flat over a long recording.
#
#   bench/radcald_replay_bench.sh [MINUTES] [BUILD]    default: 60 minutes, build/release
#
# It simulates a handheld recording of MINUTES (TI CAN-FD candump log, unscaled camera poses), then
# replays it through radcald while sampling its resident set size and CPU time every second from
# /proc. Prints the data span over the wall time (the speed factor), the CPU time, and the RSS at
# every tenth of the run with the peak. Run it on a quiet machine: the calibration worker runs at
# a lower priority (daemon.worker_nice), and a replay at max waits for its solves, so any other
# load on the cores slows the replay far more than it slows the daemon's own work.
set -euo pipefail
cd "$(dirname "$0")/.."
minutes="${1:-60}"
build="${2:-build/release}"
radcal="$build/tools/radcal/radcal"
radcald="$build/daemon/radcald"
for binary in "$radcal" "$radcald"; do
  [ -x "$binary" ] || { echo "missing $binary: build the radcal and radcald targets" >&2; exit 1; }
done

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
duration_s=$((minutes * 60))
echo "simulating ${minutes} min of handheld motion into $work" >&2
"$radcal" simulate --profile handheld --seed 7 --duration "$duration_s" --out "$work/rec" >/dev/null

rss_log="$work/rss.txt"
ticks_per_s=$(getconf CLK_TCK)
start_ns=$(date +%s%N)
"$radcald" --replay-radar "$work/rec/radar_canfd.log" \
  --replay-camera-poses "$work/rec/camera_tum.txt" --state-dir "$work/state" --quiet \
  2>"$work/radcald.log" &
pid=$!
cpu_ticks=0
# Once a second: the resident set (VmRSS, kB) and the CPU time so far (utime + stime of every
# thread, fields 14 and 15 of /proc/PID/stat); the last sample before the exit stands for the run.
while kill -0 "$pid" 2>/dev/null; do
  awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null >>"$rss_log" || true
  ticks=$(awk '{ print $14 + $15 }' "/proc/$pid/stat" 2>/dev/null || echo "$cpu_ticks")
  cpu_ticks=${ticks:-$cpu_ticks}
  sleep 1
done
wait "$pid"
end_ns=$(date +%s%N)
wall=$(awk -v a="$start_ns" -v b="$end_ns" 'BEGIN { printf "%.2f", (b - a) / 1e9 }')
cpu=$(awk -v t="$cpu_ticks" -v hz="$ticks_per_s" 'BEGIN { printf "%.2f", t / hz }')
events=$(cat "$work"/state/*/history.jsonl 2>/dev/null | wc -l)
accepted=$(cat "$work"/state/*/history.jsonl 2>/dev/null | grep -c '"calibration_accepted"' || true)
awk -v wall="$wall" -v cpu="$cpu" -v span="$duration_s" \
    -v events="$events" -v accepted="$accepted" '
  { rss[NR] = $1; if ($1 > peak) peak = $1 }
  END {
    printf "recording          %d s of data\n", span
    printf "wall time          %.1f s  (%.0fx real time)\n", wall, span / wall
    printf "cpu time           %.1f s user + system, all threads (%.0f%% of one core)\n",
           cpu, 100 * cpu / wall
    printf "history            %d events, %d windows accepted\n", events, accepted
    printf "rss [MB] by tenths of the run:"
    for (i = 1; i <= 10; ++i) {
      k = int(NR * i / 10); if (k < 1) k = 1
      printf " %.0f", rss[k] / 1024
    }
    printf "\nrss peak           %.0f MB\n", peak / 1024
    # Flat: the peak of the second half against the peak of the first.
    for (i = 1; i <= NR; ++i) {
      if (i <= NR / 2) { if (rss[i] > first) first = rss[i] } else { if (rss[i] > second) second = rss[i] }
    }
    if (first > 0) printf "rss second half    %+.1f %% against the first half\n", 100 * (second - first) / first
  }' "$rss_log"
