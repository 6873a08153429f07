// The schema: every section and key of the configuration (docs/config.md), each key knowing how
// to read, check and write its value. The one home of every default's check; config.cpp applies
// files and overrides through it.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agglo/setup/config.hpp"
#include "config_values.hpp"

namespace agglo::config_detail {

using Reader = std::function<void(Config&, const toml::node&, const Source&)>;
using Writer = std::function<std::optional<std::string>(const Config&)>;  // nullopt: omit

struct Key {
  std::string_view name;
  Reader read;
  Writer write;
  // Left out of to_toml at its default value, so that the stage records (inputs.toml) written
  // before the key existed still match.
  bool omitted_at_default = false;
  std::string allowed = {};   // the values it takes, as its errors say ("> 0 (N/m)")
  std::string_view doc = {};  // one line: what it is (docs/config.md)
};

struct Section {
  std::string_view name;
  std::vector<Key> keys;
  // Left out of to_toml, header and all, when it writes no key: a section added after runs were
  // recorded, all of whose keys are omitted at their defaults.
  bool omitted_when_empty = false;
};

constexpr Choice<LiquidMode> liquid_choices[] = {{"uniform", LiquidMode::uniform},
                                                 {"local", LiquidMode::local}};
constexpr Choice<LiquidAmount> amount_choices[] = {
    {"volume_ratio", LiquidAmount::volume_ratio},
    {"debonding_distance", LiquidAmount::debonding_distance}};
constexpr Choice<MassScaling> mass_scaling_choices[] = {{"none", MassScaling::none},
                                                        {"damping", MassScaling::damping}};
constexpr Choice<Experiment> experiment_choices[] = {{"compression", Experiment::compression},
                                                     {"impact", Experiment::impact}};
constexpr Choice<MeanRadius> mean_radius_choices[] = {{"number", MeanRadius::number},
                                                      {"volume", MeanRadius::volume}};

// While a configuration loads, liquid.volume_ratio is NaN until a file or override gives it (or
// after "auto"), so that finish() can tell a given ratio from the default: liquid.amount =
// "debonding_distance" with a ratio given too is a slip (which amount was meant?), refused.
constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();
constexpr Range debonding_range{0.0, 1.0, true, true, "in (0, 1)"};

const std::vector<Section>& schema();
const Section* find_section(std::string_view name);
const Key* find_key(const Section& section, std::string_view name);
std::string unknown_key_message(const Section& section, std::string_view key);
std::string known_sections();  // "[particles], [contact], ..."
std::string unknown_section_message(std::string_view name);

}  // namespace agglo::config_detail
