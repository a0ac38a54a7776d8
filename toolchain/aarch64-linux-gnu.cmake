# Cross toolchain for aarch64-linux-gnu with Debian's g++-aarch64-linux-gnu and multiarch
# libraries (dpkg --add-architecture arm64). Tests run under qemu-aarch64-static.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Headers of header-only and multiarch packages live in /usr/include; libraries in
# /usr/lib/aarch64-linux-gnu; the packages that are not Multi-Arch: same (yaml-cpp, ODE) in the
# sysroot toolchain/arm64-sysroot.sh unpacks (ODE compiled there from Debian's source, without
# fused multiply-adds, and linked statically). Never pick up host programs' libraries.
set(TELELOCO_ARM64_SYSROOT "$ENV{TELELOCO_ARM64_SYSROOT}")
if(NOT TELELOCO_ARM64_SYSROOT)
  set(TELELOCO_ARM64_SYSROOT /opt/teleloco-arm64)
endif()
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu ${TELELOCO_ARM64_SYSROOT} /)
# pkg-config (ODE, libevdev): the sysroot's .pc files and the multiarch ones, never the host's.
set(ENV{PKG_CONFIG_LIBDIR}
    "${TELELOCO_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

find_program(TELELOCO_QEMU_AARCH64 qemu-aarch64-static REQUIRED)
# The emulated program runs on Debian's arm64 runtime as an arm64 Debian machine has it: the
# multiarch libc6, libstdc++6 and libgcc-s1 (-L /: its loader /lib/ld-linux-aarch64.so.1 and
# /lib/aarch64-linux-gnu). Not -L /usr/aarch64-linux-gnu: the cross package's loader with the
# multiarch libc.so.6 of another patch release (both are found) spins for ever in
# pthread_create — loader and libc share a private ABI. The sysroot's libraries on the search
# path, where the target's own system would have them (an installed program has no build RPATH).
# TELELOCO_EMULATED tells the tests of kernel behaviour that qemu-user does not emulate to skip
# (tests/support/emulation.h).
set(CMAKE_CROSSCOMPILING_EMULATOR
    "${TELELOCO_QEMU_AARCH64};-L;/;-E;LD_LIBRARY_PATH=${TELELOCO_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu;-E;TELELOCO_EMULATED=qemu-user")
