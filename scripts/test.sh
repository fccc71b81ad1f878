#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs radcal's test suite.
#   scripts/test.sh          release build (warnings as errors) + all tests, incl. the format check
#   scripts/test.sh asan     the same under AddressSanitizer + UndefinedBehaviorSanitizer, except
#                            the numeric modules' tests, the long daemon replays and the format
#                            check (docs/building.md says why; CMakePresets.json, asan presets)
# The tests on real captures read them from RADCAL_TEST_DATA (default: ../shared/data beside the
# source tree) and skip when that folder is absent. Environment:
#   RADCAL_TEST_DATA=DIR            the folder of the real captures
#   RADCAL_REQUIRE_TEST_DATA=ON     a missing folder fails the configure step (CI sets it)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/install-deps.sh
configure=(-DRADCAL_REQUIRE_TEST_DATA="${RADCAL_REQUIRE_TEST_DATA:-OFF}")
if [ -n "${RADCAL_TEST_DATA:-}" ]; then
  configure+=(-DRADCAL_TEST_DATA="$RADCAL_TEST_DATA")
fi
# The steps of `cmake --workflow --preset "$preset"`, which takes no cache variables.
cmake --preset "$preset" "${configure[@]}"
cmake --build --preset "$preset"
ctest --preset "$preset"
