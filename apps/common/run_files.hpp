#pragma once
// Files every experiment app writes the same way: its checkpoint's place and its JSON records.
#include <string>

#include <nlohmann/json.hpp>

namespace agglo::app {

// DIR/checkpoint/state.ckpt, where a run checkpoints and --resume DIR reads.
std::string checkpoint_path(const std::string& dir);

// The JSON, indented, written under a temporary name and renamed once whole.
void write_json(const std::string& path, const nlohmann::json& j);

}  // namespace agglo::app
