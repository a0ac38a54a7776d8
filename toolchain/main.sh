#!/usr/bin/env bash
# Sets up the machine, builds teleloco and runs the main job. Until the simulator lands, the
# main job is the model tool on the project's Panda model at a typical working configuration.
set -euo pipefail
cd "$(dirname "$0")/.."

bash toolchain/setup.sh
cmake --preset default > /dev/null
cmake --build --preset default
./build/default/firmware/teleloco model --urdf models/panda/panda.urdf \
  --q 0,-0.785,0,-2.356,0,1.571,0.785 --qd 0.1,0.1,0.1,0.1,0.1,0.1,0.1
