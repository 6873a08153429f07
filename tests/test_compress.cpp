// The compression protocol (docs/model.md#compression and #measures): strain, sigma_c and stresses
// against hand values, the platen and Love-Weber stresses against each other, peak detection on
// synthetic curves, and checkpoints that resume bitwise and refuse damage.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "agglo/base/errors.hpp"
#include "agglo/base/reduce.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/checkpoint.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/measures/measure.hpp"
#include "agglo/measures/peak.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

void run_to_end(CompressionTest& t) {
  while (!t.advance(1000000)) {
  }
}

Config small_config() {
  Config c;
  c.contact.damping = "capped";
  c.contact.friction = 0.5;
  c.capillary.kappa = 0.45;
  c.compress.relax_time = 2e-6;
  c.compress.output_every = 100;
  c.run.dt = std::nullopt;
  return c;
}

TEST(Compression, StrainSigmaCAndPlatenStressFollowTheDefinitions) {
  Config c = small_config();
  c.compress.platen_speed = 0.05;
  c.compress.strain_max = 0.01;
  ParticleStore ball = fcc_ball(20e-6, 5e-6, 0.001, 2600.0);
  const std::size_t n = ball.size();
  double sum_r = 0;
  for (double r : ball.radius)
    sum_r += r;
  CompressionTest t(c, std::move(ball));
  EXPECT_DOUBLE_EQ(t.sigma_c(), 0.072 / (sum_r / static_cast<double>(n)));
  EXPECT_NEAR(t.sigma_c(), 14400.0, 1e-6)
      << "docs/model.md#worked-numbers: 14.4 kPa for 10 µm spheres";
  run_to_end(t);
  ASSERT_EQ(t.phase(), CompressionTest::Phase::done);
  const double h0 = t.diameter(), dt = t.simulation().dt();
  for (const SeriesRow& r : t.series()) {
    // The top platen has moved v t: gap h0 - v t, strain -ln(1 + dh/h0).
    const double moved = 0.05 * r.time;
    EXPECT_NEAR(r.gap, h0 - moved, 1e-9 * h0);
    EXPECT_NEAR(r.strain, -std::log(1.0 - moved / h0), 1e-9);
    EXPECT_DOUBLE_EQ(r.stress_wall, 4.0 * r.force_top / (std::numbers::pi * h0 * h0));
    EXPECT_DOUBLE_EQ(r.stress_ratio, r.stress_wall / t.sigma_c());
    // The sphere volume pi D^3/6 against the cylinder pi D^2 h/4: a factor 3h/(2D).
    EXPECT_NEAR(r.stress_internal_sphere, 1.5 * r.gap / h0 * r.stress_internal,
                1e-12 * std::abs(r.stress_internal) + 1e-12);
  }
  EXPECT_NEAR(t.series().back().strain, 0.01, 0.05 * 0.05 * dt / h0 + 1e-6);
  EXPECT_GT(t.series().size(), 5u);
}

TEST(SeriesCsv, EveryColumnReadsBackToTheSameBitsInItsShortestText) {
  Config c = small_config();
  c.compress.platen_speed = 0.05;
  c.compress.strain_max = 0.005;
  CompressionTest t(c, fcc_ball(20e-6, 5e-6, 0.001, 2600.0));
  run_to_end(t);
  std::vector<std::string> names;
  {
    std::stringstream header(series_header());
    for (std::string name; std::getline(header, name, ',');)
      names.push_back(name);
  }
  ASSERT_GT(t.series().size(), 3u);
  for (const SeriesRow& r : t.series()) {
    const std::vector<double> values = {static_cast<double>(r.step),
                                        r.time,
                                        r.strain,
                                        r.gap,
                                        r.force_top,
                                        r.force_bottom,
                                        r.stress_wall,
                                        r.stress_internal,
                                        r.stress_internal_sphere,
                                        r.stress_ratio,
                                        r.wet_coordination,
                                        r.contact_coordination,
                                        static_cast<double>(r.bonds),
                                        static_cast<double>(r.bonds_formed),
                                        static_cast<double>(r.bonds_broken),
                                        r.kinetic_energy,
                                        r.liquid_total,
                                        r.liquid_audit,
                                        r.packing_fraction,
                                        r.stress_ratio_number,
                                        r.stress_ratio_volume,
                                        r.wet_coordination_without_rattlers,
                                        static_cast<double>(r.platen_contacts),
                                        r.platen_contact_radius,
                                        r.stress_platen_contact};
    ASSERT_EQ(values.size(), names.size()) << "a column of series.csv is not checked here";
    std::stringstream line(series_line(r));
    std::size_t k = 0;
    for (std::string cell; std::getline(line, cell, ','); ++k) {
      ASSERT_LT(k, values.size());
      EXPECT_EQ(std::strtod(cell.c_str(), nullptr), values[k]) << names[k] << " = " << cell;
      // Shortest: one digit fewer would no longer read back (or it is an integer).
      const std::string mantissa = cell.substr(0, cell.find('e'));
      if (mantissa.find('.') != std::string::npos && mantissa.size() > 3) {
        std::string shorter = cell;
        shorter.erase(mantissa.size() - 1, 1);
        EXPECT_NE(std::strtod(shorter.c_str(), nullptr), values[k]) << names[k] << " = " << cell;
      }
    }
    EXPECT_EQ(k, values.size());
  }
}

// The platen contact's disc (measure.hpp: platen_contact) on arrangements whose answer is known:
// four spheres at distance d from their centroid cover a disc of radius sqrt(2) d; spheres on a
// fine square grid filling a disc of radius A, that disc (to the grid's step); spheres off the
// platen, nothing.
TEST(Compression, PlatenContactDiscOfKnownArrangements) {
  const double r = 1e-6, d = 3e-6;
  PlanarWall platen;
  platen.point = {0.0, 0.0, 0.0};
  platen.normal = {0.0, 0.0, 1.0};  // particles above it; a gap below 0 is a contact
  ParticleStore four;
  for (const Vec3 c : {Vec3{1e-5 + d, 2e-5, 0.5 * r}, Vec3{1e-5 - d, 2e-5, 0.5 * r},
                       Vec3{1e-5, 2e-5 + d, 0.5 * r}, Vec3{1e-5, 2e-5 - d, 0.5 * r},
                       Vec3{1e-5, 2e-5, 3.0 * r}})  // the last one clear of the platen
    four.add(static_cast<std::int64_t>(four.size()), c, r, 2600.0);
  const PlatenContact c4 = platen_contact(four, platen);
  EXPECT_EQ(c4.particles, 4u);
  EXPECT_NEAR(c4.radius, std::sqrt(2.0) * d, 1e-15);

  ParticleStore disc;
  const double a = 50e-6, step = 0.25e-6;
  for (double x = -a; x <= a; x += step)
    for (double y = -a; y <= a; y += step)
      if (x * x + y * y <= a * a)
        disc.add(static_cast<std::int64_t>(disc.size()), {x, y, 0.9 * r}, r, 2600.0);
  const PlatenContact cd = platen_contact(disc, platen);
  EXPECT_EQ(cd.particles, disc.size());
  EXPECT_NEAR(cd.radius, a, 2.0 * step);

  ParticleStore apart;
  apart.add(0, {0.0, 0.0, 2.0 * r}, r, 2600.0);
  const PlatenContact none = platen_contact(apart, platen);
  EXPECT_EQ(none.particles, 0u);
  EXPECT_EQ(none.radius, 0.0);
}

TEST(Compression, PlatenAndLoveWeberStressesAgreeUnderQuasiStaticLoad) {
  Config c = small_config();
  c.compress.platen_speed = 0.002;  // quasi-static: inertial number ~ 1e-5
  c.compress.strain_max = 0.004;
  c.compress.output_every = 2000;
  CompressionTest t(c, fcc_ball(20e-6, 5e-6, 0.001, 2600.0));
  run_to_end(t);
  // Average the last rows, once the load is well established.
  double wall = 0, internal = 0, top = 0, bottom = 0;
  int rows = 0;
  for (std::size_t k = t.series().size() / 2; k < t.series().size(); ++k) {
    const SeriesRow& r = t.series()[k];
    wall += r.stress_wall;
    internal += r.stress_internal;
    top += r.force_top;
    bottom += r.force_bottom;
    ++rows;
  }
  ASSERT_GT(rows, 3);
  ASSERT_GT(wall, 0.0) << "the platens carry load";
  EXPECT_NEAR(internal / wall, 1.0, 0.05);
  EXPECT_NEAR(bottom / top, 1.0, 0.05);
  // The load over the platen's contact disc: F_top / (pi a^2), a granule's few contacts covering
  // a disc much smaller than its diameter.
  const SeriesRow& last = t.series().back();
  ASSERT_GT(last.platen_contacts, 0u);
  EXPECT_GT(last.platen_contact_radius, 0.0);
  EXPECT_LT(last.platen_contact_radius, 20e-6);
  EXPECT_DOUBLE_EQ(last.stress_platen_contact * std::numbers::pi * last.platen_contact_radius *
                       last.platen_contact_radius,
                   last.force_top);
}

TEST(PeakDetection, NoisySinglePeakIsFound) {
  std::vector<double> e, s;
  std::uint64_t state = 12345;
  for (int k = 0; k <= 1000; ++k) {
    const double x = 0.3 * k / 1000.0;
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double noise = 0.05 * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
    e.push_back(x);
    s.push_back(std::exp(-std::pow((x - 0.1) / 0.05, 2)) + noise);  // peak 1 at strain 0.1
  }
  const Peak p = find_peak(e, s);
  EXPECT_TRUE(p.found);
  EXPECT_NEAR(p.strain, 0.1, 0.01);
  EXPECT_NEAR(p.value, 1.0, 0.03);
}

TEST(PeakDetection, MonotoneRiseAndPlateauHaveNoPeak) {
  std::vector<double> e, rise, plateau;
  for (int k = 0; k <= 500; ++k) {
    const double x = 0.3 * k / 500.0;
    e.push_back(x);
    rise.push_back(x * x);
    plateau.push_back(1.0 - std::exp(-x / 0.02));
  }
  EXPECT_FALSE(find_peak(e, rise).found) << "still rising at the end";
  EXPECT_FALSE(find_peak(e, plateau).found) << "levels off, never declines";
  EXPECT_FALSE(find_peak({}, {}).found);
}

TEST(PeakDetection, RowsWithAShrunkenWindowNeitherWinNorDecide) {
  // A plateau at 1 with +-0.1 of row-to-row noise, its first and last rows at 1.4: smoothed with
  // a window shrunk to the row itself, either end would be the maximum.
  const int rows = 501;  // k = 5
  std::vector<double> e, plateau, peaked;
  for (int r = 0; r < rows; ++r) {
    const double x = 0.3 * r / (rows - 1);
    e.push_back(x);
    plateau.push_back(1.0 + (r % 2 == 0 ? 0.1 : -0.1));
    peaked.push_back(std::exp(-std::pow((x - 0.1) / 0.05, 2)));  // 1 at strain 0.1, ~0 at 0.3
  }
  plateau.front() = plateau.back() = 1.4;
  const Peak flat = find_peak(e, plateau);
  ASSERT_EQ(peak_half_window(rows), 5u);
  EXPECT_GE(flat.index, 5u);
  EXPECT_LT(flat.index, static_cast<std::size_t>(rows - 5));
  // The whole windows next to the ends take 1.4 once among 11 rows: (10 + 1.4) / 11 at most.
  EXPECT_LE(flat.value, (10.0 + 1.4) / 11.0 + 1e-12);
  EXPECT_GT(flat.value, 1.0);
  EXPECT_FALSE(flat.found) << "a plateau";
  // A decline whose last raw row jumps back to 1.2: the last whole window decides, not that row.
  peaked.back() = 1.2;
  const Peak p = find_peak(e, peaked);
  EXPECT_TRUE(p.found);
  EXPECT_NEAR(p.strain, 0.1, 0.002);
  EXPECT_NEAR(p.value, 1.0, 0.01);
}

// A failed granule that hardens later, as a wet granule flattened between the platens does past
// ε = 0.4: a peak of 1 at ε = 0.05, a trough at 0.7 over ε 0.15-0.4, a rise to 1.25 at ε = 0.6. The
// peak is the failure's, at any strain range the curve is cut to; before the failure the search
// is as before.
double failed_then_hardening(double x) {
  const double peak = std::exp(-std::pow((x - 0.05) / 0.04, 2));
  const double trough = 0.7 * (1.0 - std::exp(-x / 0.03));
  const double hardening = 0.55 * std::pow(std::max(0.0, x - 0.4) / 0.2, 2);
  return std::max(peak, trough) + hardening;
}

TEST(PeakDetection, FailurePeakNotTheLaterHardening) {
  for (const double strain_max : {0.6, 0.45, 0.3}) {
    std::vector<double> e, s;
    std::uint64_t state = 777;
    const int rows = static_cast<int>(std::lround(strain_max / 0.6 * 2000));
    for (int r = 0; r <= rows; ++r) {
      const double x = strain_max * r / rows;
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      e.push_back(x);
      s.push_back(failed_then_hardening(x) +
                  0.04 * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5));
    }
    SCOPED_TRACE(::testing::Message() << "to strain " << strain_max);
    const Peak p = find_peak(e, s);
    EXPECT_TRUE(p.found);
    EXPECT_NEAR(p.strain, 0.05, 0.005);
    EXPECT_NEAR(p.value, 1.0, 0.02);
    // The rule's own terms: the curve stays more than kFailureFall below the peak for kFailureSpan
    // from ε = 0.065 on, so the search ends near 0.165, and the maximum over all rows is the later
    // one when the curve goes that far.
    const std::size_t k = peak_half_window(e.size());
    const std::vector<double> smoothed = smooth(s, k);
    const RowRange whole = whole_window_rows(e.size(), k);
    const FailureRows rows_searched = failure_rows(e, smoothed, whole.lo, whole.hi);
    EXPECT_TRUE(rows_searched.failed);
    EXPECT_NEAR(e[rows_searched.hi], 0.165, 0.01);
    if (strain_max == 0.6) {
      const double later =
          *std::max_element(smoothed.begin() + whole.lo, smoothed.begin() + whole.hi);
      EXPECT_GT(later, 1.2);
    }
  }
}

TEST(PeakDetection, SerrationsOfTheRiseAreNoFailure) {
  // A frictionless granule's rise to its maximum at ε = 0.25: falls of 35 % that recover within
  // 0.03 of strain, every 0.05. No failure: the maximum over the whole curve, as before.
  std::vector<double> e, s;
  for (int r = 0; r <= 1000; ++r) {
    const double x = 0.3 * r / 1000.0;
    const double rise = std::min(1.0, x / 0.25) - 0.5 * std::max(0.0, x - 0.25);
    const double phase = std::fmod(x, 0.05);
    const double serration =
        phase > 0.02 && phase < 0.05 ? 1.0 - 0.35 * (0.05 - phase) / 0.03 : 1.0;
    e.push_back(x);
    s.push_back(rise * serration);
  }
  const std::size_t k = peak_half_window(e.size());
  const std::vector<double> smoothed = smooth(s, k);
  const RowRange whole = whole_window_rows(e.size(), k);
  const FailureRows rows = failure_rows(e, smoothed, whole.lo, whole.hi);
  EXPECT_FALSE(rows.failed);
  EXPECT_EQ(rows.hi, whole.hi);
  const Peak p = find_peak(e, s);
  EXPECT_EQ(p.index, static_cast<std::size_t>(std::max_element(smoothed.begin() + whole.lo,
                                                               smoothed.begin() + whole.hi) -
                                              smoothed.begin()));
  EXPECT_NEAR(p.strain, 0.25, 0.02);
}

TEST(PeakDetection, AStartTransientBelowHalfTheStrengthIsNoFailure) {
  // The platens' first touch: a spike to 0.4 at ε = 0.003, then nothing until the granule loads
  // from ε = 0.02 to its peak of 1 at 0.2: the spike is below half the strength, no failure.
  std::vector<double> e, s;
  for (int r = 0; r <= 1000; ++r) {
    const double x = 0.3 * r / 1000.0;
    const double spike = 0.4 * std::exp(-std::pow((x - 0.003) / 0.002, 2));
    const double load = x < 0.02 ? 0.0 : std::exp(-std::pow((x - 0.2) / 0.08, 2));
    e.push_back(x);
    s.push_back(spike + load);
  }
  const Peak p = find_peak(e, s);
  EXPECT_TRUE(p.found);
  EXPECT_NEAR(p.strain, 0.2, 0.01);
}

// The published strengths: every compression committed under docs/reproduction/ (its series.csv
// whole, its summary.json as the run wrote it) gives the same peak again, to the bit, under the
// peak rule of today; a change to the rule that moves a published sigma_p fails here.
TEST(PeakDetection, EveryCommittedCompressionKeepsItsPeakToTheBit) {
  namespace fs = std::filesystem;
  std::size_t checked = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(AGGLO_SOURCE_DIR) / "docs/reproduction")) {
    if (entry.path().filename() != "series.csv" ||
        entry.path().parent_path().filename() != "compress")
      continue;
    SCOPED_TRACE(entry.path().string());
    std::ifstream in(entry.path());
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    std::vector<std::string> names;
    for (std::istringstream header(line); std::getline(header, line, ',');)
      names.push_back(line);
    const auto column = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    };
    const std::size_t strain_column = column("strain"), stress_column = column("stress_wall");
    ASSERT_LT(strain_column, names.size());
    ASSERT_LT(stress_column, names.size());
    std::vector<double> strain, stress;
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      for (std::istringstream row(line); std::getline(row, line, ',');)
        cells.push_back(line);
      ASSERT_EQ(cells.size(), names.size());
      strain.push_back(std::strtod(cells[strain_column].c_str(), nullptr));
      stress.push_back(std::strtod(cells[stress_column].c_str(), nullptr));
    }
    std::ifstream summary_file(entry.path().parent_path() / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(summary_file);
    const Peak p = find_peak(strain, stress);
    EXPECT_EQ(p.value, summary.at("peak_stress").get<double>());
    EXPECT_EQ(p.strain, summary.at("peak_strain").get<double>());
    EXPECT_EQ(p.found, summary.at("peak_found").get<bool>());
    ++checked;
  }
  EXPECT_GE(checked, 27u) << "the paper grid's committed points";
}

TEST(PeakDetection, SmoothingIsACentredAverage) {
  const std::vector<double> v{0, 0, 9, 0, 0};
  const std::vector<double> s = smooth(v, 1);
  EXPECT_DOUBLE_EQ(s[0], 0.0);  // window shrinks to itself at the ends
  EXPECT_DOUBLE_EQ(s[1], 3.0);
  EXPECT_DOUBLE_EQ(s[2], 3.0);
  EXPECT_DOUBLE_EQ(s[4], 0.0);
}

TEST(PeakDetection, WholeWindowRowsLeaveOutKAtEachEnd) {
  // 10 rows, k = 2: rows 2..7 have both neighbours on each side (smooth() above shrinks 0, 1, 8,
  // 9).
  const RowRange r = whole_window_rows(10, 2);
  EXPECT_EQ(r.lo, 2u);
  EXPECT_EQ(r.hi, 8u);
  // Exactly one whole window (5 rows, k = 2): its centre alone.
  EXPECT_EQ(whole_window_rows(5, 2).lo, 2u);
  EXPECT_EQ(whole_window_rows(5, 2).hi, 3u);
  // Shorter than a window: every row, so that a short curve still has a maximum.
  EXPECT_EQ(whole_window_rows(4, 2).lo, 0u);
  EXPECT_EQ(whole_window_rows(4, 2).hi, 4u);
}

// Under each bridge law, with the bridges' viscosity, and under Hertz and Mindlin: each travels in
// the checkpoint (a resumed run under the paper's laws, or without viscosity, would part from the
// run at once).
TEST(Checkpoint, ResumedTestIsBitwiseTheUninterruptedOne) {
  std::vector<std::string> last_rows;
  struct Model {
    std::string law;
    double viscosity;
    bool hertz_mindlin;
    bool mass_scaled;
  };
  const Model models[] = {{"richefeu", 0.0, false, false},
                          {"willett", 0.0, false, false},
                          {"richefeu", 1e-3, false, false},
                          {"richefeu", 0.0, true, false},
                          {"richefeu", 0.0, false, true}};
  for (const auto& [law, viscosity, hertz_mindlin, mass_scaled] : models) {
    SCOPED_TRACE(law + " viscosity " + std::to_string(viscosity) +
                 (hertz_mindlin ? " hertz mindlin" : "") + (mass_scaled ? " mass scaled" : ""));
    Config c = small_config();
    c.capillary.law = law;
    c.law_parameters.set(kBridgeViscosity, viscosity);
    if (hertz_mindlin) {
      c.contact.normal = "hertz";
      c.contact.tangential = "mindlin";
      c.contact.damping = "viscous";
      c.law_parameters.set(kYoungsModulus,
                           1e9);  // a softer material: a step not far below the springs'
      c.run.dt = std::nullopt;
    }
    if (mass_scaled) {
      // Dashpots ten times Table 1's, uncapped: their damping limit (1.3e-10 s) far below the
      // step the springs allow, so every sphere is made heavier (about 9.6x).
      c.compress.mass_scaling = MassScaling::damping;
      c.contact.damping = "viscous";
      c.contact.gamma_n = c.contact.gamma_t = 5e-4;
    }
    c.compress.platen_speed = 0.05;
    c.compress.strain_max = 0.01;
    CompressionTest whole(c, fcc_ball(15e-6, 5e-6, 0.001, 2600.0));
    CompressionTest first(c, fcc_ball(15e-6, 5e-6, 0.001, 2600.0));
    first.advance(3333);  // relaxing: returns when loading begins
    first.advance(1333);  // mid-loading, between two rows
    ASSERT_EQ(first.phase(), CompressionTest::Phase::load);
    auto resumed = CompressionTest::load(first.save(), "memory");
    EXPECT_EQ(resumed->simulation().mass_scale(), whole.simulation().mass_scale());
    EXPECT_EQ(whole.simulation().mass_scale().empty(), !mass_scaled);
    if (mass_scaled) {
      for (double f : whole.simulation().mass_scale())
        EXPECT_GT(f, 9.0);
    }
    run_to_end(whole);
    run_to_end(*resumed);
    ASSERT_EQ(whole.series().size(), resumed->series().size());
    for (std::size_t k = 0; k < whole.series().size(); ++k)
      ASSERT_EQ(series_line(whole.series()[k]), series_line(resumed->series()[k])) << k;
    const ParticleStore& a = whole.simulation().particles();
    const ParticleStore& b = resumed->simulation().particles();
    EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.vz.data(), b.vz.data(), a.vz.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.wx.data(), b.wx.data(), a.wx.size() * sizeof(double)), 0);
    last_rows.push_back(series_line(whole.series().back()));
  }
  EXPECT_NE(last_rows[0], last_rows[1]) << "the two bridge laws give the same run";
  EXPECT_NE(last_rows[0], last_rows[2]) << "the viscosity changes nothing";
  EXPECT_NE(last_rows[0], last_rows[3]) << "Hertz and Mindlin change nothing";
}

// The pair list of a resumed run is the uninterrupted run's, slot for slot, so that sums over its
// slots round alike: the liquid total sums the bond volumes in blocks of kReduceBlock slots, and a
// list rebuilt from the positions at the checkpoint (holding other out-of-reach pairs, rebuilt at
// other steps) once moved those blocks and changed liquid_total in its last digits. Cut at two
// moments of a frictional compression whose list holds several blocks and is rebuilt after each.
TEST(Checkpoint, ResumedListKeepsEverySumOverPairsBitwise) {
  Config c = small_config();
  c.compress.platen_speed = 0.2;
  c.compress.strain_max = 0.06;
  const ParticleStore ball = fcc_ball(40e-6, 5e-6, 0.001, 2600.0);
  CompressionTest whole(c, ball);
  run_to_end(whole);
  ASSERT_EQ(whole.phase(), CompressionTest::Phase::done);
  ASSERT_GT(whole.simulation().pairs().size(), kReduceBlock) << "the sums need several blocks";
  nlohmann::json expected = whole.summary().to_json();
  for (const char* timing : {"wall_seconds", "particle_steps_per_second"})
    expected.erase(timing);
  for (const std::uint64_t cut : {5000u, 15000u}) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " loading steps");
    CompressionTest first(c, ball);
    while (first.phase() == CompressionTest::Phase::relax)
      first.advance(100000);
    first.advance(cut);
    ASSERT_EQ(first.phase(), CompressionTest::Phase::load);
    const std::uint64_t builds_at_cut = first.simulation().pairs().builds();
    auto resumed = CompressionTest::load(first.save(), "memory");
    run_to_end(*resumed);
    run_to_end(first);
    EXPECT_GT(first.simulation().pairs().builds(), builds_at_cut) << "no rebuild after the cut";
    ASSERT_EQ(whole.series().size(), resumed->series().size());
    for (std::size_t k = 0; k < whole.series().size(); ++k)
      ASSERT_EQ(series_line(whole.series()[k]), series_line(resumed->series()[k])) << "row " << k;
    nlohmann::json got = resumed->summary().to_json();
    for (const char* timing : {"wall_seconds", "particle_steps_per_second"})
      got.erase(timing);
    EXPECT_EQ(got.dump(), expected.dump());
    const ParticleStore& a = whole.simulation().particles();
    const ParticleStore& b = resumed->simulation().particles();
    EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.wz.data(), b.wz.data(), a.wz.size() * sizeof(double)), 0);
  }
}

// Checkpoints as agglo-compress wrote them (the fuzz seeds asm2-interrupted-file, from the build
// before the bridge laws, asm3-willett-viscous-file, asm4-hertz-mindlin-file and
// asm5-named-law-parameters-file, interrupted runs of a 13-particle granule, and
// asm6-damping-law-by-name-file, asm7-mass-scaled-file and asm8-list-positions-file, of the first
// 13 spheres of tests/fuzz/xyzr/fcc108.xyzr; byte 0 is the fuzz target's kind): the old one resumes
// as the paper's law without viscosity, the newer ones with the laws and viscosity they were run
// with.
std::unique_ptr<CompressionTest> resumed_seed(const std::string& seed_name) {
  std::ifstream in(std::string(AGGLO_SOURCE_DIR) + "/tests/fuzz/checkpoint/" + seed_name,
                   std::ios::binary);
  EXPECT_TRUE(in) << seed_name;
  const std::string seed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string path = ::testing::TempDir() + "agglo_" + seed_name + ".ckpt";
  std::ofstream(path, std::ios::binary) << seed.substr(1);
  auto resumed = CompressionTest::load(io::read_checkpoint(path, "agglo-compress"), seed_name);
  std::filesystem::remove(path);
  return resumed;
}
ContactParams resumed_params(const std::string& seed_name) {
  return resumed_seed(seed_name)->simulation().params();
}

// The series of a checkpoint from before the platen contact's columns (tag ACP3, every seed of
// tests/fuzz/checkpoint) reads field by field into today's rows: steps and strains ascend, each
// row's stress_ratio is its stress_wall over sigma_c, and the new columns hold 0.
TEST(Checkpoint, SeriesRowsFromBeforeThePlatenContactKeepTheirFields) {
  std::size_t rows = 0;
  for (const char* seed :
       {"asm2-interrupted-file", "asm7-mass-scaled-file", "asm8-list-positions-file"}) {
    SCOPED_TRACE(seed);
    const auto t = resumed_seed(seed);
    ASSERT_GT(t->sigma_c(), 0.0);
    std::uint64_t step = 0;
    double strain = -1.0;
    for (const SeriesRow& r : t->series()) {
      EXPECT_GE(r.step, step);
      EXPECT_GE(r.strain, strain);
      EXPECT_LT(r.strain, 1.0);
      EXPECT_NEAR(r.stress_ratio, r.stress_wall / t->sigma_c(), 1e-12 * std::abs(r.stress_ratio));
      EXPECT_GT(r.packing_fraction, 0.0);
      EXPECT_LT(r.packing_fraction, 1.0);
      EXPECT_EQ(r.platen_contacts, 0u);
      EXPECT_EQ(r.stress_platen_contact, 0.0);
      step = r.step, strain = r.strain;
      ++rows;
    }
  }
  EXPECT_GT(rows, 3u);
}

TEST(Checkpoint, OnesFromBeforeAndAfterTheBridgeLawsResumeUnderTheirLaw) {
  const ContactParams old = resumed_params("asm2-interrupted-file");
  EXPECT_EQ(old.bridge_law, bridge_law_index("richefeu"));
  EXPECT_EQ(old.laws[kBridgeViscosity], 0.0);
  EXPECT_EQ(old.kappa, 0.45);
  const ContactParams willett = resumed_params("asm3-willett-viscous-file");
  EXPECT_EQ(willett.bridge_law, bridge_law_index("willett"));
  EXPECT_EQ(willett.laws[kBridgeViscosity], 1e-3);
  EXPECT_EQ(willett.surface_tension, 0.072);
  // Both from before the contact laws: the paper's springs.
  for (const ContactParams& c : {old, willett}) {
    EXPECT_EQ(c.normal_law, law_index<NormalLaws>("linear"));
    EXPECT_EQ(c.tangential_law, law_index<TangentialLaws>("linear"));
  }
  // asm4-hertz-mindlin-file: the 13-sphere cluster of tests/fuzz/checkpoint interrupted under
  // Hertz and Mindlin (the defaults E = 70 GPa, nu = 0.25) with capped dashpots.
  const ContactParams hertz = resumed_params("asm4-hertz-mindlin-file");
  EXPECT_EQ(hertz.normal_law, law_index<NormalLaws>("hertz"));
  EXPECT_EQ(hertz.tangential_law, law_index<TangentialLaws>("mindlin"));
  EXPECT_EQ(hertz.laws[kYoungsModulus], 7e10);
  EXPECT_EQ(hertz.laws[kPoissonRatio], 0.25);
  EXPECT_EQ(hertz.damping_law, law_index<DampingLaws>("capped"));
  EXPECT_EQ(hertz.laws[kLambdaPrefactor], 0.9);  // ASM4 held c_lambda among the fixed fields
  // asm5-named-law-parameters-file: the same cluster under Hertz and Mindlin with c_lambda 0.85
  // and eta 1e-3, the laws' parameters saved by name (ASM5).
  const ContactParams named = resumed_params("asm5-named-law-parameters-file");
  EXPECT_EQ(named.normal_law, law_index<NormalLaws>("hertz"));
  EXPECT_EQ(named.tangential_law, law_index<TangentialLaws>("mindlin"));
  EXPECT_EQ(named.laws[kLambdaPrefactor], 0.85);
  EXPECT_EQ(named.laws[kBridgeViscosity], 1e-3);
  EXPECT_EQ(named.laws[kYoungsModulus], 7e10);
  EXPECT_EQ(named.laws[kDampingRatio], 1.0);  // ASM5 held zeta among the fixed fields
  // asm6-damping-law-by-name-file: the demo preset with damping = "capped_per_mode" and
  // zeta_cap 0.5, zeta saved by name with the laws' other parameters (ASM6).
  const ContactParams per_mode = resumed_params("asm6-damping-law-by-name-file");
  EXPECT_EQ(per_mode.damping_law, law_index<DampingLaws>("capped_per_mode"));
  EXPECT_EQ(per_mode.laws[kDampingRatio], 0.5);
  EXPECT_EQ(per_mode.normal_law, law_index<NormalLaws>("linear"));
  EXPECT_EQ(per_mode.laws[kBridgeViscosity], 0.0);
  EXPECT_TRUE(resumed_seed("asm6-damping-law-by-name-file")->simulation().mass_scale().empty())
      << "ASM6 and older: real masses";
  // asm7-mass-scaled-file: the first 13 spheres of fcc108.xyzr, the demo preset with
  // compress.mass_scaling = "damping" and viscous dashpots of 5e-4 N s/m (each sphere 9.64x).
  const auto scaled = resumed_seed("asm7-mass-scaled-file");
  ASSERT_EQ(scaled->simulation().mass_scale().size(), 13u);
  for (double f : scaled->simulation().mass_scale())
    EXPECT_NEAR(f, 9.64, 0.01);
  // asm8-list-positions-file: the same 13 spheres, the demo preset compressed to strain 0.01 and
  // finished; the payload holds the positions of the pair list's last build (ASM8).
  const auto listed = resumed_seed("asm8-list-positions-file");
  EXPECT_EQ(listed->phase(), CompressionTest::Phase::done);
  EXPECT_EQ(listed->simulation().pairs().reference_x().size(), 13u);
  EXPECT_GT(listed->simulation().pairs().size(), 0u);
}

class DamagedCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "agglo_damaged.ckpt";
    io::write_checkpoint(path_, "agglo-compress", std::string(1000, 'x'));
    std::ifstream in(path_, std::ios::binary);
    good_.assign(std::istreambuf_iterator<char>(in), {});
  }
  void write(const std::string& bytes) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  std::string refusal() {
    try {
      io::read_checkpoint(path_, "agglo-compress");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string path_, good_;
};

TEST_F(DamagedCheckpoint, EachKindOfDamageIsRefusedByName) {
  EXPECT_EQ(io::read_checkpoint(path_, "agglo-compress"), std::string(1000, 'x'));
  std::string bad = good_;
  bad[0] = 'X';
  write(bad);
  EXPECT_NE(refusal().find("bad magic"), std::string::npos);
  bad = good_;
  bad[8] = 7;  // version
  write(bad);
  EXPECT_NE(refusal().find("version"), std::string::npos);
  bad = good_;
  bad[bad.size() / 2] ^= 1;
  write(bad);
  EXPECT_NE(refusal().find("checksum"), std::string::npos);
  write(good_.substr(0, good_.size() - 10));
  EXPECT_NE(refusal().find("truncated"), std::string::npos);
  write(good_);
  EXPECT_THROW(io::read_checkpoint(path_, "agglo-pack"), InputError);
  write("");
  EXPECT_NE(refusal().find("damaged"), std::string::npos);
}

TEST(AtomicFile, AWriteThatFailsHalfwayLeavesThePreviousFileAndNoTemporary) {
  const std::string dir = ::testing::TempDir() + "agglo_atomic";
  std::filesystem::remove_all(dir);
  const std::string target = dir + "/state.ckpt";
  io::write_checkpoint(target, "agglo-compress", "first");
  // A crash in the middle of writing: the fill throws after half its bytes.
  EXPECT_THROW(io::write_file_atomically(target,
                                         [](std::ostream& out) {
                                           out << std::string(4096, 'y');
                                           throw RunError("disk gone");
                                         }),
               RunError);
  EXPECT_EQ(io::read_checkpoint(target, "agglo-compress"), "first");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++files;
  EXPECT_EQ(files, 1u) << "the temporary file is removed";
}

// Temporaries of writers that died are removed; those of live processes and other files stay.
TEST(AtomicFile, AbandonedTemporariesOfDeadWritersAreRemoved) {
  const std::string dir = ::testing::TempDir() + "agglo_abandoned_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/vtk");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // now a pid no process has
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  const std::vector<std::string> removed = {"series.csv.tmp." + dead,
                                            "vtk/particles_000001.vtp.tmp." + dead,
                                            "vtk/frame.tmp." + dead + ".png"};
  const std::vector<std::string> kept = {"series.csv", "state.ckpt.tmp." + live,
                                         "summary.json.tmp." + std::to_string(::getpid()),
                                         "notes.tmp.txt", "x.tmp." + dead + "z"};
  for (const auto& name : removed)
    std::ofstream(dir + "/" + name) << "half";
  for (const auto& name : kept)
    std::ofstream(dir + "/" + name) << "whole";
  EXPECT_EQ(io::remove_abandoned_temporaries(dir), removed.size());
  for (const auto& name : removed)
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  for (const auto& name : kept)
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + name)) << name;
  EXPECT_EQ(io::remove_abandoned_temporaries(dir + "/missing"), 0u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace agglo
