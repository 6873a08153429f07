#pragma once
// The grid of a parameter study (docs/model.md#studies): friction x size ratio x samples, and
// optionally x liquid amounts (study.liquid) x variants (study.variants), or x impact velocities x
// angles (study.impact_velocity, study.impact_angle: then the points are impacts, in
// .../mu<friction>/v<velocity>-a<angle>/), each point one agglo-run
// in DIR/runs/sr<size_ratio>/s<sample>/[<liquid>/][<variant>/]mu<friction>/: vr0.018 for
// "volume_ratio=0.018", dd0.1 for "debonding_distance=0.1"; base for the configuration itself,
// spring_safety0.05 for "run.spring_safety=0.05", damping_ratio0.2+spring_safety0.2 for
// "contact.damping_ratio=0.2 run.spring_safety=0.2", damping-capped_per_mode for
// "contact.damping=capped_per_mode". A (liquid amount, variant) pair is a condition: each has its
// own folder of results.
//
// Variants compress the granules of the base condition (agglo-run --keep-granule): a convergence
// study compares settings on the same granules, so that its differences are the settings' alone.
//
// Decisions:
//  - Folder names carry the values, not their positions (`sr2/s0/mu0.40`), so a grid extended or
//    reordered later finds the runs it already has. Numbers are written in fixed notation with the
//    fewest decimals that read back to the same double (friction at least two, so the common grid
//    0, 0.1 ... 1 sorts and aligns: mu0.00 ... mu1.00); two values with one name are refused.
//  - The seed of a point is a hash of (run.seed, size ratio value, sample), the same for every
//    friction (and liquid amount) of a (size ratio, sample) group: that group shares one packing
//    and granule, as the paper reuses one packing for every mu. Hashing the value rather than its
//    index in the list keeps a folder's contents tied to its name when the list is edited. Reruns
//    are identical.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "agglo/setup/config.hpp"

namespace agglo::study {

inline constexpr const char* kBaseVariant = "base";

// One (liquid amount, variant) of the study; every grid has at least one.
struct Condition {
  std::size_t liquid_index = 0, variant_index = 0;  // in Grid::liquids, Grid::variants
  std::string label;  // its folder: "dd0.1", "base", "dd0.1/spring_safety0.05", or empty
};

struct Point {
  std::size_t size_index = 0;       // in Grid::size_ratios
  std::size_t friction_index = 0;   // in Grid::frictions
  std::size_t condition_index = 0;  // in Grid::conditions
  std::string liquid;   // its liquid amount's folder name ("dd0.1"), empty when none is swept
  std::string variant;  // its variant's folder name ("base", "spring_safety0.05"), or empty
  std::string liquid_item, variant_item;  // as study.liquid and study.variants list them
  int sample = 0;
  double size_ratio = 1.0;
  double friction = 0.0;
  // An impact study's point: thrown at this velocity (m/s) and angle (degrees) instead of
  // compressed.
  bool impact = false;
  double impact_velocity = 0.0, impact_angle = 0.0;
  std::uint64_t seed = 0;
  std::string name;        // "sr2/s0/mu0.40", relative to DIR/runs
  std::size_t index = 0;   // in Grid::points
  std::size_t leader = 0;  // index of its group's first point (its own for the first friction)
  bool is_leader() const { return leader == index; }
  // Compressed under a variant: on the base condition's granule, kept as it is.
  bool keeps_granule() const { return !variant.empty() && variant != kBaseVariant; }
  // Its last stage's folder in the run (agglo-run's "compress" or "impact"), whose summary.json
  // says the point is done.
  std::string result_dir() const { return impact ? "impact" : "compress"; }
  std::string summary_file() const { return result_dir() + "/summary.json"; }
};

struct Grid {
  std::vector<double> size_ratios;  // as listed in [study]
  std::vector<double> frictions;
  int samples = 1;
  // study.liquid's items and their folder names; empty when the study sweeps no liquid amount.
  std::vector<std::string> liquids, liquid_labels;
  // With study.variants: "" (the base) then its items, and their folder names ("base" first);
  // empty when the study has none.
  std::vector<std::string> variants, variant_labels;
  // An impact study's velocities and angles (study.impact_velocity and study.impact_angle, or
  // impact.velocity and impact.angle for the list not given); empty for a study of compressions.
  std::vector<double> impact_velocities, impact_angles;
  bool impacts() const { return !impact_velocities.empty(); }
  // Liquid amounts x variants, the amount outer; one empty-labelled condition when neither is
  // swept.
  std::vector<Condition> conditions;
  // Ordered by size ratio, then sample, then condition, then friction: a group's leader (the
  // first condition, so the base variant) comes first.
  std::vector<Point> points;
};

// The points of one condition as a grid of their own (the same size ratios, frictions and
// samples; points keep their names but are indexed anew): the study's tables, trends and figures
// are made once per condition on it.
Grid condition_subgrid(const Grid& grid, std::size_t condition_index);

// The folder name of a study.variants item.
std::string variant_label(const std::string& item);

// Checks the [study] grid (non-empty lists, distinct folder names) and builds its points; throws
// InputError naming the key. The ranges of each value (friction >= 0, size ratio >= 1,
// samples >= 1) are checked by the configuration itself.
Grid make_grid(const Config& config);

// The study's configuration under one condition (its liquid amount and variant applied).
Config condition_config(const Config& config, const Grid& grid, std::size_t condition_index);

// The configuration agglo-run gets for one point: the study's own with the point's size ratio,
// friction, liquid amount, variant and seed, and no [study] grid.
Config point_config(const Config& config, const Point& point);

// Fixed-notation text of `value` with at least `min_decimals` decimals and as many more as it
// takes to read back the same double.
std::string number_label(double value, int min_decimals);

std::uint64_t point_seed(std::uint64_t base_seed, double size_ratio, int sample);

}  // namespace agglo::study
