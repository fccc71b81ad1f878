#!/usr/bin/env bash
# Runs every libFuzzer target (clang, ASan + UBSan) for a while on its seeds: the real captures
# (RADCAL_TEST_DATA, default ../shared/data beside the source tree) and seeds made from them when
# the captures are there, the small seed files the build writes always; without the captures a
# target starts from its own seeds or an empty corpus.
#   scripts/fuzz.sh            30 s per target (the CI smoke run uses this)
#   scripts/fuzz.sh 3600       an hour per target; crashes land in build/fuzz/artifacts/
# Environment: RADCAL_TEST_DATA=DIR, RADCAL_REQUIRE_TEST_DATA=ON (as for scripts/test.sh).
# The corpus grows in build/fuzz/corpus/<target>/ and is reused by the next run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
scripts/install-deps.sh
configure=(-DRADCAL_REQUIRE_TEST_DATA="${RADCAL_REQUIRE_TEST_DATA:-OFF}")
if [ -n "${RADCAL_TEST_DATA:-}" ]; then
  configure+=(-DRADCAL_TEST_DATA="$RADCAL_TEST_DATA")
fi
cmake --preset fuzz "${configure[@]}" >/dev/null
cmake --build --preset fuzz --target fuzzers

build=build/fuzz
# Seeds made from the captures are written by ctest fixtures (none without the captures).
ctest --test-dir "$build" -L fuzz_seeds --no-tests=ignore --output-on-failure

mkdir -p "$build/artifacts"
status=0
for seeds in "$build"/fuzz/*.seeds; do
  name=$(basename "$seeds" .seeds)
  binary=$(find "$build/tests" -name "${name}_fuzz" -type f -executable | head -n 1)
  corpus="$build/corpus/$name"
  mkdir -p "$corpus"
  # Seeds larger than the input size limit are cut into pieces: a stream decoder sees any piece.
  for seed in $(tr ';' ' ' <"$seeds"); do
    split -b 65536 -d -a 4 "$seed" "$corpus/seed-$(basename "$seed")-"
  done
  echo "fuzz: $name for ${seconds}s"
  if ! "$binary" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/artifacts/${name}-" -print_final_stats=1 "$corpus" \
      >"$build/$name.log" 2>&1; then
    echo "fuzz: $name FAILED, see $build/$name.log and $build/artifacts/"
    tail -n 30 "$build/$name.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$name.log" | sed "s/^/  /"
  fi
done
exit $status
