// Step 2 of the protocol (docs/model.md#granule-extraction) and the granule's measures
// (docs/model.md#measures), granule.hpp: the cut holds the requested count of whole particles,
// every one inside the sphere, recentred and at rest; a packing too small for the granule is
// refused; the lens volume and the inner packing fraction agree with independent computations;
// agglo-extract as a user runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/experiments/packing.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/setup/config.hpp"
#include "app_runner.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

// Lens volume by an independent route: the plane where the two spheres' surfaces meet lies at
// a = (d^2 + R^2 - r^2) / (2 d) from the first centre; the lens is the first sphere's cap beyond
// it plus the second's cap on the near side.
double lens_by_caps(double R, double r, double d) {
  if (d >= R + r) return 0.0;
  if (d <= std::abs(R - r)) return 4.0 / 3.0 * std::numbers::pi * std::pow(std::min(R, r), 3);
  const double a = (d * d + R * R - r * r) / (2.0 * d);
  const auto cap = [](double radius, double h) {
    return std::numbers::pi * h * h * (3.0 * radius - h) / 3.0;
  };
  return cap(R, R - a) + cap(r, r - (d - a));
}

TEST(Lens, AgreesWithCapsAndMonteCarlo) {
  struct Case {
    double R, r, d;
  } cases[] = {{1.0, 1.0, 1.0}, {1.0, 0.3, 1.1}, {1.0, 0.3, 0.75}, {2.0, 0.5, 2.4},
               {1.0, 0.2, 0.5}, {1.0, 1.0, 2.5}, {0.4, 1.0, 1.2}};
  for (const Case& c : cases) {
    const double v = sphere_intersection_volume(c.R, c.r, c.d);
    EXPECT_NEAR(v, lens_by_caps(c.R, c.r, c.d), 1e-12 * std::pow(std::min(c.R, c.r), 3))
        << c.R << " " << c.r << " " << c.d;
    EXPECT_DOUBLE_EQ(v, sphere_intersection_volume(c.r, c.R, c.d));  // symmetric
    // Monte Carlo over the smaller sphere's bounding cube.
    Random rng(3);
    const double s = std::min(c.R, c.r);
    const Vec3 small = c.r <= c.R ? Vec3{c.d, 0, 0} : Vec3{0, 0, 0};
    const Vec3 big = c.r <= c.R ? Vec3{0, 0, 0} : Vec3{c.d, 0, 0};
    const double bigr = std::max(c.R, c.r);
    const int n = 400000;
    int hits = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3 q = small + Vec3{rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-s, s)};
      hits += norm(q - small) <= s && norm(q - big) <= bigr;
    }
    const double cube = 8 * s * s * s, frac = double(hits) / n;
    EXPECT_NEAR(v, cube * frac, 4 * cube * std::sqrt(frac * (1 - frac) / n) + 1e-12)
        << c.R << " " << c.r << " " << c.d;
  }
}

// A random loose packing (random sequential placement at 0.3) is enough for the geometry of the
// cut.
ParticleStore loose_packing(std::size_t n, double size_ratio, std::uint64_t seed) {
  Random rng(seed);
  Placement placed =
      random_placement(sample_diameters(n, 10e-6 / size_ratio, 10e-6, rng), 0.3, 2600.0, rng);
  return std::move(placed.particles);
}

TEST(Extract, HoldsTheCountWholeRecentredAndAtRest) {
  const ParticleStore packing = loose_packing(8000, 2.0, 21);
  const Box box = bounding_box(packing);
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < packing.size(); ++i)
    index[packing.id[i]] = i;
  for (std::size_t count : {1u, 50u, 1000u, 1987u}) {
    const Extraction e = extract_granule(packing, count, 0.01, "packing");
    const ParticleStore& g = e.granule;
    // The count within 1 % (it is exact).
    EXPECT_LE(std::abs(double(g.size()) - double(count)), 0.01 * double(count));
    EXPECT_EQ(g.size(), count);
    EXPECT_EQ(e.centre.x, box.centre().x);
    // Every particle whole inside the cut sphere, in the packing's frame; at rest; the same
    // particle (radius, mass) as in the packing, moved by one common shift.
    std::set<std::int64_t> ids;
    const std::size_t first = index.at(g.id[0]);
    const Vec3 shift = g.position(0) - packing.position(first);
    for (std::size_t k = 0; k < g.size(); ++k) {
      ASSERT_TRUE(index.count(g.id[k]));
      const std::size_t i = index.at(g.id[k]);
      ids.insert(g.id[k]);
      EXPECT_LE(norm(packing.position(i) - e.centre) + packing.radius[i], e.radius * (1 + 1e-15));
      EXPECT_EQ(g.radius[k], packing.radius[i]);
      EXPECT_EQ(g.inv_mass[k], packing.inv_mass[i]);
      EXPECT_NEAR(norm(g.position(k) - packing.position(i) - shift), 0.0, 1e-15);
      EXPECT_EQ(norm2(g.velocity(k)), 0.0);
      EXPECT_EQ(norm2(g.angular_velocity(k)), 0.0);
    }
    EXPECT_EQ(ids.size(), count);
    // No particle left out would have fitted: each reaches farther than the cut.
    for (std::size_t i = 0; i < packing.size(); ++i)
      if (!ids.count(packing.id[i])) {
        EXPECT_GE(norm(packing.position(i) - e.centre) + packing.radius[i], e.radius);
      }
    // Recentred: the granule sits on the origin.
    Vec3 c{};
    for (std::size_t k = 0; k < g.size(); ++k)
      c += g.position(k);
    EXPECT_LT(norm((1.0 / double(g.size())) * c), 1e-12 * e.radius);
  }
}

TEST(Extract, RefusesAGranuleThatWouldTouchTheWalls) {
  const ParticleStore packing = loose_packing(3000, 1.0, 4);
  // A fifth of the particles fits with room to spare; 90 % reaches the walls.
  EXPECT_NO_THROW(extract_granule(packing, 600, 0.01, "p.xyzr"));
  try {
    extract_granule(packing, 2700, 0.01, "p.xyzr");
    ADD_FAILURE() << "accepted a granule of 90 % of the packing";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("p.xyzr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("within one largest diameter"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pack.particles"), std::string::npos) << msg;
  }
  EXPECT_THROW(extract_granule(packing, 3001, 0.01, "p.xyzr"), InputError);
}

TEST(GranuleMeasures, InnerPackingFractionMatchesAnIndependentSum) {
  const ParticleStore packing = loose_packing(8000, 5.0, 9);
  const Extraction e = extract_granule(packing, 1500, 0.01, "packing");
  const ParticleStore& g = e.granule;
  const GranuleMeasures m = granule_measures(g);
  EXPECT_DOUBLE_EQ(m.size_ratio, g.max_radius() / g.min_radius());
  // Independent: D = the height along z (docs/model.md#granule-extraction: the initial platen gap),
  // the lens of each particle with the inner sphere (radius D/2 - d_max) about the centroid by the
  // cap route, the outer fraction and both mean radii, summed here.
  Vec3 c{};
  for (std::size_t i = 0; i < g.size(); ++i)
    c += g.position(i);
  c = (1.0 / double(g.size())) * c;
  double z_lo = INFINITY, z_hi = -INFINITY, bound = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    z_lo = std::min(z_lo, g.z[i] - g.radius[i]);
    z_hi = std::max(z_hi, g.z[i] + g.radius[i]);
    bound = std::max(bound, norm(g.position(i) - c) + g.radius[i]);
  }
  const double reach = (z_hi - z_lo) / 2;
  EXPECT_NEAR(m.diameter, 2 * reach, 1e-12 * reach);
  EXPECT_LE(reach, bound) << "the height is no longer than the bounding sphere's diameter";
  EXPECT_GT(reach, 0.9 * bound);
  const double inner = reach - 2 * g.max_radius();
  double solid_in = 0, solid = 0, radii = 0, r3 = 0, r4 = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    solid_in += lens_by_caps(inner, g.radius[i], norm(g.position(i) - c));
    solid += 4.0 / 3.0 * std::numbers::pi * std::pow(g.radius[i], 3);
    radii += g.radius[i];
    r3 += std::pow(g.radius[i], 3);
    r4 += std::pow(g.radius[i], 4);
  }
  EXPECT_NEAR(m.volume_mean_radius / (r4 / r3), 1.0, 1e-13);
  EXPECT_NEAR(m.packing_fraction, solid_in / (4.0 / 3.0 * std::numbers::pi * std::pow(inner, 3)),
              1e-12);
  EXPECT_NEAR(m.packing_fraction_outer, solid / (std::numbers::pi / 6 * std::pow(2 * reach, 3)),
              1e-12);
  EXPECT_NEAR(m.mean_radius, radii / double(g.size()), 1e-18);
  // And by Monte Carlo points in the inner sphere.
  Random rng(1);
  const int n = 60000;
  int hits = 0;
  for (int k = 0; k < n; ++k) {
    Vec3 q;
    do {
      q = {rng.uniform(-inner, inner), rng.uniform(-inner, inner), rng.uniform(-inner, inner)};
    } while (norm(q) > inner);
    q += c;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (norm2(q - g.position(i)) <= g.radius[i] * g.radius[i]) {
        ++hits;
        break;
      }
  }
  const double phi = double(hits) / n;
  EXPECT_NEAR(m.packing_fraction, phi, 4 * std::sqrt(phi * (1 - phi) / n));
}

class ExtractApp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "agglo_extract_app/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    packing_ = dir_ + "/packing.xyzr";
    io::write_xyzr(packing_, loose_packing(3000, 2.0, 8));
  }
  std::string dir_, packing_;
};

TEST_F(ExtractApp, WritesTheGranuleAndItsMeasures) {
  const std::string out = dir_ + "/granule", lammps = dir_ + "/granule.data";
  const test::AppResult r =
      test::run_app("extract", "--input " + packing_ + " --set granule.particles=500 --out " + out +
                                   " --lammps " + lammps);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ParticleStore g = io::read_xyzr(out + "/granule.xyzr", 2600.0);
  EXPECT_EQ(g.size(), 500u);
  std::ifstream in(out + "/granule.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"particles", "diameter", "packing_fraction", "packing_fraction_outer",
                          "mean_radius", "size_ratio_present"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["particles"].get<int>(), 500);
  const GranuleMeasures m = granule_measures(g);
  EXPECT_NEAR(j["diameter"].get<double>(), m.diameter, 1e-12 * m.diameter);
  EXPECT_NEAR(j["packing_fraction"].get<double>(), m.packing_fraction, 1e-12);
  EXPECT_TRUE(fs::exists(lammps));
}

TEST_F(ExtractApp, RefusesAGranuleTooBigForThePackingWithExitTwo) {
  const std::string out = dir_ + "/granule";
  const test::AppResult r = test::run_app(
      "extract", "--input " + packing_ + " --set granule.particles=2900 --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("agglo-extract: error:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("within one largest diameter"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out + "/granule.xyzr"));
  // A missing input and a missing --input are bad input too.
  EXPECT_EQ(test::run_app("extract", "--input " + dir_ + "/none.xyzr --out " + out).exit_code, 2);
  const test::AppResult none = test::run_app("extract", "--out " + out);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("--input"), std::string::npos) << none.output;
}

TEST(GranuleFit, RefusesWhatCannotFitAndNamesTheSmallestPackingThatDoes) {
  // The slip of a new user: 150-particle granules from 600-particle packings at size ratios 1
  // and 2 (extraction then failed at every point); 600 is 4x the granule, not enough.
  for (const double ratio : {1.0, 2.0}) {
    const GranuleFit f = granule_fit(150, 600, 10e-6, ratio);
    EXPECT_FALSE(f.fits) << ratio;
    EXPECT_GT(f.smallest_packing, 600u);
    EXPECT_TRUE(granule_fit(150, f.smallest_packing, 10e-6, ratio).fits);
    EXPECT_FALSE(granule_fit(150, f.smallest_packing - 100, 10e-6, ratio).fits);
  }
  try {
    check_granule_fits(150, 600, 10e-6, {1.0, 2.0});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const std::string smallest = std::to_string(granule_fit(150, 600, 10e-6, 1.0).smallest_packing);
    EXPECT_NE(msg.find("pack.particles = 600"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at least " + smallest), std::string::npos) << msg;
  }
  // Every preset fits at every size ratio its study sweeps (they are run as they are).
  for (const char* preset : {"demo", "quick", "paper", "conventions"}) {
    const Config c =
        load_config({std::string(AGGLO_SOURCE_DIR) + "/data/presets/" + preset + ".toml"}, {});
    std::vector<double> ratios = c.study.size_ratio;
    ratios.push_back(c.particles.size_ratio);
    EXPECT_NO_THROW(
        check_granule_fits(c.granule.particles, c.pack.particles, c.particles.d_max, ratios))
        << preset;
  }
}

TEST(GranuleFit, TheModelAgreesWithRealCutsOfRealPackings) {
  // The benchmarks' packings (agglo-pack, 5000 spheres, size ratios 1 and 5): the model's cut
  // radius and box half-width within 5 % of what the packing and extract_granule give.
  for (const double ratio : {1.0, 5.0}) {
    const ParticleStore packing = io::read_xyzr(
        fmt::format("{}/data/bench/packing-ratio-{}.xyzr", AGGLO_SOURCE_DIR, ratio), 2600.0);
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < packing.size(); ++i) {
      lo = std::min(lo, packing.x[i] - packing.radius[i]);
      hi = std::max(hi, packing.x[i] + packing.radius[i]);
    }
    for (const std::size_t count : {300u, 600u}) {
      const Extraction e = extract_granule(packing, count, 0.01, "packing");
      const GranuleFit f = granule_fit(count, packing.size(), 10e-6, ratio);
      EXPECT_NEAR(f.granule_radius / e.radius, 1.0, 0.05) << ratio << " " << count;
      EXPECT_NEAR(f.room / (0.5 * (hi - lo)), 1.0, 0.05) << ratio;
    }
  }
}

}  // namespace
}  // namespace agglo
