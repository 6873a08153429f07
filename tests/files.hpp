#pragma once
// Whole files as text, for the tests that compare outputs byte for byte or write inputs.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace agglo::test {

// The file's bytes; empty when it cannot be read.
inline std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `text` to the file, making its folder first.
inline void write_all(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace agglo::test
