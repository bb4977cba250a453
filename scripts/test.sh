#!/usr/bin/env bash
# Quick start, part 2: set up, build, and run the test suite (CTest, serial and 2-rank cases).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
. scripts/env.sh
cd build
ctest --output-on-failure -j2 --timeout 900 "$@"
