#include "run_files.hpp"

#include "agglo/io/atomic_file.hpp"

namespace agglo::app {

std::string checkpoint_path(const std::string& dir) {
  return dir + "/checkpoint/state.ckpt";
}

void write_json(const std::string& path, const nlohmann::json& j) {
  io::write_file_atomically(path, [&](std::ostream& s) { s << j.dump(2) << "\n"; });
}

}  // namespace agglo::app
