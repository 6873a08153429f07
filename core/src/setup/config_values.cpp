#include "config_values.hpp"

#include <cmath>
#include <sstream>

namespace agglo::config_detail {

// Shortest decimal text that reads back to the same double (exact like %.17g, but 0.4 stays
// "0.4"), always with a '.' or an exponent so TOML reads it back as a float.
std::string format_double(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 'n': inf, nan
  return text;
}

std::string quote(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      out += fmt::format("\\u{:04X}", byte);
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string describe(const toml::node& node) {
  if (const auto* s = node.as_string()) return quote(s->get());
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* d = node.as_floating_point()) return format_double(d->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i)
      out += (i ? ", " : "") + describe(*a->get(i));
    return out + "]";
  }
  if (node.is_table()) return "{...}";
  std::ostringstream out;  // dates and times
  node.visit([&out](const auto& value) { out << value; });
  return out.str();
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "a list";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

[[noreturn]] void fail_type(const toml::node& node, const Source& source,
                            std::string_view expected) {
  fail(source, fmt::format("expected {}, not {}", expected, type_name(node)));
}

std::string unit_suffix(std::string_view unit) {
  return unit.empty() ? std::string{} : fmt::format(" ({})", unit);
}

// Integers are accepted where a double is expected; nan and inf never are.
double read_double(const toml::node& node, const Source& source, const Range& range,
                   std::string_view unit) {
  double value = 0.0;
  if (const auto* d = node.as_floating_point()) {
    value = d->get();
  } else if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else {
    fail_type(node, source, "a number");
  }
  if (!std::isfinite(value))
    fail(source, fmt::format("must be a finite number{}", unit_suffix(unit)));
  if (!range.contains(value))
    fail(source, fmt::format("must be {}{}", range.text, unit_suffix(unit)));
  return value;
}

// A floating-point value is never accepted where an integer is expected, even when integral
// (5000.0): TOML keeps the two types apart, and so do we.
std::int64_t read_integer(const toml::node& node, const Source& source, std::int64_t lo,
                          std::int64_t hi) {
  const auto* i = node.as_integer();
  if (i == nullptr) {
    const bool integral =
        node.is_floating_point() && std::trunc(*node.value<double>()) == *node.value<double>();
    fail_type(node, source,
              integral ? "an integer (write it without '.0' or exponent)" : "an integer");
  }
  if (i->get() < lo) fail(source, fmt::format("must be >= {}", lo));
  if (i->get() > hi) fail(source, fmt::format("must be <= {}", hi));
  return i->get();
}

// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view text) {
  for (std::size_t k = 0; k < text.size();) {
    const auto lead = static_cast<unsigned char>(text[k]);
    const int length = lead < 0x80           ? 1
                       : (lead >> 5) == 0x6  ? 2
                       : (lead >> 4) == 0xe  ? 3
                       : (lead >> 3) == 0x1e ? 4
                                             : 0;
    if (length == 0 || k + length > text.size()) return false;
    std::uint32_t code = length == 1 ? lead : lead & (0x7f >> length);
    for (int m = 1; m < length; ++m) {
      const auto next = static_cast<unsigned char>(text[k + m]);
      if ((next >> 6) != 0x2) return false;
      code = (code << 6) | (next & 0x3f);
    }
    static constexpr std::uint32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < smallest[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff))
      return false;
    k += length;
  }
  return true;
}

// An override's text that is not one TOML value is taken as is, unchecked by the TOML parser; but
// TOML (what to_toml writes into run.json and checkpoints) holds only UTF-8, and a text that is not
// would make the run's own record unreadable.
std::string read_string(const toml::node& node, const Source& source) {
  std::string text;
  if (const auto* s = node.as_string()) {
    text = s->get();
  } else if (source.raw) {
    text = *source.raw;
  } else {
    fail_type(node, source, "a string");
  }
  if (!is_utf8(text)) fail(source, "must be UTF-8 text");
  return text;
}

}  // namespace agglo::config_detail
