#include "agglo/io/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"

namespace agglo::io {

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& fill) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  const std::string temporary = fmt::format("{}.tmp.{}", path, ::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError(fmt::format("cannot write {}: {}", temporary, std::strerror(errno)));
    try {
      fill(out);
    } catch (...) {
      out.close();
      std::remove(temporary.c_str());
      throw;
    }
    out.flush();
    if (!out) {
      const int err = errno;
      out.close();
      std::remove(temporary.c_str());
      throw RunError(fmt::format("writing {} failed: {}", path, std::strerror(err)));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temporary.c_str());
    throw RunError(fmt::format("cannot rename {} to {}: {}", temporary, path, std::strerror(err)));
  }
}

std::size_t remove_abandoned_temporaries(const std::string& dir) {
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) return 0;
  std::vector<std::filesystem::path> abandoned;
  // Never throws: an unreadable folder is skipped, a file gone meanwhile ends nothing.
  std::filesystem::recursive_directory_iterator it(
      dir, std::filesystem::directory_options::skip_permission_denied, error);
  for (; !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error)) {
    const std::filesystem::directory_entry& entry = *it;
    if (!entry.is_regular_file(error)) continue;
    const std::string name = entry.path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (at == std::string::npos) continue;
    // The writer's pid follows ".tmp." (a picture's temporary adds ".png").
    std::size_t digits = at + 5, end = digits;
    while (end < name.size() && name[end] >= '0' && name[end] <= '9')
      ++end;
    if (end == digits || (end != name.size() && name.substr(end) != ".png")) continue;
    const long pid = std::strtol(name.substr(digits, end - digits).c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    abandoned.push_back(entry.path());
  }
  std::size_t removed = 0;
  for (const auto& path : abandoned)
    removed += std::filesystem::remove(path, error) ? 1 : 0;
  return removed;
}

}  // namespace agglo::io
