#include "grid.hpp"

#include <fmt/format.h>

#include <bit>
#include <cctype>
#include <charconv>
#include <map>

#include "agglo/base/errors.hpp"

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

std::string variant_label(const std::string& item) {
  std::string label;
  for (const auto& [key, value] : variant_overrides(item, "study.variants")) {
    const std::string leaf = key.substr(key.find('.') + 1);
    double number = 0;
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), number);
    const bool numeric = error == std::errc() && end == value.data() + value.size();
    std::string text = leaf + (numeric ? "" : "-") + value;
    for (char& ch : text)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-' ||
            ch == '+'))
        ch = '-';
    label += (label.empty() ? "" : "+") + text;
  }
  return label;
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
  if (!s.variants.empty()) {
    std::map<std::string, std::string> seen = {{kBaseVariant, "the configuration itself"}};
    grid.variants.push_back("");
    grid.variant_labels.push_back(kBaseVariant);
    for (const std::string& item : s.variants) {
      const std::string label = variant_label(item);
      const auto [it, fresh] = seen.emplace(label, item);
      if (!fresh)
        throw InputError(fmt::format(
            "study.variants: \"{}\" and {} share the run folder name {}; list each variant once",
            item, it->first == kBaseVariant ? it->second : "\"" + it->second + "\"", label));
      grid.variants.push_back(item);
      grid.variant_labels.push_back(label);
    }
  }
  // A base configuration of impacts is a grid of impacts too, at impact.velocity and impact.angle.
  if (!s.impact_velocity.empty() || !s.impact_angle.empty() ||
      config.run.experiment == Experiment::impact) {
    if (!s.liquid.empty() || !s.variants.empty())
      throw InputError(
          "study.impact_velocity, study.impact_angle: a study of impacts sweeps no "
          "study.liquid or study.variants; run one study per liquid amount or setting");
    grid.impact_velocities =
        s.impact_velocity.empty() ? std::vector<double>{config.impact.velocity} : s.impact_velocity;
    grid.impact_angles =
        s.impact_angle.empty() ? std::vector<double>{config.impact.angle} : s.impact_angle;
    check_distinct(grid.impact_velocities, 0, "impact_velocity", "v");
    check_distinct(grid.impact_angles, 0, "impact_angle", "a");
  }
  // One (velocity, angle) pair for a study of compressions, of no use there.
  const std::size_t velocities = std::max<std::size_t>(1, grid.impact_velocities.size());
  const std::size_t angles = std::max<std::size_t>(1, grid.impact_angles.size());
  const std::size_t liquids = std::max<std::size_t>(1, grid.liquids.size());
  const std::size_t variants = std::max<std::size_t>(1, grid.variants.size());
  for (std::size_t k = 0; k < liquids; ++k)
    for (std::size_t v = 0; v < variants; ++v) {
      Condition c;
      c.liquid_index = k;
      c.variant_index = v;
      if (!grid.liquids.empty()) c.label = grid.liquid_labels[k];
      if (!grid.variants.empty()) c.label += (c.label.empty() ? "" : "/") + grid.variant_labels[v];
      grid.conditions.push_back(c);
    }
  for (std::size_t a = 0; a < s.size_ratio.size(); ++a)
    for (int sample = 0; sample < s.samples; ++sample) {
      const std::size_t leader = grid.points.size();
      for (std::size_t k = 0; k < grid.conditions.size(); ++k)
        for (std::size_t m = 0; m < s.friction.size(); ++m)
          for (std::size_t iv = 0; iv < velocities; ++iv)
            for (std::size_t ia = 0; ia < angles; ++ia) {
              const Condition& c = grid.conditions[k];
              Point p;
              p.size_index = a;
              p.friction_index = m;
              p.condition_index = k;
              if (!grid.liquids.empty()) {
                p.liquid = grid.liquid_labels[c.liquid_index];
                p.liquid_item = grid.liquids[c.liquid_index];
              }
              if (!grid.variants.empty()) {
                p.variant = grid.variant_labels[c.variant_index];
                p.variant_item = grid.variants[c.variant_index];
              }
              p.sample = sample;
              p.size_ratio = s.size_ratio[a];
              p.friction = s.friction[m];
              p.seed = point_seed(config.run.seed, p.size_ratio, sample);
              p.name =
                  fmt::format("sr{}/s{}/{}{}mu{}", number_label(p.size_ratio, 0), sample, c.label,
                              c.label.empty() ? "" : "/", number_label(p.friction, 2));
              if (grid.impacts()) {
                p.impact = true;
                p.impact_velocity = grid.impact_velocities[iv];
                p.impact_angle = grid.impact_angles[ia];
                p.name += fmt::format("/v{}-a{}", number_label(p.impact_velocity, 0),
                                      number_label(p.impact_angle, 0));
              }
              p.index = grid.points.size();
              p.leader = leader;
              grid.points.push_back(p);
            }
    }
  return grid;
}

Grid condition_subgrid(const Grid& grid, std::size_t condition_index) {
  const Condition& c = grid.conditions.at(condition_index);
  Grid sub = grid;
  if (!grid.liquids.empty()) {
    sub.liquids = {grid.liquids[c.liquid_index]};
    sub.liquid_labels = {grid.liquid_labels[c.liquid_index]};
  }
  if (!grid.variants.empty()) {
    sub.variants = {grid.variants[c.variant_index]};
    sub.variant_labels = {grid.variant_labels[c.variant_index]};
  }
  sub.conditions = {c};
  sub.conditions[0].liquid_index = sub.conditions[0].variant_index = 0;
  sub.points.clear();
  for (const Point& p : grid.points) {
    if (p.condition_index != condition_index) continue;
    Point q = p;
    q.condition_index = 0;
    q.index = sub.points.size();
    q.leader = q.index - q.friction_index;
    sub.points.push_back(q);
  }
  return sub;
}

Config condition_config(const Config& config, const Grid& grid, std::size_t condition_index) {
  const Condition& c = grid.conditions.at(condition_index);
  Config out = config;
  if (!grid.liquids.empty()) apply_liquid_amount(out, grid.liquids[c.liquid_index], "study.liquid");
  if (!grid.variants.empty() && !grid.variants[c.variant_index].empty())
    apply_variant(out, grid.variants[c.variant_index], "study.variants");
  return out;
}

Config point_config(const Config& config, const Point& point) {
  Config c = config;
  c.particles.size_ratio = point.size_ratio;
  c.contact.friction = point.friction;
  if (!point.liquid_item.empty()) apply_liquid_amount(c, point.liquid_item, "study.liquid");
  if (!point.variant_item.empty()) apply_variant(c, point.variant_item, "study.variants");
  c.run.seed = point.seed;
  if (point.impact) {
    c.run.experiment = Experiment::impact;
    c.impact.velocity = point.impact_velocity;
    c.impact.angle = point.impact_angle;
  }
  c.study = no_study();
  c.slurm = SlurmConfig{};
  return c;
}

}  // namespace agglo::study
