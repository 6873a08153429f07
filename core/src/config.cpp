// Configuration: the schema of SPEC §7 as one table of keys, each knowing how to read, check and
// write its value. Files and `--set` overrides are applied one after another onto a Config that
// starts from the defaults of config.hpp, so "later wins" holds per key with no merging of
// documents, and every value is checked where it was written, with that place in the message.
#include "agglo/config.hpp"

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

#include "agglo/errors.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Where a value came from. `subject` starts every message about it: "config.toml:12: contact.k_n =
// -5" for a file, "--set contact.k_n=-5" for an override. `raw` is an override's text after '=',
// which string-valued keys take as is (so `slurm.time_limit=01:00:00` stays a string).
struct Source {
  std::string subject;
  std::optional<std::string> raw;
};

[[noreturn]] void fail(const Source& source, std::string_view what) {
  throw InputError(fmt::format("{}: {}", source.subject, what));
}

// ---------------------------------------------------------------------------------------------
// Formatting values: for messages and for to_toml.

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

template <class T, class Format>
std::string format_list(const std::vector<T>& items, Format format) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i)
    out += (i ? ", " : "") + format(items[i]);
  return out + "]";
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

template <class Enum>
struct Choice {
  std::string_view name;
  Enum value;
};
constexpr Choice<LiquidMode> liquid_choices[] = {{"uniform", LiquidMode::uniform},
                                                 {"local", LiquidMode::local}};
constexpr Choice<LiquidAmount> amount_choices[] = {
    {"volume_ratio", LiquidAmount::volume_ratio},
    {"debonding_distance", LiquidAmount::debonding_distance}};
constexpr Choice<MassScaling> mass_scaling_choices[] = {{"none", MassScaling::none},
                                                        {"damping", MassScaling::damping}};
constexpr Choice<MeanRadius> mean_radius_choices[] = {{"number", MeanRadius::number},
                                                      {"volume", MeanRadius::volume}};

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

// ---------------------------------------------------------------------------------------------
// The schema: every section and key of SPEC §7.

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

// The key with its one-line description.
Key doc(Key key, std::string_view text) {
  key.doc = text;
  return key;
}
// The key with what it takes said otherwise than its reader says it.
Key allowing(Key key, std::string text) {
  key.allowed = std::move(text);
  return key;
}

struct Section {
  std::string_view name;
  std::vector<Key> keys;
};

template <class S>
Key real_key(std::string_view name, S Config::*section, double S::*field, Range range,
             std::string_view unit) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field = read_double(n, s, range, unit);
          },
          [=](const Config& c) { return format_double((c.*section).*field); }};
  key.allowed = fmt::format("a number {}{}", range.text, unit_suffix(unit));
  return key;
}

// An optional number; the string "auto" unsets it (the default that config.hpp describes).
// `write_auto`: to_toml writes an unset value as "auto" rather than leaving the key out.
template <class S>
Key optional_real_key(std::string_view name, S Config::*section, std::optional<double> S::*field,
                      Range range, std::string_view unit, bool write_auto) {
  Key key{
      name,
      [=](Config& c, const toml::node& n, const Source& s) {
        auto& value = (c.*section).*field;
        if (n.is_number()) {
          value = read_double(n, s, range, unit);
        } else if ((n.is_string() || s.raw) && read_string(n, s) == "auto") {
          value.reset();
        } else {
          fail(s, fmt::format("expected a number {}{} or \"auto\"", range.text, unit_suffix(unit)));
        }
      },
      [=](const Config& c) -> std::optional<std::string> {
        const auto& value = (c.*section).*field;
        if (value) return format_double(*value);
        if (write_auto) return std::string("\"auto\"");
        return std::nullopt;
      }};
  key.allowed = fmt::format("a number {}{} or \"auto\"", range.text, unit_suffix(unit));
  return key;
}

template <class S>
Key integer_key(std::string_view name, S Config::*section, int S::*field, int lo) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field =
                static_cast<int>(read_integer(n, s, lo, std::numeric_limits<int>::max()));
          },
          [=](const Config& c) { return fmt::format("{}", (c.*section).*field); }};
  key.allowed = fmt::format("an integer >= {}", lo);
  return key;
}

template <class S>
Key boolean_key(std::string_view name, S Config::*section, bool S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            if (!n.is_boolean()) fail_type(n, s, "true or false");
            (c.*section).*field = *n.value<bool>();
          },
          [=](const Config& c) { return std::string((c.*section).*field ? "true" : "false"); }};
  key.allowed = "true or false";
  return key;
}

template <class S>
Key string_key(std::string_view name, S Config::*section, std::string S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field = read_string(n, s);
          },
          [=](const Config& c) { return quote((c.*section).*field); }};
  key.allowed = "a string";
  return key;
}

template <class S, class Enum, std::size_t N>
Key choice_key(std::string_view name, S Config::*section, Enum S::*field,
               const Choice<Enum> (&choices)[N]) {
  Key key{
      name,
      [=, &choices](Config& c, const toml::node& n, const Source& s) {
        (c.*section).*field = read_choice(n, s, choices);
      },
      [=, &choices](const Config& c) { return quote(choice_name((c.*section).*field, choices)); }};
  for (const auto& choice : choices)
    key.allowed += (key.allowed.empty() ? "one of " : ", ") + quote(choice.name);
  return key;
}

template <class S>
Key real_list_key(std::string_view name, S Config::*section, std::vector<double> S::*field,
                  Range range) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field =
                read_list<double>(n, s, [&](const toml::node& item, const Source& item_source) {
                  return read_double(item, item_source, range, "");
                });
          },
          [=](const Config& c) { return format_list((c.*section).*field, format_double); }};
  key.allowed = fmt::format("a list of numbers, each {}", range.text);
  return key;
}

template <class S>
Key string_list_key(std::string_view name, S Config::*section, std::vector<std::string> S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            // A --set text is one string only when it is not a TOML list.
            const Source item_source{s.subject, n.is_array() ? std::nullopt : s.raw};
            (c.*section).*field = read_list<std::string>(n, item_source, read_string);
          },
          [=](const Config& c) {
            return format_list((c.*section).*field, [](const std::string& v) { return quote(v); });
          }};
  key.allowed = "a list of strings";
  return key;
}

Key seed_key() {
  Key key{"seed",
          [](Config& c, const toml::node& n, const Source& s) {
            c.run.seed = static_cast<std::uint64_t>(
                read_integer(n, s, 0, std::numeric_limits<std::int64_t>::max()));
          },
          [](const Config& c) { return fmt::format("{}", c.run.seed); }};
  key.allowed = "an integer >= 0";
  return key;
}

// While a configuration loads, liquid.volume_ratio is NaN until a file or override gives it (or
// after "auto"), so that finish() can tell a given ratio from the default: liquid.amount =
// "debonding_distance" with a ratio given too is a slip (which amount was meant?), refused.
constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();
constexpr Range debonding_range{0.0, 1.0, true, true, "in (0, 1)"};

Key volume_ratio_key() {
  Key key{"volume_ratio",
          [](Config& c, const toml::node& n, const Source& s) {
            if (!n.is_number() && (n.is_string() || s.raw) && read_string(n, s) == "auto")
              c.liquid.volume_ratio = kNotGiven;
            else
              c.liquid.volume_ratio = read_double(n, s, non_negative, "");
          },
          [](const Config& c) -> std::optional<std::string> {
            if (c.liquid.amount != LiquidAmount::volume_ratio) return std::nullopt;
            return format_double(c.liquid.volume_ratio);
          }};
  key.allowed = "a number >= 0 (with liquid.amount = \"volume_ratio\")";
  return key;
}

// A [study] list of strings whose every item is checked where it is written, by `check` on a
// scratch configuration (study.liquid as the key it names would be, study.variants as `--set`).
using ItemCheck = void (*)(Config&, const std::string&, const std::string&);
Key checked_item_list_key(std::string_view name, std::vector<std::string> StudyConfig::*field,
                          ItemCheck check) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            const Source item_source{s.subject, n.is_array() ? std::nullopt : s.raw};
            std::vector<std::string> items = read_list<std::string>(n, item_source, read_string);
            for (std::size_t i = 0; i < items.size(); ++i) {
              Config scratch;
              check(scratch, items[i],
                    items.size() > 1 ? fmt::format("{}: item {}", s.subject, i + 1) : s.subject);
            }
            c.study.*field = std::move(items);
          },
          [=](const Config& c) {
            return format_list(c.study.*field, [](const std::string& v) { return quote(v); });
          }};
  key.allowed = "a list of strings, each checked as the key it sets";
  return key;
}

// Added after studies were run: left out of to_toml at its default (Key::omitted_at_default).
Key spring_safety_key() {
  Key key = real_key("spring_safety", &Config::run, &RunConfig::spring_safety,
                     Range{0.0, 0.5, true, false, "in (0, 0.5]"}, "");
  key.omitted_at_default = true;
  return key;
}

// A law's name, one of List's (laws/law_list.hpp: capillary.law, contact.damping, contact.normal,
// contact.tangential). Added after studies were run, so left out of to_toml at its default.
template <class List, class S>
Key law_key(std::string_view name, S Config::*section, std::string S::*field) {
  std::string allowed;
  for (const std::string& law : law_names<List>())
    allowed += (allowed.empty() ? "" : ", ") + quote(law);
  Key key{
      name,
      [=](Config& c, const toml::node& n, const Source& s) {
        const std::string law = read_string(n, s);
        if (law_index<List>(law) == std::tuple_size_v<List>)
          fail(s, fmt::format("must be one of {}", allowed));
        (c.*section).*field = law;
      },
      [=](const Config& c) -> std::optional<std::string> { return quote((c.*section).*field); }};
  key.allowed = "one of " + allowed;
  key.omitted_at_default = true;
  return key;
}

// Added after studies were run: left out of to_toml at its default, so that the records
// (inputs.toml) of finished runs still match.
Key omitted_at_default(Key key) {
  key.omitted_at_default = true;
  return key;
}

// A key that every run's records (inputs.toml) have held since before its values were laws.
Key recorded_at_default(Key key) {
  key.omitted_at_default = false;
  return key;
}

// A parameter that a law declares in its own file (laws/law_parameter.hpp), its key with the
// default, range, unit and line of doc written there.
Key law_parameter_key(const LawParameter& p) {
  const Range range{p.lo, p.hi, p.lo_open, p.hi_open, p.allowed};
  Key key{p.key,
          [&p, range](Config& c, const toml::node& n, const Source& s) {
            c.law_parameters.set(p, read_double(n, s, range, p.unit));
          },
          [&p](const Config& c) -> std::optional<std::string> {
            return format_double(c.law_parameters[p]);
          }};
  key.omitted_at_default = !p.recorded_at_default;
  key.allowed = fmt::format("a number {}{}", p.allowed, unit_suffix(p.unit));
  key.doc = p.doc;
  return key;
}

// The sections of the schema, each followed by the laws' parameters that belong to it (but for
// one the schema places itself, by law_parameter_key, where records have always had it).
std::vector<Section> with_law_parameters(std::vector<Section> sections) {
  for (const LawParameter* p : law_parameters()) {
    const auto section = std::find_if(sections.begin(), sections.end(),
                                      [&](const Section& s) { return s.name == p->section; });
    if (section == sections.end()) std::abort();  // a law's key in no section: a programming error
    const bool placed = std::any_of(section->keys.begin(), section->keys.end(),
                                    [&](const Key& k) { return k.name == p->key; });
    if (!placed) section->keys.push_back(law_parameter_key(*p));
  }
  return sections;
}

std::vector<Section> make_schema() {
  using C = Config;
  constexpr double half_pi = std::numbers::pi / 2;
  return {
      {"particles",
       {doc(real_key("d_max", &C::particles, &ParticlesConfig::d_max, positive, "m"),
            "largest particle diameter d_max (Table 1: 10 µm)"),
        doc(real_key("size_ratio", &C::particles, &ParticlesConfig::size_ratio, at_least_one, ""),
            "d_max / d_min; diameters uniform in volume fraction between them (SPEC §4)"),
        doc(real_key("density", &C::particles, &ParticlesConfig::density, positive, "kg/m^3"),
            "solid density")}},
      {"contact",
       {doc(real_key("k_n", &C::contact, &ContactConfig::k_n, positive, "N/m"),
            "normal stiffness of the linear spring (eq. 1)"),
        doc(real_key("k_t", &C::contact, &ContactConfig::k_t, positive, "N/m"),
            "tangential stiffness (eq. 5)"),
        doc(real_key("gamma_n", &C::contact, &ContactConfig::gamma_n, non_negative, "N s/m"),
            "normal dashpot while in contact (its use depends on contact.damping)"),
        doc(real_key("gamma_t", &C::contact, &ContactConfig::gamma_t, non_negative, "N s/m"),
            "tangential dashpot (its use depends on contact.damping)"),
        doc(real_key("friction", &C::contact, &ContactConfig::friction, non_negative, ""),
            "Coulomb friction mu between particles"),
        doc(recorded_at_default(
                law_key<DampingLaws>("damping", &C::contact, &ContactConfig::damping)),
            "the dashpots: Table 1's gamma, 2 zeta sqrt(k m*), or gamma capped there (SPEC §2); "
            "under Hertz or Mindlin k is their stiffness at an overlap of 1 % of R*"),
        // zeta, the damping laws' own (laws/damping.hpp), where it stood before laws owned it:
        // the stage records of runs under Hertz (contact.normal written) keep matching.
        law_parameter_key(kDampingRatio),
        doc(law_key<NormalLaws>("normal", &C::contact, &ContactConfig::normal),
            "the normal elastic force: the paper's linear spring k_n, or Hertz's (E, nu; SPEC "
            "§2, \"Other laws\")"),
        doc(law_key<TangentialLaws>("tangential", &C::contact, &ContactConfig::tangential),
            "the tangential stiffness: the paper's constant k_t, or Mindlin's 8 G* a")}},
      {"capillary",
       {doc(law_key<BridgeLaws>("law", &C::capillary, &CapillaryConfig::law),
            "the capillary bridge's force law: the paper's (eq. 2-4) or Willett et al.'s"),
        doc(optional_real_key("kappa", &C::capillary, &CapillaryConfig::kappa, non_negative, "N/m",
                              false),
            "prefactor of the paper's bridge force in contact, -kappa sqrt(R_i R_j); \"auto\": "
            "2 pi gamma_s cos(theta)"),
        doc(real_key("surface_tension", &C::capillary, &CapillaryConfig::surface_tension,
                     non_negative, "N/m"),
            "gamma_s: sets sigma_c = gamma_s / <R>, kappa's default and Willett's force"),
        doc(real_key("contact_angle", &C::capillary, &CapillaryConfig::contact_angle,
                     Range{0.0, half_pi, false, true, "in [0, pi/2)"}, "rad"),
            "theta: the rupture distance (eq. 3) and cos(theta) of the force")}},
      {"liquid",
       {doc(choice_key("amount", &C::liquid, &LiquidConfig::amount, amount_choices),
            "how the total liquid V_L is given (SPEC §3)"),
        doc(volume_ratio_key(), "V_L over the granule's solid volume"),
        doc(optional_real_key("debonding_distance", &C::liquid, &LiquidConfig::debonding_distance,
                              debonding_range, "a fraction of d_max", false),
            "the uniform rule's rupture distance at activation (with liquid.amount = "
            "\"debonding_distance\")"),
        doc(choice_key("mode", &C::liquid, &LiquidConfig::mode, liquid_choices),
            "how the liquid is shared out: homogeneously every update, or kept by the bonds"),
        doc(integer_key("update_every", &C::liquid, &LiquidConfig::update_every, 1),
            "steps between liquid updates")}},
      {"measure",
       {doc(
           choice_key("mean_radius", &C::measure, &MeasureConfig::mean_radius, mean_radius_choices),
           "the mean radius <R> of sigma_c = gamma_s / <R> in peak_stress_ratio (SPEC §4.4)")}},
      {"pack",
       {doc(integer_key("particles", &C::pack, &PackConfig::particles, 2),
            "particles in the packing box"),
        doc(real_key("friction", &C::pack, &PackConfig::friction, non_negative, ""),
            "particle friction while compacting"),
        doc(real_key("pressure", &C::pack, &PackConfig::pressure, positive, "Pa"),
            "confining pressure the box's servo reaches"),
        doc(real_key("packing_fraction_start", &C::pack, &PackConfig::packing_fraction_start,
                     Range{0.0, 0.5, true, false, "in (0, 0.5]"}, ""),
            "packing fraction of the random placement")}},
      {"granule",
       {doc(integer_key("particles", &C::granule, &GranuleConfig::particles, 1),
            "whole particles in the granule cut from the packing")}},
      {"compress",
       {doc(optional_real_key("platen_speed", &C::compress, &CompressConfig::platen_speed, positive,
                              "m/s", false),
            "speed of the top platen; \"auto\": from compress.inertial_number"),
        doc(real_key("inertial_number", &C::compress, &CompressConfig::inertial_number, positive,
                     ""),
            "inertial number I that sets the platen speed (SPEC §4.3)"),
        doc(real_key("strain_max", &C::compress, &CompressConfig::strain_max,
                     Range{0.0, 1.0, true, true, "in (0, 1)"}, ""),
            "platen strain at which the test ends"),
        doc(real_key("relax_time", &C::compress, &CompressConfig::relax_time, non_negative, "s"),
            "longest relaxation of the wet granule before loading"),
        doc(integer_key("output_every", &C::compress, &CompressConfig::output_every, 1),
            "steps between rows of series.csv"),
        doc(integer_key("vtk_every", &C::compress, &CompressConfig::vtk_every, 0),
            "steps between VTK frames; 0: none"),
        doc(optional_real_key("wall_friction", &C::compress, &CompressConfig::wall_friction,
                              non_negative, "", false),
            "platen friction; \"auto\": the particle friction"),
        allowing(doc(boolean_key("wet_platens", &C::compress, &CompressConfig::wet_platens),
                     "liquid bridges to the platens (not supported: the platens are dry)"),
                 "false (true is read, then refused by agglo-compress)"),
        doc(omitted_at_default(choice_key("mass_scaling", &C::compress,
                                          &CompressConfig::mass_scaling, mass_scaling_choices)),
            "\"none\": real masses; \"damping\": the spheres whose dashpots would bind the step "
            "made just heavy enough that they do not, and dt = \"auto\" set by the springs "
            "(forces keep the real masses)")}},
      {"run",
       {doc(optional_real_key("dt", &C::run, &RunConfig::dt, positive, "s", true),
            "time step; \"auto\": the largest the stability limits allow, at most run.dt_max"),
        doc(real_key("dt_max", &C::run, &RunConfig::dt_max, positive, "s"),
            "upper bound of run.dt = \"auto\" (Table 1's step)"),
        doc(spring_safety_key(), "c of the spring limit dt <= c sqrt(m*/k)"),
        doc(seed_key(), "random seed of the packing (and so of the granule)"),
        doc(integer_key("threads", &C::run, &RunConfig::threads, 0),
            "OpenMP threads; 0: all available"),
        doc(integer_key("checkpoint_every", &C::run, &RunConfig::checkpoint_every, 0),
            "steps between checkpoints; 0: none")}},
      {"study",
       {doc(real_list_key("friction", &C::study, &StudyConfig::friction, non_negative),
            "the frictions of the grid"),
        doc(real_list_key("size_ratio", &C::study, &StudyConfig::size_ratio, at_least_one),
            "the size ratios of the grid"),
        doc(integer_key("samples", &C::study, &StudyConfig::samples, 1),
            "granules (seeds) a grid point"),
        doc(integer_key("jobs", &C::study, &StudyConfig::jobs, 1), "points run at once"),
        doc(integer_key("threads_per_job", &C::study, &StudyConfig::threads_per_job, 1),
            "threads of each point"),
        doc(checked_item_list_key("liquid", &StudyConfig::liquid, apply_liquid_amount),
            "liquid amounts to sweep, each \"volume_ratio=X\" or \"debonding_distance=X\""),
        doc(checked_item_list_key("variants", &StudyConfig::variants, apply_variant),
            "settings to compress the same granules under too, each \"section.key=value ...\"")}},
      {"slurm",
       {doc(string_key("partition", &C::slurm, &SlurmConfig::partition), "#SBATCH --partition"),
        doc(string_key("account", &C::slurm, &SlurmConfig::account), "#SBATCH --account"),
        doc(string_key("time_limit", &C::slurm, &SlurmConfig::time_limit), "#SBATCH --time"),
        doc(string_list_key("extra", &C::slurm, &SlurmConfig::extra), "further #SBATCH lines")}},
  };
}

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = with_law_parameters(make_schema());
  return sections;
}

const Section* find_section(std::string_view name) {
  for (const auto& section : schema())
    if (section.name == name) return &section;
  return nullptr;
}

const Key* find_key(const Section& section, std::string_view name) {
  for (const auto& key : section.keys)
    if (key.name == name) return &key;
  return nullptr;
}

std::string known_sections() {
  std::string out;
  for (const auto& section : schema())
    out += fmt::format("{}[{}]", out.empty() ? "" : ", ", section.name);
  return out;
}

std::string unknown_key_message(const Section& section, std::string_view key) {
  std::string known;
  for (const auto& k : section.keys)
    known += fmt::format("{}{}", known.empty() ? "" : ", ", k.name);
  return fmt::format("unknown key '{}.{}' (known keys of [{}]: {})", section.name, key,
                     section.name, known);
}

std::string unknown_section_message(std::string_view name) {
  return fmt::format("unknown section [{}] (known sections: {})", name, known_sections());
}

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
      "# Agglo configuration: every key of SPEC §7 with its resolved value (SI units).\n";
  for (const auto& section : schema()) {
    out += fmt::format("\n[{}]\n", section.name);
    for (const auto& key : section.keys) {
      const auto value = key.write(config);
      if (value && !(key.omitted_at_default && value == key.write(Config{})))
        out += fmt::format("{} = {}\n", key.name, *value);
    }
  }
  return out;
}

std::string config_reference() {
  std::string out =
      "# Configuration keys\n\n"
      "Every key Agglo reads (SPEC §7): its default, the values it takes and what it is. SI "
      "units.\nGenerated from the schema in `core/src/config.cpp`, where every default and check "
      "is written\nonce, by `agglo-run --config-reference > docs/config.md`; a test "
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

}  // namespace agglo
