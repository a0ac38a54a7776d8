#include "hal/linux/evdev_device.h"

#include <fcntl.h>
#include <linux/input.h>
#include <sys/ioctl.h>

#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace teleloco::evdev {
namespace {

constexpr int kMaxEventNodes = 64;  // /dev/input/event0 … event63

std::string hex4(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "%04x", v);
  return text;
}

}  // namespace

std::string Match::describe() const {
  return path.empty() ? "the input device " + hex4(vendor) + ":" + hex4(product) : path;
}

void Device::open(const Match& match, bool grab) {
  close();
  std::string path = match.path;
  if (path.empty()) {
    for (int n = 0; n < kMaxEventNodes && path.empty(); ++n) {
      const std::string candidate = "/dev/input/event" + std::to_string(n);
      net::FileDescriptor probe(::open(candidate.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
      input_id id{};
      if (probe.valid() && ::ioctl(probe.get(), EVIOCGID, &id) == 0 && id.vendor == match.vendor &&
          id.product == match.product) {
        path = candidate;
      }
    }
    if (path.empty()) throw std::runtime_error(match.describe() + ": not found among /dev/input/event*");
  }
  net::FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) throw std::runtime_error(path + ": open: " + std::strerror(errno));
  libevdev* dev = nullptr;
  if (const int rc = libevdev_new_from_fd(fd.get(), &dev); rc < 0) {
    throw std::runtime_error(path + ": not an evdev device: " + std::strerror(-rc));
  }
  if (const int rc = libevdev_set_clock_id(dev, CLOCK_MONOTONIC); rc < 0) {
    libevdev_free(dev);
    throw std::runtime_error(path + ": set the event clock: " + std::strerror(-rc));
  }
  if (grab) {
    if (const int rc = libevdev_grab(dev, LIBEVDEV_GRAB); rc < 0) {
      libevdev_free(dev);
      throw std::runtime_error(path + ": exclusive grab: " + std::strerror(-rc));
    }
  }
  fd_ = std::move(fd);
  dev_ = dev;
  path_ = path;
}

void Device::close() {
  if (dev_ != nullptr) libevdev_free(dev_);
  dev_ = nullptr;
  fd_.reset();
}

}  // namespace teleloco::evdev
