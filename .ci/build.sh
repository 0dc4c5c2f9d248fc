#!/usr/bin/env bash
# Configures and builds micromacro in Release into build/ (or $MM_BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${MM_BUILD_DIR:-build}"
shared_args=()
[ -d ../shared ] && shared_args=(-DMM_SHARED_DIR="$(cd ../shared && pwd)")
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "${shared_args[@]}"
cmake --build "$build" -j"$(nproc)"
