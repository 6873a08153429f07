#pragma once
// A parameter that a law owns: its configuration key, default, range, unit and one line of what
// it is, declared in the law's own file (`parameters`, a list of pointers to these). The schema
// (config.cpp), docs/config.md, to_toml and the checkpoint (simulation_io.cpp) take every
// parameter of the listed laws (law_parameters()), so a law that brings a new parameter is still
// one file and one line in its list. A run carries their values in a LawParameterValues
// (Config::law_parameters, ContactParams::laws), which a law reads as `c.laws[kItsParameter]`.
#include <array>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

struct LawParameter {
  std::string_view section;  // the TOML section of its key: "contact" or "capillary"
  std::string_view key;      // the key within it
  double default_value;
  double lo = -std::numeric_limits<double>::infinity();  // the values it takes: lo to hi,
  double hi = std::numeric_limits<double>::infinity();   // each end open or closed
  bool lo_open = false;
  bool hi_open = false;
  std::string_view allowed = {};  // that range as a message says it: "> 0", "in [0, 0.5)"
  std::string_view unit = {};     // SI; empty for a pure number
  std::string_view doc = {};      // one line: what it is (docs/config.md)
  // Written by to_toml even at its default: a parameter that stage records (inputs.toml) have
  // held since before laws owned their parameters. One added later is left out at its default,
  // so that the records of runs made before it existed still match.
  bool recorded_at_default = false;

  constexpr bool admits(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string name() const { return std::string(section) + "." + std::string(key); }
};

// Every distinct parameter of the laws a run can compose (laws/damping_laws.hpp,
// laws/contact_laws.hpp, laws/bridge_laws.hpp and the bridges' viscosity), in the lists' order:
// law_parameters.cpp.
const std::vector<const LawParameter*>& law_parameters();

// The parameter called "section.key", or nullptr.
const LawParameter* find_law_parameter(std::string_view name);

// The value of every law parameter: each at its default until set. A law finds its own by the
// address of its declaration (one comparison per listed parameter: cheap enough for the per-pair
// constants of a list build).
class LawParameterValues {
 public:
  LawParameterValues();  // every parameter of law_parameters() at its default

  double operator[](const LawParameter& p) const { return values_[slot(p)]; }
  void set(const LawParameter& p, double value) { values_[slot(p)] = value; }
  bool operator==(const LawParameterValues&) const = default;

 private:
  static constexpr std::size_t kCapacity = 16;
  std::size_t slot(const LawParameter& p) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (parameters_[i] == &p) return i;
    std::abort();  // a parameter of no listed law: a programming error (a test lists them all)
  }
  std::array<const LawParameter*, kCapacity> parameters_{};
  std::array<double, kCapacity> values_{};
  std::size_t count_ = 0;
};

}  // namespace agglo
