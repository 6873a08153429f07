// Configuration: files and `--set` overrides applied one after another onto a Config that starts
// from the defaults of config.hpp, so "later wins" holds per key with no merging of documents, and
// every value is checked where it was written, with that place in the message. The keys are in
// config_schema.cpp, the readers and checks of one value in config_values.cpp.
#include "agglo/setup/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>

#include "agglo/base/errors.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

#include "config_schema.hpp"
#include "config_values.hpp"

namespace agglo {
using namespace config_detail;

namespace {

// ---------------------------------------------------------------------------------------------
// Applying documents and overrides.

std::string location(std::string_view origin, const toml::node& node) {
  const auto line = node.source().begin.line;
  return line > 0 ? fmt::format("{}:{}", origin, line) : std::string(origin);
}

// A table's entries in the order they appear in the file (toml++ keeps them sorted by name), so the
// first problem reported is the first one written.
std::vector<std::pair<std::string_view, const toml::node*>> in_file_order(const toml::table& t) {
  std::vector<std::pair<std::string_view, const toml::node*>> entries;
  for (const auto& [key, node] : t)
    entries.emplace_back(key.str(), &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin < b.second->source().begin;
  });
  return entries;
}

void apply_section(Config& config, const Section& section, const toml::table& table,
                   std::string_view origin) {
  for (const auto& [name, node] : in_file_order(table)) {
    const Key* key = find_key(section, name);
    if (key == nullptr)
      throw InputError(
          fmt::format("{}: {}", location(origin, *node), unknown_key_message(section, name)));
    const Source source{
        fmt::format("{}: {}.{} = {}", location(origin, *node), section.name, name, describe(*node)),
        std::nullopt};
    key->read(config, *node, source);
  }
}

void apply_document(Config& config, const toml::table& document, std::string_view origin) {
  for (const auto& [name, node] : in_file_order(document)) {
    const Section* section = find_section(name);
    const auto* table = node->as_table();
    if (section == nullptr && table == nullptr)
      throw InputError(fmt::format("{}: key '{}' is outside any section (known sections: {})",
                                   location(origin, *node), name, known_sections()));
    if (section == nullptr)
      throw InputError(
          fmt::format("{}: {}", location(origin, *node), unknown_section_message(name)));
    if (table == nullptr)
      throw InputError(fmt::format("{}: '{}' must be a section [{}], not {}",
                                   location(origin, *node), name, name, type_name(*node)));
    apply_section(config, *section, *table, origin);
  }
}

void apply_text(Config& config, std::string_view text, const std::string& origin) {
  toml::table document;
  try {
    document = toml::parse(text, std::string_view{origin});
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", origin, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  apply_document(config, document, origin);
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(
        fmt::format("{}: cannot read the configuration file: it is a directory", path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        fmt::format("{}: cannot read the configuration file: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw InputError(fmt::format("{}: error while reading the configuration file", path));
  return text.str();
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

// The value of an override as TOML (`2e-10`, `"local"`, `[0, 0.5]`, `true`); a text that is not one
// TOML value stays a string.
toml::table parse_override_value(std::string_view value) {
  try {
    toml::table doc = toml::parse(fmt::format("v = {}", value), std::string_view{"--set"});
    if (doc.size() == 1 && doc.contains("v")) return doc;
  } catch (const toml::parse_error&) {
  }
  toml::table doc;
  doc.insert("v", std::string(value));
  return doc;
}

void apply_override(Config& config, const std::string& text, const std::string& subject) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError(
        fmt::format("{}: expected section.key=value (e.g. contact.friction=0.5)", subject));
  const std::string_view path = trim(std::string_view(text).substr(0, eq));
  const std::string_view value = trim(std::string_view(text).substr(eq + 1));
  const auto dot = path.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == path.size())
    throw InputError(fmt::format(
        "{}: the key must name its section, as in section.key=value (known sections: {})", subject,
        known_sections()));
  const std::string_view section_name = path.substr(0, dot);
  const std::string_view key_name = path.substr(dot + 1);
  const Section* section = find_section(section_name);
  if (section == nullptr)
    throw InputError(fmt::format("{}: {}", subject, unknown_section_message(section_name)));
  const Key* key = find_key(*section, key_name);
  if (key == nullptr)
    throw InputError(fmt::format("{}: {}", subject, unknown_key_message(*section, key_name)));
  const toml::table doc = parse_override_value(value);
  key->read(config, *doc.get("v"), Source{subject, std::string(value)});
}

void apply_override(Config& config, const std::string& text) {
  apply_override(config, text, fmt::format("--set {}", text));
}

// The checks that involve more than one key, once every file and override is applied.
void finish(Config& config) {
  LiquidConfig& l = config.liquid;
  const bool ratio_given = !std::isnan(l.volume_ratio);
  if (!ratio_given) l.volume_ratio = LiquidConfig{}.volume_ratio;
  if (l.amount == LiquidAmount::debonding_distance) {
    if (!l.debonding_distance)
      throw InputError(
          "liquid.amount = \"debonding_distance\" needs liquid.debonding_distance (h_max at "
          "activation as a fraction of d_max, in (0, 1), e.g. 0.1)");
    if (ratio_given)
      throw InputError(fmt::format(
          "liquid.volume_ratio = {} and liquid.debonding_distance = {} both give the amount of "
          "liquid; liquid.amount = \"debonding_distance\" uses only the second: remove "
          "liquid.volume_ratio (or set it to \"auto\")",
          format_double(l.volume_ratio), format_double(*l.debonding_distance)));
  } else if (l.debonding_distance) {
    throw InputError(fmt::format(
        "liquid.debonding_distance = {} is given but liquid.amount = \"volume_ratio\" ignores "
        "it: set liquid.amount = \"debonding_distance\" (and leave liquid.volume_ratio out), or "
        "remove liquid.debonding_distance",
        format_double(*l.debonding_distance)));
  }
}

Config unfinished_config() {
  Config config;
  config.liquid.volume_ratio = kNotGiven;
  return config;
}

}  // namespace

void apply_liquid_amount(Config& config, const std::string& item, const std::string& subject) {
  const auto eq = item.find('=');
  const std::string_view name = trim(std::string_view(item).substr(0, eq));
  const std::string_view value =
      eq == std::string::npos ? std::string_view{} : trim(std::string_view(item).substr(eq + 1));
  const bool ratio = name == "volume_ratio", distance = name == "debonding_distance";
  if (eq == std::string::npos || !(ratio || distance) || value.empty())
    throw InputError(fmt::format(
        "{}: \"{}\" must be \"volume_ratio=X\" (X >= 0) or \"debonding_distance=X\" (X in "
        "(0, 1), a fraction of d_max)",
        subject, item));
  const toml::table doc = parse_override_value(value);
  const Source source{fmt::format("{} (liquid.{})", subject, name), std::string(value)};
  if (ratio) {
    config.liquid.amount = LiquidAmount::volume_ratio;
    config.liquid.volume_ratio = read_double(*doc.get("v"), source, non_negative, "");
    config.liquid.debonding_distance.reset();
  } else {
    config.liquid.amount = LiquidAmount::debonding_distance;
    config.liquid.debonding_distance =
        read_double(*doc.get("v"), source, debonding_range, "a fraction of d_max");
    config.liquid.volume_ratio = LiquidConfig{}.volume_ratio;
  }
}

std::vector<std::pair<std::string, std::string>> variant_overrides(const std::string& item,
                                                                   const std::string& subject) {
  std::vector<std::pair<std::string, std::string>> out;
  std::string_view rest = item;
  while (!(rest = trim(rest)).empty()) {
    const std::string_view token = rest.substr(0, rest.find_first_of(" \t"));
    rest.remove_prefix(token.size());
    const auto eq = token.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == token.size())
      throw InputError(fmt::format(
          "{}: \"{}\": each setting must be section.key=value (several separated by spaces, "
          "e.g. \"contact.damping_ratio=0.2 run.spring_safety=0.2\")",
          subject, token));
    out.emplace_back(std::string(token.substr(0, eq)), std::string(token.substr(eq + 1)));
  }
  if (out.empty())
    throw InputError(fmt::format(
        "{}: the item is empty; give section.key=value (the configuration itself is always run, "
        "as the variant \"base\")",
        subject));
  return out;
}

void apply_variant(Config& config, const std::string& item, const std::string& subject) {
  for (const auto& [key, value] : variant_overrides(item, subject)) {
    const std::string section = key.substr(0, key.find('.'));
    std::string why;
    if (section == "particles" || section == "pack" || section == "granule")
      why =
          "it changes the packing or the granule, and the variants of a study compress the same "
          "granules: run one study per value instead (--set on the command line)";
    else if (section == "study" || section == "slurm")
      why = "a variant is one compression, not a study";
    else if (key == "contact.friction")
      why = "the friction is a dimension of the grid: list it in study.friction";
    else if (key == "run.seed")
      why = "the seed picks the granule; the samples of a study give its scatter";
    else if (key == "liquid.amount" || key == "liquid.volume_ratio" ||
             key == "liquid.debonding_distance")
      why = "the amount of liquid is a dimension of the grid: list it in study.liquid";
    if (!why.empty()) throw InputError(fmt::format("{}: {} cannot vary: {}", subject, key, why));
    apply_override(config, key + "=" + value, fmt::format("{} ({})", subject, key));
  }
}

double CapillaryConfig::kappa_value() const {
  return kappa ? *kappa : 2.0 * std::numbers::pi * surface_tension * std::cos(contact_angle);
}

Config load_config(const std::vector<std::string>& files,
                   const std::vector<std::string>& overrides) {
  Config config = unfinished_config();
  for (const auto& file : files)
    apply_text(config, read_file(file), file);
  for (const auto& text : overrides)
    apply_override(config, text);
  finish(config);
  return config;
}

Config parse_config(const std::string& toml_text, const std::string& origin) {
  Config config = unfinished_config();
  apply_text(config, toml_text, origin);
  finish(config);
  return config;
}

std::string to_toml(const Config& config) {
  std::string out =
      "# Agglo configuration: every key of docs/config.md with its resolved value (SI units).\n";
  for (const auto& section : schema()) {
    std::string keys;
    for (const auto& key : section.keys) {
      const auto value = key.write(config);
      if (value && !(key.omitted_at_default && value == key.write(Config{})))
        keys += fmt::format("{} = {}\n", key.name, *value);
    }
    if (keys.empty() && section.omitted_when_empty) continue;
    out += fmt::format("\n[{}]\n{}", section.name, keys);
  }
  return out;
}

bool same_configuration_text(const std::string& a, const std::string& b) {
  // The heading line of to_toml, whatever its wording when the file was written.
  const auto body = [](const std::string& text) -> std::string_view {
    const std::string_view v(text);
    if (!v.starts_with("# Agglo configuration:")) return v;
    const std::size_t end = v.find('\n');
    return end == std::string_view::npos ? std::string_view() : v.substr(end + 1);
  };
  return body(a) == body(b);
}

std::string config_reference() {
  std::string out =
      "# Configuration keys\n\n"
      "Every key Agglo reads: its default, the values it takes and what it is (the model behind "
      "them: [model.md](model.md)). SI units.\nGenerated from the schema in "
      "`core/src/setup/config_schema.cpp`, where every "
      "default and check is written\nonce, by `agglo-run --config-reference > docs/config.md`; a "
      "test "
      "(`ConfigReference.DocsConfigMdIsCurrent`)\nfails when this file falls behind it. A "
      "configuration file sets keys by section\n(`[contact]` then `friction = 0.5`), the command "
      "line by `--set contact.friction=0.5`;\n`\"auto\"` unsets an optional key to its "
      "automatic value.\n";
  const Config defaults;
  for (const auto& section : schema()) {
    out += fmt::format("\n## [{}]\n\n| key | default | allowed | what it is |\n|---|---|---|---|\n",
                       section.name);
    for (const auto& key : section.keys) {
      const auto value = key.write(defaults);
      out += fmt::format("| `{}` | {} | {} | {} |\n", key.name,
                         value ? fmt::format("`{}`", *value)
                         : key.allowed.find("\"auto\"") != std::string::npos ? "`\"auto\"`"
                                                                             : "unset",
                         key.allowed, key.doc);
    }
  }
  return out;
}

std::optional<std::string> setting_text(const Config& config, const std::string& key) {
  const auto dot = key.find('.');
  const Section* section = find_section(std::string_view(key).substr(0, dot));
  const Key* k = section && dot != std::string::npos
                     ? find_key(*section, std::string_view(key).substr(dot + 1))
                     : nullptr;
  if (k == nullptr) return std::nullopt;
  return k->write(config);
}

std::string to_string(LiquidMode mode) {
  return choice_name(mode, liquid_choices);
}
std::string to_string(LiquidAmount amount) {
  return choice_name(amount, amount_choices);
}
std::string to_string(MeanRadius mean) {
  return choice_name(mean, mean_radius_choices);
}
std::string to_string(MassScaling scaling) {
  return choice_name(scaling, mass_scaling_choices);
}

std::string to_string(Experiment experiment) {
  return choice_name(experiment, experiment_choices);
}

}  // namespace agglo
