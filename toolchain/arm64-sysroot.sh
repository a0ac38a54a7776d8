#!/usr/bin/env bash
# The arm64 libraries Debian cannot install beside their amd64 twins (their packages are not
# Multi-Arch: same — yaml-cpp, ODE): Debian's own arm64 packages, downloaded and unpacked into a
# private sysroot that the cross build (toolchain/aarch64-linux-gnu.cmake) searches besides the
# multiarch ones. Nothing is installed into the host's /usr. Idempotent: it works again only
# when the package list or the ODE build changes. Called by toolchain/setup.sh (as root).
#
# ODE itself is then compiled here from Debian's source package of the host's version, as Debian
# configures it (double precision) but with -ffp-contract=off, static and position-independent:
# g++ fuses a*b+c into one multiply-add wherever the target has it, Debian's arm64 libode is full
# of them (9 248) and x86-64's has none, so the same seed gave another simulation on arm64
# (tests/cross/same_numbers.sh). Static, so that the arm64 teleloco and its package carry this
# ODE, not whichever libode8 the target machine has.
set -euo pipefail
root=${TELELOCO_ARM64_SYSROOT:-/opt/teleloco-arm64}
packages=(libyaml-cpp-dev libyaml-cpp0.7 libode-dev)  # ODE's headers and ode.pc; its library is built below
ode_version=$(dpkg-query -W -f='${Version}' libode-dev)  # the host's: same source, same numbers
ode_flags="-O2 -g -ffp-contract=off"
recipe="${packages[*]} | ode ${ode_version} static PIC ${ode_flags}"
stamp="$root/.packages"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$recipe" ]; then
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
chmod 755 "$work"  # apt's download sandbox user must be able to write there
arm64=("${packages[@]/%/:arm64}")
if ! (cd "$work" && apt-get download -qq "${arm64[@]}"); then
  apt-get update -qq
  (cd "$work" && apt-get download -qq "${arm64[@]}")
fi
rm -rf "$root"
mkdir -p "$root"
for deb in "$work"/*.deb; do
  dpkg-deb -x "$deb" "$root"
done
lib="$root/usr/lib/aarch64-linux-gnu"
# ode.pc names its prefix /usr: the unpacked copy lives under the sysroot.
sed -i "s|^prefix=.*|prefix=$root/usr|" "$lib/pkgconfig/ode.pc"

# ODE's source package, through the machine's own package archive: its deb entries read as
# deb-src, into a private list folder (the machine's apt configuration is left as it is).
mkdir -p "$work/apt/lists/partial" "$work/apt/sources"
for f in /etc/apt/sources.list.d/*.sources; do
  [ -e "$f" ] && sed 's/^Types:.*$/Types: deb-src/' "$f" > "$work/apt/sources/$(basename "$f")"
done
if [ -f /etc/apt/sources.list ]; then
  sed -n 's/^deb \(.*\)$/deb-src \1/p' /etc/apt/sources.list > "$work/apt/sources/list.list"
fi
apt_private=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$work/apt/sources"
             -o "Dir::State::Lists=$work/apt/lists" -o APT::Sandbox::User=root)
apt-get "${apt_private[@]}" update -qq
(cd "$work" && apt-get "${apt_private[@]}" source -qq --download-only "ode=${ode_version}")
# apt checked the files against the archive's signed index; dpkg-source has no key to say so.
(cd "$work" && dpkg-source -x ode_*.dsc ode-source) > "$work/ode-unpack.log" 2>&1 ||
  { cat "$work/ode-unpack.log"; exit 1; }
# In the source tree, as Debian builds it: the tarball's include/ode/precision.h defaults to
# single precision and shadows the configured one in a build folder beside it.
(cd "$work/ode-source" &&
  ./configure -q --host=aarch64-linux-gnu --enable-double-precision --disable-shared --enable-static \
    --with-pic --disable-demos --with-drawstuff=none CFLAGS="$ode_flags" CXXFLAGS="$ode_flags" &&
  make -s -j2) > "$work/ode-build.log" 2>&1 || { tail -40 "$work/ode-build.log"; exit 1; }
grep -A1 '^#else' "$work/ode-source/include/ode/precision.h" | grep -q dDOUBLE ||
  { echo "arm64-sysroot.sh: ODE did not configure double precision"; exit 1; }
rm -f "$lib"/libode.so* "$lib/libode.a"
cp "$work/ode-source/ode/src/.libs/libode.a" "$lib/libode.a"
echo "$recipe" > "$stamp"
echo "toolchain/arm64-sysroot.sh: ${packages[*]} (arm64) unpacked into $root; ODE ${ode_version} built from source (${ode_flags}, static)"
