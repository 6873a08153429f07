#pragma once
// Running the apps from tests: a command line, its exit code and what it printed.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

namespace agglo::test {

struct AppResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `agglo-<name> <args>` through the shell, stderr folded into stdout.
inline AppResult run_app(const std::string& name, const std::string& args) {
  const std::string command = std::string(AGGLO_APP_DIR) + "/agglo-" + name + " " + args + " 2>&1";
  AppResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace agglo::test
