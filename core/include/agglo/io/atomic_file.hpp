#pragma once
// Files are never left half-written under their final name: the content goes to a temporary file
// beside the target, is flushed and checked, and only then renamed over it (atomic on POSIX).
#include <functional>
#include <ostream>
#include <string>

namespace agglo::io {

// Writes the file through `fill`; throws RunError naming the file when any write fails, in which
// case the target is left as it was.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// Removes, under `dir` (recursively), the temporary files that writers killed mid-write left
// behind: names with ".tmp.<pid>" whose process no longer runs on this machine (a live writer's
// are kept; an output folder is written from one machine at a time). Returns how many it removed.
std::size_t remove_abandoned_temporaries(const std::string& dir);

}  // namespace agglo::io
