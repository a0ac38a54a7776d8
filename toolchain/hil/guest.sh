#!/usr/bin/env bash
# The hardware-in-the-loop guest: Debian's own kernel (which has CAN, vcan, uinput, evdev,
# netem and veth as modules, unlike the kernel of the project's machines) booted in
# qemu-system-x86_64 without KVM, with a busybox initramfs. The guest sees the host's root
# read-only and this repository read-write over 9p, brings up lo and vcan0, runs one command
# through chroot into the host's root (so it runs the host's own binaries and build trees) and
# hands its exit status back through isa-debug-exit.
#
#   toolchain/hil/guest.sh COMMAND [ARGS...]     e.g. toolchain/hil/guest.sh candump -h
#
# Exits with COMMAND's exit status (statuses above 125 come back as 126); 124 if the guest ran
# past HIL_TIMEOUT, 125 if the guest failed without reporting a status. The command runs in the
# current directory and with a clean environment (PATH, HOME, LANG, HIL_GUEST=1).
#
# The kernel and the initramfs are built once into build/hil-guest/<meta package>/ and rebuilt
# when the kernel package (resolved through apt-cache on every run, never hard-coded) or this
# script changes; each kernel keeps its own, so that the generic and the PREEMPT_RT guests
# alternate without rebuilding.
# Nothing is installed into the host's /boot or /lib/modules.
#
# Environment: HIL_TIMEOUT (seconds, default 900), HIL_MEMORY (default 1024M), HIL_CPUS (virtual
# CPUs, default the host's count),
# HIL_KERNEL (the meta package, default linux-image-amd64; linux-image-rt-amd64 for PREEMPT_RT),
# HIL_VERBOSE=1 (show the kernel's boot messages).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)
timeout_s=${HIL_TIMEOUT:-900}
memory=${HIL_MEMORY:-1024M}
meta=${HIL_KERNEL:-linux-image-amd64}
[[ $meta =~ ^[a-z0-9.+-]+$ ]] || { echo "guest.sh: HIL_KERNEL '${meta}' is not a package name" >&2; exit 125; }
cache=${repo}/build/hil-guest/${meta}

# Loaded in this order with their dependencies (modprobe --show-depends on the unpacked tree).
modules=(virtio_pci 9pnet_virtio 9p can can-raw can-dev vcan uinput evdev sch_netem sch_prio cls_u32 veth)

die() {
  echo "guest.sh: $*" >&2
  exit 125
}

if [ $# -eq 0 ]; then
  sed -n '2,/^set -euo/{/^#/s/^# \{0,1\}//p}' "${BASH_SOURCE[0]}" >&2
  exit 2
fi
[[ $repo =~ ^[A-Za-z0-9._/+-]+$ ]] ||
  die "the repository path '${repo}' must not contain spaces or special characters"
for tool in qemu-system-x86_64 busybox apt-get dpkg-deb xz cpio gzip depmod modprobe file flock \
  timeout; do
  command -v "$tool" > /dev/null || die "${tool} is missing (run toolchain/setup.sh as root)"
done

mkdir -p "$cache/run"

# --- Which kernel: the package the meta package depends on now, and its version.
# apt's own cache of the parsed lists may be switched off (container images do): keep one here,
# which apt refreshes when the lists change, so that a look-up takes 0.4 s instead of 1.5 s.
apt_cache=(apt-cache -o "Dir::Cache::pkgcache=${cache}/apt-pkgcache.bin")
resolve_kernel() {
  "${apt_cache[@]}" depends "$meta" 2> /dev/null |
    awk '$1 ~ /Depends:$/ && $2 ~ /^linux-image-/ { print $2; exit }'
}
package=$(resolve_kernel)
if [ -z "$package" ] && [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq  # the package lists may be missing on a fresh machine
  package=$(resolve_kernel)
fi
[ -n "$package" ] || die "apt-cache cannot resolve ${meta} (run apt-get update)"
version=$("${apt_cache[@]}" show --no-all-versions "$package" |
  awk '/^Version:/ { print $2; exit }')
[ -n "$version" ] || die "apt-cache knows no version of ${package}"
stamp="${package} ${version} $(sha256sum "${BASH_SOURCE[0]}" | cut -d' ' -f1)"

# --- The /init of the guest (busybox sh). Its settings come from the kernel command line
# (unknown KEY=VALUE words become environment variables of /init): hil_repo, hil_cmd.
write_init() {
  cat > "$1" << 'INIT'
#!/bin/sh
export PATH=/bin
say() { echo "hil-guest: $*"; }
# isa-debug-exit at port 0xf4 makes qemu exit with (value << 1) | 1; value = status + 1, so that
# qemu's own failures (exit 1) never read as success.
report() {
  s=$1
  [ "$s" -le 125 ] || { say "the command exited with ${s}; reporting 126"; s=126; }
  sync
  printf "\\$(printf %o $((s + 1)))" | dd of=/dev/port bs=1 seek=244 count=1 2> /dev/null
  say "could not write the exit status to port 0xf4"
  poweroff -f
}
fail() { say "$*"; report 125; }

if [ -z "${hil_repo:-}" ] || [ -z "${hil_cmd:-}" ]; then
  say "no hil_repo or hil_cmd on the kernel command line"
  poweroff -f
fi
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
stty -F /dev/console -onlcr 2> /dev/null  # no CR before every LF in the command's output
while read -r m; do
  insmod "/modules/${m}" || fail "insmod ${m} failed"
done < /modules/order

p9=trans=virtio,version=9p2000.L,msize=262144
mount -t 9p -o "${p9},ro,cache=loose" hostroot /host || fail "cannot mount the host's root over 9p"
mount -t tmpfs -o mode=1777 tmpfs /host/tmp
mount -t tmpfs -o mode=755 tmpfs /host/run
mount -o bind /proc /host/proc
mount -o bind /sys /host/sys
mount -o bind /dev /host/dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /host/dev/shm
# After the tmpfs: a repository under /tmp would be hidden otherwise.
mkdir -p "/host${hil_repo}"
mount -t 9p -o "${p9}" repo "/host${hil_repo}" || fail "cannot mount ${hil_repo} over 9p"

ip link set up dev lo || fail "cannot bring up lo"
{ ip link add dev vcan0 type vcan && ip link set up dev vcan0; } || fail "cannot create vcan0"

env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
  LANG=C.UTF-8 TERM=dumb HIL_GUEST=1 chroot /host /bin/bash "${hil_cmd}"
report $?
INIT
  chmod 755 "$1"
}

# --- Build the cache: kernel package -> vmlinux, modules + busybox + /init -> initramfs.
build_guest() {
  local work kver vmlinuz offset initramfs m kind path name n=0
  work=$(mktemp -d "${cache}/work.XXXXXX")
  echo "guest.sh: building the guest from ${package} ${version}" >&2
  (cd "$work" && apt-get -qq -o APT::Sandbox::User=root download "${package}=${version}")
  dpkg-deb -x "$work"/*.deb "$work/root"
  kver=$(ls "$work/root/lib/modules")
  [[ $kver =~ ^[^[:space:]]+$ ]] || die "${package} holds not exactly one module tree: ${kver}"
  vmlinuz=$work/root/boot/vmlinuz-${kver}
  [ -f "$vmlinuz" ] || die "${package} has no /boot/vmlinuz-${kver}"

  # vmlinuz is a bzImage around an XZ stream; PVH boots the ELF inside it directly.
  offset=$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$vmlinuz" | cut -d: -f1 | sed -n 1p)
  [ -n "$offset" ] || die "no XZ stream in ${vmlinuz}"
  tail -c "+$((offset + 1))" "$vmlinuz" > "$work/vmlinux.xz"
  xz -dc --single-stream "$work/vmlinux.xz" > "$work/vmlinux"  # ignores what follows the stream
  [[ $(file -b "$work/vmlinux") == "ELF 64-bit"* ]] ||
    die "the XZ stream in ${vmlinuz} is not an ELF kernel"

  initramfs=$work/initramfs
  mkdir -p "$initramfs"/{bin,dev,proc,sys,host,modules}
  cp /bin/busybox "$initramfs/bin/"
  for a in $(busybox --list); do
    [ "$a" = busybox ] || ln -s busybox "$initramfs/bin/$a"
  done
  depmod -b "$work/root" "$kver"
  : > "$initramfs/modules/order"
  for m in "${modules[@]}"; do
    modprobe --show-depends -d "$work/root" -S "$kver" "$m" > "$work/deps" ||
      die "module ${m} is not in ${package}"
    while read -r kind path _; do
      [ "$kind" = insmod ] || continue  # 'builtin NAME': nothing to load
      name=$(basename "$path")
      grep -qx "[0-9]*-${name}" "$initramfs/modules/order" && continue
      n=$((n + 1))
      cp "$path" "$initramfs/modules/$(printf %02d "$n")-${name}"
      echo "$(printf %02d "$n")-${name}" >> "$initramfs/modules/order"
    done < "$work/deps"
  done
  write_init "$initramfs/init"
  (cd "$initramfs" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) |
    gzip -6 > "$work/initramfs.gz"

  mv -f "$work/vmlinux" "$cache/vmlinux"
  mv -f "$work/initramfs.gz" "$cache/initramfs.gz"
  echo "$stamp" > "$cache/stamp"
  rm -rf "$work"
}

(
  flock 9  # one build at a time; concurrent guests only read the result
  if [ "$(cat "$cache/stamp" 2> /dev/null)" != "$stamp" ] || [ ! -f "$cache/vmlinux" ] ||
     [ ! -f "$cache/initramfs.gz" ]; then
    rm -rf "$cache"/work.*
    build_guest
  fi
) 9> "$cache/lock"

# --- The command, as a script in the shared tree (the kernel command line is limited to
# 2048 bytes and loses double quotes).
script=$(mktemp "${cache}/run/cmd.XXXXXX")
trap 'rm -f "$script"' EXIT
{
  printf 'cd %q || exit 125\n' "$PWD"
  printf 'exec'
  printf ' %q' "$@"
  printf '\n'
} > "$script"

quiet=quiet
[ "${HIL_VERBOSE:-0}" = 1 ] && quiet=
# Without KVM, TCG with one host thread per virtual CPU: the end-to-end runs are three processes.
cpus=${HIL_CPUS:-$(nproc)}
accel=tcg,thread=multi
[ -w /dev/kvm ] && accel=kvm
firmware=()  # qboot: smaller and quieter than SeaBIOS, which clears the terminal
[ -f /usr/share/qemu/qboot.rom ] && firmware=(-bios qboot.rom)

rc=0
started=$SECONDS
timeout --kill-after=10 "$timeout_s" qemu-system-x86_64 \
  -accel "$accel" -nographic -nic none -m "$memory" -smp "$cpus" -no-reboot "${firmware[@]}" \
  -kernel "$cache/vmlinux" -initrd "$cache/initramfs.gz" \
  -append "console=ttyS0 ${quiet} panic=-1 hil_repo=${repo} hil_cmd=${script}" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs "local,path=${repo},mount_tag=repo,security_model=none" \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 < /dev/null || rc=$?

# timeout says 124, or 137 when qemu needed SIGKILL (a status qemu could also give: check the time).
if [ "$rc" -eq 124 ] ||
   { [ "$rc" -eq 137 ] && [ "$SECONDS" -ge "$((started + timeout_s))" ]; }; then
  echo "guest.sh: the guest ran past ${timeout_s} s (HIL_TIMEOUT) and was stopped" >&2
  exit 124
elif [ $((rc % 2)) -eq 1 ] && [ "$rc" -ge 3 ]; then
  exit $(((rc >> 1) - 1))
elif [ "$rc" -eq 0 ]; then
  die "the guest powered off without reporting an exit status (HIL_VERBOSE=1 shows its boot)"
else
  die "qemu failed (exit ${rc})"
fi
