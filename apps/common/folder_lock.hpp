#pragma once
// One writer per output folder (a run writes into its own folder: docs/apps.md, "The experiment,
// step by step"). An app takes its --out folder before it writes anything there: DIR/.agglo.lock,
// locked with flock(2) and holding the owner's pid and command line. A second writer is refused at
// once (InputError, exit 2) naming the folder, the pid and the command that hold it. The kernel
// drops the lock when its process ends, however it ends (SIGKILL included), so a lock never
// outlives its run: a file left by a dead process is taken over, and the new owner says so.
// Readers (agglo-render, agglo-study --report-only) take no lock.
#include <filesystem>
#include <string>

namespace agglo::app {

class FolderLock {
 public:
  // Creates `folder` if needed and takes it for this process; `quiet` silences the take-over
  // note. Throws InputError when another live process holds it.
  FolderLock(const std::filesystem::path& folder, bool quiet);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static constexpr const char* kFileName = ".agglo.lock";

 private:
  int fd_ = -1;
};

// This process's command line, as the lock records it ("agglo-compress --out x ...").
std::string own_command_line();

}  // namespace agglo::app
