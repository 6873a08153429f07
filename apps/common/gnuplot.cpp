#include "gnuplot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "spawn.hpp"

namespace agglo::app {

namespace fs = std::filesystem;

std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate))
      return candidate.string();
  }
  return "";
}

std::string gnuplot_preamble(const std::string& app, const std::string& name,
                             const std::string& what, const std::string& data, int width,
                             int height) {
  return fmt::format(
      "# {}: {}\n"
      "# Data: {} beside this file. Redraw with `gnuplot {}.gp` in this folder.\n"
      "if (!exists(\"outfile\")) outfile = \"{}.png\"\n"
      "set encoding utf8\n"
      "if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {{\n"
      "  set terminal pngcairo size {},{} enhanced font \"sans,12\"\n"
      "}} else {{\n"
      "  set terminal png size {},{}\n"
      "}}\n"
      "set output outfile\n"
      "set grid\n",
      app, what, data, name, name, width, height, width, height);
}

int run_gnuplot(const std::string& program, const fs::path& dir, const std::string& name,
                const fs::path& log) {
  pid_t pid = 0;
  const int error = spawn_logged(
      {program, "-e", fmt::format("outfile='{}.png.partial'", name), name + ".gp"}, log, dir, pid);
  if (error != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const fs::path partial = dir / (name + ".png.partial");
  std::error_code ec;
  if (code != 0 || !fs::exists(partial, ec) || fs::file_size(partial, ec) == 0) {
    fs::remove(partial, ec);
    return code != 0 ? code : 1;  // "succeeded" without a picture is a failure too
  }
  fs::rename(partial, dir / (name + ".png"), ec);
  return ec ? 1 : 0;
}

}  // namespace agglo::app
