#!/usr/bin/env bash
# The Debian package, built from this build folder, unpacked into a fresh prefix (as dpkg would
# put it, without touching the machine's /usr): its teleloco answers --version, a short
# `teleloco sim` runs from there on the package's own model and stack, and the files a deployment
# needs are where docs/deployment.md says, and systemd accepts its units. A cross build's package
# (arm64) runs under the emulator given after the build folder, and must hold an aarch64 program.
# Usage: package_runs.sh BUILD_DIR [EMULATOR...]
set -euo pipefail
build=$1
shift
emulator=("$@")
work=$(mktemp -d /tmp/teleloco-package.XXXXXX)
trap 'rm -rf "$work"' EXIT

(cd "$build" && cpack -G DEB -B "$work/cpack" > "$work/cpack.log") || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/cpack/teleloco_*.deb)
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"
dpkg-deb --field "$deb" Package Version Architecture Depends
root="$work/root"
dpkg-deb -x "$deb" "$root"

for f in usr/bin/teleloco usr/share/teleloco/models/panda/panda.urdf usr/share/teleloco/config/follower_stack.yaml \
         usr/share/teleloco/config/templates/robot.yaml usr/share/teleloco/config/templates/station.yaml \
         usr/share/teleloco/config/hil/world.yaml usr/lib/systemd/system/teleloco-robot.service \
         usr/lib/systemd/system/teleloco-station.service usr/share/doc/teleloco/deployment.md; do
  [ -e "$root/$f" ] || { echo "package_runs.sh: $f is not in the package"; exit 1; }
done
# A program that loads libode needs the package in Depends; one that carries ODE inside (the
# arm64 build, statically linked) must not pull Debian's in.
if readelf -d "$root/usr/bin/teleloco" | grep -q 'NEEDED.*libode'; then
  dpkg-deb --field "$deb" Depends | grep -q libode8 || { echo "package_runs.sh: Depends does not name libode8"; exit 1; }
elif dpkg-deb --field "$deb" Depends | grep -q libode; then
  echo "package_runs.sh: the program carries ODE inside, yet Depends names libode"; exit 1
fi

# The units as systemd reads them: verify exits 0 even on an unknown key or a bad value (it only
# warns), so any word it says is a failure. ExecStart points into the unpacked package.
mkdir "$work/units"
for unit in teleloco-robot.service teleloco-station.service; do
  sed "s|/usr/bin/teleloco|$root/usr/bin/teleloco|" "$root/usr/lib/systemd/system/$unit" > "$work/units/$unit"
done
verdict=$(systemd-analyze verify "$work"/units/*.service 2>&1) ||
  { echo "package_runs.sh: systemd-analyze verify failed: $verdict"; exit 1; }
[ -z "$verdict" ] || { echo "package_runs.sh: systemd-analyze verify says: $verdict"; exit 1; }
echo "package_runs.sh: systemd-analyze verify accepts both units"

if [ ${#emulator[@]} -gt 0 ]; then
  file -b "$root/usr/bin/teleloco" | grep -q "ARM aarch64" ||
    { echo "package_runs.sh: the package's teleloco is $(file -b "$root/usr/bin/teleloco")"; exit 1; }
  dpkg-deb --field "$deb" Architecture | grep -qx arm64 || { echo "package_runs.sh: not an arm64 package"; exit 1; }
fi
teleloco=("${emulator[@]}" "$root/usr/bin/teleloco")
version=$("${teleloco[@]}" --version)
echo "$version"
[[ $version == "teleloco "* ]] || { echo "package_runs.sh: --version printed '$version'"; exit 1; }

# From a folder outside the source tree, so nothing but the package can be found.
cd "$work"
"${teleloco[@]}" sim --experiment target-selection --interface mouse --time-limit 3 --out "$work/out" \
  --no-plots > "$work/sim.log" || { cat "$work/sim.log"; exit 1; }
# Its defaults are the package's model and stack, not the source tree's.
"${teleloco[@]}" sim --help | grep -q "$root/usr/share/teleloco/models/panda/panda.urdf" ||
  { echo "package_runs.sh: the default model is not the package's"; "${teleloco[@]}" sim --help; exit 1; }
[ -s "$work/out/log.csv" ] || { echo "package_runs.sh: no log.csv"; exit 1; }
echo "package_runs.sh: the package's teleloco ran teleloco sim from $root"
