// The conventions the paper leaves open (docs/model.md#liquid and #measures), each against numbers
// worked out here independently: V_L from a debonding distance against an O(N^2) count on a
// packing, both mean radii against sums over the granule file, Z without rattlers against a hand
// count, and the configuration refusing the combinations that make no sense.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "agglo/base/errors.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/liquid/liquid.hpp"
#include "agglo/measures/measure.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

// A sphere of ~600 particles from the size-ratio-5 packing of data/bench, recentred.
ParticleStore bench_granule(std::size_t count) {
  const ParticleStore packing =
      io::read_xyzr(std::string(AGGLO_SOURCE_DIR) + "/data/bench/packing-ratio-5.xyzr", 2600.0);
  return extract_granule(packing, count, 0.01, "packing-ratio-5.xyzr").granule;
}

struct Gap {
  double h;
  int i, j;
  bool operator<(const Gap& o) const {
    return h < o.h || (h == o.h && (i < o.i || (i == o.i && j < o.j)));
  }
};
std::vector<Gap> all_gaps(const ParticleStore& p) {
  std::vector<Gap> gaps;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      gaps.push_back({norm(p.position(j) - p.position(i)) - p.radius[i] - p.radius[j],
                      static_cast<int>(i), static_cast<int>(j)});
  std::sort(gaps.begin(), gaps.end());
  return gaps;
}

TEST(DebondingDistance, LiquidVolumeIsTheBruteForceFixedPointOnAPacking) {
  const ParticleStore granule = bench_granule(600);
  const double d_max = 10e-6, theta = 0.3;
  for (const double fraction : {0.05, 0.1}) {
    const double distance = fraction * d_max;
    // Brute force: every pair of the granule, no list.
    const std::vector<Gap> gaps = all_gaps(granule);
    std::size_t below = 0;
    for (const Gap& g : gaps)
      below += g.h < distance;
    const double per_bond = std::pow(distance / (1.0 + theta / 2.0), 3);
    const double expected = static_cast<double>(below) * per_bond;

    ContactParams c;
    c.friction = 0.0;  // frictionless, as before the defaults came from Config
    c.kappa = 0.45;
    Simulation sim(granule, c, 1e-10, Simulation::default_skin(granule));
    const double volume = liquid_volume_for_rupture_distance(sim, distance, theta);
    EXPECT_DOUBLE_EQ(volume, expected) << "fraction " << fraction;
    ASSERT_GT(below, granule.size()) << "a packing at 0.05 d_max bonds more pairs than particles";

    // The uniform rule given that volume bonds exactly those pairs, at h_max = the distance.
    LiquidParams lp;
    lp.total_volume = volume;
    lp.contact_angle = theta;
    sim.activate_liquid(lp);
    std::vector<std::pair<int, int>> bonded, wanted;
    const PairList& l = sim.pairs();
    for (std::size_t p = 0; p < l.size(); ++p)
      if (sim.pair_state().bond_volume[p] > 0.0) bonded.push_back({l.first[p], l.second[p]});
    for (std::size_t k = 0; k < below; ++k)
      wanted.push_back({gaps[k].i, gaps[k].j});
    std::sort(bonded.begin(), bonded.end());
    std::sort(wanted.begin(), wanted.end());
    EXPECT_EQ(bonded, wanted) << "fraction " << fraction;
    EXPECT_NEAR(sim.liquid()->longest_rupture_distance(sim) / distance, 1.0, 1e-12);
  }
}

TEST(Pendular, FractionAndLargestVolumeAgainstAHandCount) {
  // Three spheres in a row, touching: radii 1, 1 and 4 um. With V_L = 2 V_b each bond holds V_b.
  ParticleStore p;
  p.add(0, {0, 0, 0}, 1e-6, 2600);
  p.add(1, {2e-6, 0, 0}, 1e-6, 2600);
  p.add(2, {7e-6, 0, 0}, 4e-6, 2600);
  ContactParams c;
  c.friction = 0.0;  // frictionless, as before the defaults came from Config
  c.kappa = 0.45;
  Simulation sim(p, c, 1e-10, 0.2e-6);
  LiquidParams lp;
  lp.total_volume = 2 * 0.1e-18;  // V_b = 0.1 um^3 = 0.1 R_min^3 for both bonds (R_min = 1 um)
  sim.activate_liquid(lp);
  const PendularCheck check = pendular_check(sim);
  EXPECT_EQ(check.bonds, 2u);
  EXPECT_DOUBLE_EQ(check.pendular_fraction, 0.0) << "0.1 R_min^3 is past 0.0595 R_min^3";
  EXPECT_NEAR(check.largest, 0.1, 1e-12);
  Simulation wet(p, c, 1e-10, 0.2e-6);
  lp.total_volume = 2 * 0.05e-18;
  wet.activate_liquid(lp);
  EXPECT_DOUBLE_EQ(pendular_check(wet).pendular_fraction, 1.0);
}

TEST(Coordination, WithoutRattlersAgainstAHandCount) {
  // Links 0-1, 1-2, 2-0 (a triangle), 2-3 (3 hangs on by one link), 4 alone: 6 particles
  // counting 5 (no link). All: 2 * 4 / 6. Without rattlers (3, 4, 5 have < 2): particles 0, 1
  // (2 links each) and 2 (3 links): 7 / 3.
  const std::vector<int> first = {0, 1, 2, 2, 3}, second = {1, 2, 0, 3, 4};
  const std::vector<bool> linked = {true, true, true, true, false};
  const Coordination z =
      coordination(6, first.size(), first, second, [&](std::size_t q) { return linked[q]; });
  EXPECT_DOUBLE_EQ(z.all, 8.0 / 6.0);
  EXPECT_DOUBLE_EQ(z.without_rattlers, 7.0 / 3.0);
  EXPECT_EQ(z.rattlers, 3u);
}

TEST(MeanRadius, BothMeansAndBothSigmaCAgainstSumsOverTheGranuleFile) {
  const ParticleStore granule = bench_granule(300);
  const fs::path file = fs::path(::testing::TempDir()) / "conventions-granule.xyzr";
  io::write_xyzr(file.string(), granule);
  const ParticleStore read = io::read_xyzr(file.string(), 2600.0);
  long double sum_r = 0, sum_r3 = 0, sum_r4 = 0;
  for (const double r : read.radius) {
    sum_r += r;
    sum_r3 += static_cast<long double>(r) * r * r;
    sum_r4 += static_cast<long double>(r) * r * r * r;
  }
  const double number = static_cast<double>(sum_r / read.size());
  const double volume = static_cast<double>(sum_r4 / sum_r3);
  const GranuleMeasures m = granule_measures(read);
  EXPECT_NEAR(m.mean_radius / number, 1.0, 1e-14);
  EXPECT_NEAR(m.volume_mean_radius / volume, 1.0, 1e-14);
  EXPECT_GT(volume / number, 1.5) << "at size ratio 5 the volume mean is far above the number mean";

  Config config;
  config.compress.strain_max = 0.001;
  config.compress.relax_time = 0;
  config.measure.mean_radius = MeanRadius::volume;
  CompressionTest test(config, read);
  while (!test.advance(100000)) {
  }
  const nlohmann::json s = test.summary().to_json();
  const double gamma = config.capillary.surface_tension;
  EXPECT_NEAR(s["sigma_c_number"].get<double>() / (gamma / number), 1.0, 1e-14);
  EXPECT_NEAR(s["sigma_c_volume"].get<double>() / (gamma / volume), 1.0, 1e-14);
  EXPECT_EQ(s["sigma_c"].get<double>(), s["sigma_c_volume"].get<double>());
  EXPECT_EQ(s["peak_stress_ratio"].get<double>(), s["peak_stress_ratio_volume"].get<double>());
  EXPECT_NEAR(s["peak_stress_ratio_number"].get<double>() * s["sigma_c_number"].get<double>(),
              s["peak_stress"].get<double>(), 1e-12 * s["peak_stress"].get<double>());
  // The loading speed follows the number mean whichever mean normalises: same run as "number".
  Config by_number = config;
  by_number.measure.mean_radius = MeanRadius::number;
  CompressionTest same(by_number, read);
  while (!same.advance(100000)) {
  }
  EXPECT_EQ(same.platen_speed(), test.platen_speed());
  EXPECT_EQ(same.summary().to_json()["peak_stress"], s["peak_stress"]);
}

TEST(Diameter, OneLengthFromExtractionToCompression) {
  // D is the granule's height: what agglo-extract reports is the platen gap of the compression
  // before the liquid draws it in, and its packing-fraction sphere is the same.
  const ParticleStore granule = bench_granule(300);
  const GranuleMeasures m = granule_measures(granule);
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < granule.size(); ++i) {
    lo = std::min(lo, granule.z[i] - granule.radius[i]);
    hi = std::max(hi, granule.z[i] + granule.radius[i]);
  }
  EXPECT_EQ(m.diameter, hi - lo);
  Config config;
  config.liquid.volume_ratio = 0;  // dry: nothing draws the granule in
  config.compress.relax_time = 0;
  config.compress.strain_max = 0.001;
  CompressionTest test(config, granule);
  while (!test.advance(100000)) {
  }
  EXPECT_EQ(test.diameter(), m.diameter);
  // The compression orders its particles by cell: the sums round differently, nothing more.
  EXPECT_NEAR(test.summary().to_json()["packing_fraction"].get<double>(), m.packing_fraction,
              1e-12);
}

Config load(const std::vector<std::string>& overrides) {
  return load_config({}, overrides);
}

void expect_refused(const std::vector<std::string>& overrides, const std::string& names) {
  try {
    load(overrides);
    ADD_FAILURE() << "accepted: " << ::testing::PrintToString(overrides);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

TEST(LiquidAmountConfig, DebondingDistanceIsCheckedAndRoundTrips) {
  const Config c = load({"liquid.amount=debonding_distance", "liquid.debonding_distance=0.1",
                         "measure.mean_radius=volume"});
  EXPECT_EQ(c.liquid.amount, LiquidAmount::debonding_distance);
  EXPECT_EQ(*c.liquid.debonding_distance, 0.1);
  EXPECT_EQ(c.measure.mean_radius, MeanRadius::volume);
  EXPECT_EQ(parse_config(to_toml(c), "round trip"), c);
  EXPECT_EQ(parse_config(to_toml(Config{}), "defaults"), Config{});

  expect_refused({"liquid.amount=debonding_distance"}, "liquid.debonding_distance");
  expect_refused({"liquid.amount=debonding_distance", "liquid.debonding_distance=0.1",
                  "liquid.volume_ratio=0.018"},
                 "liquid.volume_ratio");
  expect_refused({"liquid.debonding_distance=0.1"}, "liquid.amount");
  expect_refused({"liquid.amount=debonding_distance", "liquid.debonding_distance=0"},
                 "liquid.debonding_distance");
  expect_refused({"liquid.amount=debonding_distance", "liquid.debonding_distance=1"}, "in (0, 1)");
  expect_refused({"measure.mean_radius=weight"}, "\"number\", \"volume\"");
  // A ratio given and then withdrawn with "auto" leaves the debonding distance alone.
  EXPECT_NO_THROW(load({"liquid.volume_ratio=0.02", "liquid.volume_ratio=auto",
                        "liquid.amount=debonding_distance", "liquid.debonding_distance=0.05"}));
}

TEST(LiquidAmountConfig, StudyAmountsAreCheckedWhereWritten) {
  const Config c = load({"study.liquid=[\"volume_ratio=0.018\", \"debonding_distance=0.05\"]"});
  ASSERT_EQ(c.study.liquid.size(), 2u);
  Config point = c;
  apply_liquid_amount(point, c.study.liquid[1], "study.liquid");
  EXPECT_EQ(point.liquid.amount, LiquidAmount::debonding_distance);
  EXPECT_EQ(*point.liquid.debonding_distance, 0.05);
  EXPECT_EQ(parse_config(to_toml(point), "point"), point);
  expect_refused({"study.liquid=[\"volume_ratio=0.018\", \"debonding_distance=2\"]"}, "item 2");
  expect_refused({"study.liquid=[\"water=0.1\"]"}, "debonding_distance=X");
}

}  // namespace
}  // namespace agglo
