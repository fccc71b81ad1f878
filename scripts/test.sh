#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs radcal's test suite.
#   scripts/test.sh          release build (warnings as errors) + all tests, incl. the format check
#   scripts/test.sh asan     the same under AddressSanitizer + UndefinedBehaviorSanitizer, except
#                            the statistical accuracy tests over long rendered or simulated
#                            sequences (CMakePresets.json, asan test preset): they run the code
#                            paths of the shorter tests many times over and take minutes there
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/install-deps.sh
cmake --workflow --preset "$preset"
