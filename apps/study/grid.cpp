#include "grid.hpp"

#include <fmt/format.h>

#include <bit>
#include <charconv>
#include <map>

#include "agglo/errors.hpp"

namespace agglo::study {

namespace {

// SplitMix64's finaliser: every input bit reaches every output bit, so neighbouring seeds,
// samples and size ratios give unrelated streams.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void check_distinct(const std::vector<double>& values, int min_decimals, const char* key,
                    const char* prefix) {
  if (values.empty())
    throw InputError(fmt::format("study.{}: the list is empty; give at least one value", key));
  std::map<std::string, double> seen;
  for (const double v : values) {
    const std::string label = number_label(v, min_decimals);
    const auto [it, fresh] = seen.emplace(label, v);
    if (!fresh)
      throw InputError(
          fmt::format("study.{}: {} and {} share the run folder name {}{}; list each value once",
                      key, it->second, v, prefix, label));
  }
}

}  // namespace

std::string number_label(double value, int min_decimals) {
  value += 0.0;  // -0 is 0
  for (int decimals = min_decimals; decimals < 40; ++decimals) {
    const std::string text = fmt::format("{:.{}f}", value, decimals);
    double back = 0;
    std::from_chars(text.data(), text.data() + text.size(), back);
    if (back == value) return text;
  }
  return fmt::format("{}", value);  // not reached for finite values
}

std::uint64_t point_seed(std::uint64_t base_seed, double size_ratio, int sample) {
  std::uint64_t h = mix(base_seed);
  h = mix(h ^ std::bit_cast<std::uint64_t>(size_ratio + 0.0));
  h = mix(h ^ static_cast<std::uint64_t>(sample));
  return h >> 1;  // run.seed is a TOML integer: at most 2^63 - 1
}

Grid make_grid(const Config& config) {
  const StudyConfig& s = config.study;
  check_distinct(s.size_ratio, 0, "size_ratio", "sr");
  check_distinct(s.friction, 2, "friction", "mu");
  Grid grid;
  grid.size_ratios = s.size_ratio;
  grid.frictions = s.friction;
  grid.samples = s.samples;
  grid.liquids = s.liquid;
  std::map<std::string, std::string> labels;
  for (const std::string& item : s.liquid) {
    Config scratch;
    apply_liquid_amount(scratch, item, "study.liquid");
    const LiquidConfig& l = scratch.liquid;
    const std::string label = l.amount == LiquidAmount::volume_ratio
                                  ? "vr" + number_label(l.volume_ratio, 0)
                                  : "dd" + number_label(*l.debonding_distance, 0);
    const auto [it, fresh] = labels.emplace(label, item);
    if (!fresh)
      throw InputError(fmt::format(
          "study.liquid: \"{}\" and \"{}\" share the run folder name {}; list each amount once",
          it->second, item, label));
    grid.liquid_labels.push_back(label);
  }
  const std::size_t liquids = std::max<std::size_t>(1, s.liquid.size());
  for (std::size_t a = 0; a < s.size_ratio.size(); ++a)
    for (int sample = 0; sample < s.samples; ++sample) {
      const std::size_t leader = grid.points.size();
      for (std::size_t k = 0; k < liquids; ++k)
        for (std::size_t m = 0; m < s.friction.size(); ++m) {
          Point p;
          p.size_index = a;
          p.friction_index = m;
          p.liquid_index = k;
          if (!s.liquid.empty()) p.liquid = grid.liquid_labels[k];
          p.sample = sample;
          p.size_ratio = s.size_ratio[a];
          p.friction = s.friction[m];
          p.seed = point_seed(config.run.seed, p.size_ratio, sample);
          const std::string liquid = s.liquid.empty() ? std::string() : grid.liquid_labels[k] + "/";
          p.name = fmt::format("sr{}/s{}/{}mu{}", number_label(p.size_ratio, 0), sample, liquid,
                               number_label(p.friction, 2));
          p.index = grid.points.size();
          p.leader = leader;
          grid.points.push_back(p);
        }
    }
  return grid;
}

Grid liquid_subgrid(const Grid& grid, std::size_t liquid_index) {
  Grid sub = grid;
  sub.liquids = {grid.liquids.at(liquid_index)};
  sub.liquid_labels = {grid.liquid_labels.at(liquid_index)};
  sub.points.clear();
  for (const Point& p : grid.points) {
    if (p.liquid_index != liquid_index) continue;
    Point q = p;
    q.liquid_index = 0;
    q.index = sub.points.size();
    q.leader = q.index - q.friction_index;
    sub.points.push_back(q);
  }
  return sub;
}

Config point_config(const Config& config, const Point& point) {
  Config c = config;
  c.particles.size_ratio = point.size_ratio;
  c.contact.friction = point.friction;
  if (!config.study.liquid.empty())
    apply_liquid_amount(c, config.study.liquid.at(point.liquid_index), "study.liquid");
  c.run.seed = point.seed;
  c.study = StudyConfig{};
  c.slurm = SlurmConfig{};
  return c;
}

}  // namespace agglo::study
