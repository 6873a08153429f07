#include "folder_lock.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"

namespace agglo::app {

namespace fs = std::filesystem;

namespace {

std::string read_all(int fd) {
  std::string text;
  char buffer[4096];
  if (::lseek(fd, 0, SEEK_SET) < 0) return text;
  for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;)
    text.append(buffer, static_cast<std::size_t>(n));
  return text;
}

// "pid N\ncommand ...\n" -> (N, command); (0, "") when it is not that.
std::pair<long, std::string> parse(const std::string& text) {
  std::istringstream in(text);
  std::string word, command;
  long pid = 0;
  if (!(in >> word >> pid) || word != "pid") return {0, {}};
  std::getline(in, command);  // rest of the pid line
  std::getline(in, command);
  if (command.rfind("command ", 0) == 0) command = command.substr(8);
  return {pid, command};
}

bool alive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

}  // namespace

std::string own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string out;
  for (const char c : raw)
    out += c == '\0' ? ' ' : c;
  while (!out.empty() && out.back() == ' ')
    out.pop_back();
  return out;
}

FolderLock::FolderLock(const fs::path& folder, bool quiet) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    throw RunError(
        fmt::format("{}: cannot create the output folder: {}", folder.string(), ec.message()));
  const fs::path file = folder / kFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw RunError(
        fmt::format("{}: cannot create the lock file: {}", file.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const auto [pid, command] = parse(read_all(fd_));
    ::close(fd_);
    fd_ = -1;
    throw InputError(fmt::format(
        "{} is in use by another run (pid {}: {}); wait for it to end, or give this one another "
        "--out",
        folder.string(), pid > 0 ? std::to_string(pid) : "unknown",
        command.empty() ? "command unknown" : command));
  }
  // Ours. A record left behind names a process that ended without unlinking it.
  const auto [old_pid, old_command] = parse(read_all(fd_));
  if (old_pid > 0 && old_pid != ::getpid() && !quiet)
    fmt::print(stderr, "note: taking over {}: its run (pid {}{}{}) is {}\n", file.string(), old_pid,
               old_command.empty() ? "" : ": ", old_command,
               alive(old_pid) ? "no longer holding it" : "no longer running");
  const std::string record = fmt::format("pid {}\ncommand {}\n", ::getpid(), own_command_line());
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) < 0 ||
      ::write(fd_, record.data(), record.size()) != static_cast<ssize_t>(record.size()))
    throw RunError(
        fmt::format("{}: cannot write the lock file: {}", file.string(), std::strerror(errno)));
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  // Emptied, not removed: unlinking a flock'ed file races with a writer that opened it already.
  if (::ftruncate(fd_, 0) != 0) {
  }
  ::close(fd_);
}

}  // namespace agglo::app
