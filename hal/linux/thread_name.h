#pragma once
/// @file thread_name.h
/// Names the calling thread, as `top -H`, `ps -L` and /proc/<pid>/task/*/comm show it: the
/// control loop and each thread beside it (CSV writer, evdev reader, status line) by its role.

#include <pthread.h>

#include <cstring>

namespace teleloco::hal {

/// At most 15 characters (the kernel's limit); a longer name is cut.
inline void nameThisThread(const char* name) {
  char cut[16];
  std::strncpy(cut, name, sizeof cut - 1);
  cut[sizeof cut - 1] = '\0';
  ::pthread_setname_np(::pthread_self(), cut);
}

}  // namespace teleloco::hal
