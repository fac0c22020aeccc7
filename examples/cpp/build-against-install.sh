#!/usr/bin/env bash
# Installs clamp_factors from a configured build tree into a scratch prefix, then configures,
# builds and runs examples/cpp against that installation, as a C++ team outside the repo would.
#   build-against-install.sh BUILD_DIR SCRATCH_DIR
set -euo pipefail
build_dir=${1:?usage: build-against-install.sh BUILD_DIR SCRATCH_DIR}
scratch=${2:?usage: build-against-install.sh BUILD_DIR SCRATCH_DIR}
here=$(cd "$(dirname "$0")" && pwd)

rm -rf "$scratch"
mkdir -p "$scratch"
cmake --install "$build_dir" --prefix "$scratch/prefix" >/dev/null
cmake -S "$here" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$scratch/build" -j 2 >/dev/null
"$scratch/build/gp_prior_chain"
"$scratch/build/reproduce_skill"
"$scratch/build/check_clearance"
"$scratch/build/wam_planner"
"$scratch/build/replan_moving_obstacle"
