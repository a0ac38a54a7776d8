#include "hal/linux/link_key.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "hal/linux/socket.h"

namespace teleloco::hal {
namespace {

constexpr std::size_t kHexDigits = 2 * linkwire::Key::kSize;

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw std::runtime_error("link key file '" + path + "': " + why);
}

void initializeSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

}  // namespace

linkwire::Key readLinkKey(const std::string& path) {
  initializeSodium();
  net::FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW));
  if (!fd.valid()) refuse(path, std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) refuse(path, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) refuse(path, "not a regular file");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    refuse(path, std::string("mode ") + mode + " lets its group or others in (chmod 600 it)");
  }
  // One byte more than a key and its newline: a longer file shows.
  std::array<char, kHexDigits + 2> text{};
  const ssize_t n = ::read(fd.get(), text.data(), text.size());
  if (n < 0) refuse(path, std::strerror(errno));
  std::size_t size = static_cast<std::size_t>(n);
  if (size == kHexDigits + 1 && text[kHexDigits] == '\n') size = kHexDigits;
  linkwire::Key key;
  std::size_t decoded = 0;
  const char* end = nullptr;
  if (size != kHexDigits ||
      sodium_hex2bin(key.bytes.data(), key.bytes.size(), text.data(), size, nullptr, &decoded, &end) != 0 ||
      decoded != key.bytes.size() || end != text.data() + size) {
    sodium_memzero(text.data(), text.size());
    refuse(path, "must hold exactly " + std::to_string(linkwire::Key::kSize) + " bytes as " +
                     std::to_string(kHexDigits) + " hexadecimal digits (teleloco keygen writes one)");
  }
  sodium_memzero(text.data(), text.size());
  return key;
}

void writeNewLinkKey(const std::string& path) {
  initializeSodium();
  net::FileDescriptor fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600));
  if (!fd.valid()) refuse(path, std::string(std::strerror(errno)) + (errno == EEXIST ? " (never overwritten)" : ""));
  // The mode asked for is masked by the umask, which can only take bits away; fchmod makes it 0600.
  if (::fchmod(fd.get(), 0600) != 0) refuse(path, std::strerror(errno));
  linkwire::Key key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  std::array<char, kHexDigits + 1> text{};
  sodium_bin2hex(text.data(), text.size(), key.bytes.data(), key.bytes.size());
  text[kHexDigits] = '\n';
  const bool written = ::write(fd.get(), text.data(), text.size()) == static_cast<ssize_t>(text.size());
  sodium_memzero(text.data(), text.size());
  sodium_memzero(key.bytes.data(), key.bytes.size());
  if (!written || ::fsync(fd.get()) != 0) refuse(path, std::string("write: ") + std::strerror(errno));
}

std::uint64_t newLinkSession() {
  initializeSodium();
  std::uint64_t session = 0;
  while (session == 0) randombytes_buf(&session, sizeof session);
  return session;
}

}  // namespace teleloco::hal
