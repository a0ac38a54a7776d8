#include "tests/firmware/run_program.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <stdexcept>

extern char** environ;

namespace teleloco::test {
namespace {

// An anonymous temporary file (unlinked at once), so that nothing is left behind.
int temporaryFile() {
  const char* dir = std::getenv("TMPDIR");
  std::string name = std::string(dir != nullptr ? dir : "/tmp") + "/teleloco_test_XXXXXX";
  const int fd = mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot create a temporary file in " + name);
  unlink(name.c_str());
  return fd;
}

void writeAll(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t written = write(fd, text.data(), text.size());
    if (written <= 0) throw std::runtime_error("cannot write a temporary file");
    text.remove_prefix(static_cast<std::size_t>(written));
  }
}

std::string readAll(int fd) {
  std::string text;
  lseek(fd, 0, SEEK_SET);
  char buffer[4096];
  ssize_t got = 0;
  while ((got = read(fd, buffer, sizeof buffer)) > 0)
    text.append(buffer, static_cast<std::size_t>(got));
  return text;
}

}  // namespace

std::vector<std::string> telelocoCommand(const std::vector<std::string>& args) {
  std::vector<std::string> command;
#ifdef TELELOCO_EMULATOR
  // The emulator's words, separated by spaces (CMake's list of them, joined).
  const std::string_view emulator = TELELOCO_EMULATOR;
  for (std::size_t begin = 0; begin < emulator.size();) {
    const std::size_t end = std::min(emulator.find(' ', begin), emulator.size());
    if (end > begin) command.emplace_back(emulator.substr(begin, end - begin));
    begin = end + 1;
  }
#endif
  command.emplace_back(TELELOCO_EXECUTABLE);
  command.insert(command.end(), args.begin(), args.end());
  return command;
}

ProgramResult runTeleloco(const std::vector<std::string>& args, std::string_view input) {
  const int in = temporaryFile();
  const int out = temporaryFile();
  const int err = temporaryFile();
  writeAll(in, input);
  lseek(in, 0, SEEK_SET);

  std::vector<std::string> argv_text = telelocoCommand(args);
  std::vector<char*> argv;
  for (std::string& arg : argv_text) argv.push_back(arg.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);

  ProgramResult result;
  if (spawned == 0) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
    result.out = readAll(out);
    result.err = readAll(err);
  }
  close(in);
  close(out);
  close(err);
  if (spawned != 0) throw std::runtime_error(std::string("cannot run ") + TELELOCO_EXECUTABLE);
  return result;
}

}  // namespace teleloco::test
