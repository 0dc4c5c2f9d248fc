#!/usr/bin/env bash
# The whole default test suite under AddressSanitizer + UndefinedBehaviorSanitizer: a Debug-style
# build at -O1 -g into build-asan/ (or $MM_ASAN_BUILD_DIR), then ctest. Any sanitizer report stops
# the test that made it, so the run fails. Suppressions (with the reason for each) are in
# .ci/sanitizer-suppressions/. Takes ~20 min on 2 cores (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${MM_ASAN_BUILD_DIR:-build-asan}"
shared_args=()
[ -d ../shared ] && shared_args=(-DMM_SHARED_DIR="$(cd ../shared && pwd)")
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_C_FLAGS_DEBUG="-O1 -g" -DMM_SANITIZE=address,undefined -DMM_BUILD_BENCHMARKS=OFF \
  "${shared_args[@]}"
cmake --build "$build" -j"$(nproc)"
supp="$(pwd)/.ci/sanitizer-suppressions"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 1800
