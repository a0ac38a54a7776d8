#!/usr/bin/env bash
# The arm64 libraries Debian cannot install beside their amd64 twins (their packages are not
# Multi-Arch: same — yaml-cpp, ODE): Debian's own arm64 packages, downloaded and unpacked into a
# private sysroot that the cross build (toolchain/aarch64-linux-gnu.cmake) searches besides the
# multiarch ones. Nothing is installed into the host's /usr. Idempotent: it unpacks again only
# when the package list changes. Called by toolchain/setup.sh (as root).
set -euo pipefail
root=${TELELOCO_ARM64_SYSROOT:-/opt/teleloco-arm64}
packages=(libyaml-cpp-dev libyaml-cpp0.7 libode-dev libode8)
stamp="$root/.packages"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "${packages[*]}" ]; then
  exit 0
fi
downloads=$(mktemp -d)
trap 'rm -rf "$downloads"' EXIT
chmod 755 "$downloads"  # apt's download sandbox user must be able to write there
arm64=("${packages[@]/%/:arm64}")
if ! (cd "$downloads" && apt-get download -qq "${arm64[@]}"); then
  apt-get update -qq
  (cd "$downloads" && apt-get download -qq "${arm64[@]}")
fi
rm -rf "$root"
mkdir -p "$root"
for deb in "$downloads"/*.deb; do
  dpkg-deb -x "$deb" "$root"
done
# ode.pc names its prefix /usr: the unpacked copy lives under the sysroot.
sed -i "s|^prefix=.*|prefix=$root/usr|" "$root/usr/lib/aarch64-linux-gnu/pkgconfig/ode.pc"
echo "${packages[*]}" > "$stamp"
echo "toolchain/arm64-sysroot.sh: ${packages[*]} (arm64) unpacked into $root"
