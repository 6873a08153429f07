#pragma once
// Starting a child program of an app (agglo-run for a study point, gnuplot for a figure) with its
// input from /dev/null and its output and errors appended to a log file.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace agglo::app {

// Starts args[0] (a path, not looked up on PATH) with `args`, in `dir` (empty: this process's
// folder). Returns 0 and sets `pid`, or the error number of posix_spawn.
int spawn_logged(std::vector<std::string> args, const std::filesystem::path& log,
                 const std::filesystem::path& dir, pid_t& pid);

}  // namespace agglo::app
