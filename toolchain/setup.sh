#!/usr/bin/env bash
# Installs every Debian package teleloco needs: build tools, libraries, the test-only
# references (KDL), the aarch64 cross toolchain with arm64 multiarch libraries, qemu for it,
# and the qemu system emulator with the tools of the hardware-in-the-loop guest.
# Idempotent and non-interactive; runs 'apt-get update' once per call, and only when
# something is missing.
set -euo pipefail

host_packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev liburdfdom-dev libtinyxml2-dev libtinyxml-dev libconsole-bridge-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libyaml-cpp-dev
  libode-dev libevdev-dev gnuplot-nox
  # the link's authentication (docs/protocols.md §4.7)
  libsodium-dev
  liborocos-kdl-dev libkdl-parser-dev nlohmann-json3-dev
  # cyclictest, printed beside `teleloco latency`
  rt-tests
  # callgrind: instructions per tick (tests/timing)
  valgrind
  # the libFuzzer harnesses (tests/fuzz, preset fuzz)
  clang libclang-rt-14-dev
  # systemd-analyze verify of the packaged units (tests/install)
  systemd
  g++-aarch64-linux-gnu qemu-user-static
  # The HIL guest (toolchain/hil/guest.sh): qemu, its initramfs tools, and what the tests run
  # inside it (the guest runs the host's own binaries, can-utils' candump among them).
  qemu-system-x86 busybox-static xz-utils cpio kmod file iproute2 can-utils
  # the HIL scripts' and the cross check's JSON readers
  python3
)
# Only packages that Debian marks Multi-Arch: same can sit beside their amd64 twins; the rest
# (yaml-cpp, ODE) go into a private sysroot (toolchain/arm64-sysroot.sh, below).
arm64_packages=(
  liburdfdom-dev:arm64 libgtest-dev:arm64 libevdev-dev:arm64 libccd2:arm64 libsodium-dev:arm64
  # the runtime the emulated tests load (toolchain/aarch64-linux-gnu.cmake: qemu -L /)
  libc6:arm64 libstdc++6:arm64 libgcc-s1:arm64
)

if [ "$(id -u)" -ne 0 ]; then
  echo "toolchain/setup.sh: must run as root (it installs Debian packages)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive

if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  dpkg --add-architecture arm64
fi

missing=()
for p in "${host_packages[@]}" "${arm64_packages[@]}"; do
  name=${p%%:*}
  if [[ $p == *:arm64 ]]; then
    status=$(dpkg-query -W -f='${Status}' "${name}:arm64" 2>/dev/null || true)
  else
    # Architecture-independent packages (Eigen, CLI11) answer only to their plain name.
    status=$(dpkg-query -W -f='${Status}' "${name}:$(dpkg --print-architecture)" 2>/dev/null ||
             dpkg-query -W -f='${Status}' "${name}" 2>/dev/null || true)
  fi
  [[ $status == "install ok installed" ]] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "toolchain/setup.sh: all packages present"
else
  echo "toolchain/setup.sh: installing ${missing[*]}"
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The arm64 libraries that cannot sit beside their amd64 twins, in a sysroot of their own.
bash "$(dirname "$0")/arm64-sysroot.sh"
