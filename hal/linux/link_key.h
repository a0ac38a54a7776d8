#pragma once
/// @file link_key.h
/// The link's pre-shared key on disk and the randomness of its sessions (docs/protocols.md §4.7,
/// docs/deployment.md): start-up functions, never called per tick; each throws
/// std::runtime_error naming the file and the reason.

#include <cstdint>
#include <string>

#include "hal/linux/link_wire.h"

namespace teleloco::hal {

/// Reads a key file: 64 hexadecimal digits and an optional newline. Refused when the file is
/// missing, not a regular file, readable or writable by its group or others, or of another
/// content or size.
linkwire::Key readLinkKey(const std::string& path);

/// Writes a new key from the system's random source to path, mode 0600; never overwrites an
/// existing file.
void writeNewLinkKey(const std::string& path);

/// A fresh random session id, never 0.
std::uint64_t newLinkSession();

}  // namespace teleloco::hal
