#!/usr/bin/env bash
# Sets up the machine, builds teleloco and runs the main job: the simulated teleoperation
# experiment on its embedded defaults (path tracking with the arm interface, Sec. III-B), which
# writes its log, metrics and plots into ./teleloco-sim.
set -euo pipefail
cd "$(dirname "$0")/.."

bash toolchain/setup.sh
cmake --preset default > /dev/null
cmake --build --preset default
./build/default/firmware/teleloco sim
