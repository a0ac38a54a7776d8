#pragma once
/// @file emulation.h
/// Whether the test runs under qemu-user (the aarch64 build's tests: the toolchain file's
/// emulator sets TELELOCO_EMULATED). qemu-user translates the system calls, not every kernel
/// behaviour behind them: a test of such a behaviour skips there, saying which, and runs on the
/// host and in the HIL guest, where the kernel is real.

#include <cstdlib>

namespace teleloco::test {

inline bool underQemuUser() { return std::getenv("TELELOCO_EMULATED") != nullptr; }

}  // namespace teleloco::test
