#!/usr/bin/env bash
# Sets up (apt-get), builds (Release, warnings as errors) and runs the whole test suite.
# Usage: bash scripts/test.sh            [BUILD_DIR defaults to build/]
#        SAGITTA_SANITIZE=ON bash scripts/test.sh   (ASan + UBSan build in build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
SAN="${SAGITTA_SANITIZE:-OFF}"
BUILD="${BUILD_DIR:-build}"
[ "$SAN" = "ON" ] && BUILD="${BUILD_DIR:-build-asan}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DSAGITTA_WERROR=ON -DSAGITTA_SANITIZE="$SAN" \
  -DSAGITTA_BUILD_BENCH=ON > "$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 1; }
cmake --build "$BUILD" -j"$(nproc)"
cd "$BUILD"
ctest --output-on-failure -j"$(nproc)" --timeout 900
