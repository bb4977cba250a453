#!/usr/bin/env bash
# Quick start, part 1: set up, build, and run the main job (Craig-Bampton of the bundled bar) on 2 ranks.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
. scripts/env.sh
mpiexec -n 2 build/flexcms -options_file options/bar_cb.yml
