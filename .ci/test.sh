#!/usr/bin/env bash
# The test command of README.md: installs what is missing, builds, runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh
bash .ci/build.sh
ctest --test-dir "${MM_BUILD_DIR:-build}" --output-on-failure -j"$(nproc)" --timeout 900
