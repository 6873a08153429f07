// Reading, checking and writing one configuration value: where it came from (a file's line or an
// override), the readers of numbers, integers, strings, choices and lists with their range
// checks, and the shortest text that reads back to the same value. The schema
// (config_schema.hpp) builds every key from these; nothing here knows a key.
#pragma once

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agglo/base/errors.hpp"

namespace agglo::config_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Where a value came from. `subject` starts every message about it: "config.toml:12: contact.k_n =
// -5" for a file, "--set contact.k_n=-5" for an override. `raw` is an override's text after '=',
// which string-valued keys take as is (so `slurm.time_limit=01:00:00` stays a string).
struct Source {
  std::string subject;
  std::optional<std::string> raw;
};

[[noreturn]] inline void fail(const Source& source, std::string_view what) {
  throw InputError(fmt::format("{}: {}", source.subject, what));
}

// ---------------------------------------------------------------------------------------------
// Formatting values: for messages and for to_toml.

// Shortest decimal text that reads back to the same double (exact like %.17g, but 0.4 stays
// "0.4"), always with a '.' or an exponent so TOML reads it back as a float.
std::string format_double(double value);
std::string quote(std::string_view text);

template <class T, class Format>
std::string format_list(const std::vector<T>& items, Format format) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i)
    out += (i ? ", " : "") + format(items[i]);
  return out + "]";
}

std::string describe(const toml::node& node);
std::string_view type_name(const toml::node& node);
[[noreturn]] void fail_type(const toml::node& node, const Source& source,
                            std::string_view expected);

// ---------------------------------------------------------------------------------------------
// Reading and checking one value.

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  std::string_view text;  // "> 0", "in [0, pi/2)"
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};
constexpr Range positive{0.0, kInf, true, false, "> 0"};
constexpr Range non_negative{0.0, kInf, false, false, ">= 0"};
constexpr Range at_least_one{1.0, kInf, false, false, ">= 1"};

std::string unit_suffix(std::string_view unit);
// Integers are accepted where a double is expected; nan and inf never are.
double read_double(const toml::node& node, const Source& source, const Range& range,
                   std::string_view unit);
// A floating-point value is never accepted where an integer is expected, even when integral
// (5000.0): TOML keeps the two types apart, and so do we.
std::int64_t read_integer(const toml::node& node, const Source& source, std::int64_t lo,
                          std::int64_t hi);
// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view text);
// An override's text that is not one TOML value is taken as is, unchecked by the TOML parser; but
// TOML (what to_toml writes into run.json and checkpoints) holds only UTF-8, and a text that is not
// would make the run's own record unreadable.
std::string read_string(const toml::node& node, const Source& source);

template <class Enum>
struct Choice {
  std::string_view name;
  Enum value;
};

template <class Enum, std::size_t N>
Enum read_choice(const toml::node& node, const Source& source, const Choice<Enum> (&choices)[N]) {
  const std::string name = read_string(node, source);
  for (const auto& choice : choices)
    if (choice.name == name) return choice.value;
  std::string allowed;
  for (const auto& choice : choices)
    allowed += (allowed.empty() ? "" : ", ") + quote(choice.name);
  fail(source, fmt::format("must be one of {}", allowed));
}

template <class Enum, std::size_t N>
std::string choice_name(Enum value, const Choice<Enum> (&choices)[N]) {
  for (const auto& choice : choices)
    if (choice.value == value) return std::string(choice.name);
  return "?";
}

// A list; a single value stands for a list of one (`--set study.friction=0.3`). Items are counted
// from 1 in messages.
template <class T, class ReadItem>
std::vector<T> read_list(const toml::node& node, const Source& source, ReadItem read_item) {
  std::vector<T> out;
  const auto* array = node.as_array();
  if (array == nullptr) {
    out.push_back(read_item(node, source));
    return out;
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& item = *array->get(i);
    const Source item_source{fmt::format("{}: item {} ({})", source.subject, i + 1, describe(item)),
                             std::nullopt};
    out.push_back(read_item(item, item_source));
  }
  return out;
}

}  // namespace agglo::config_detail
