// Step 1 of the protocol (docs/model.md#packing): the size sampler, the random placement, the exact
// volumes the core measure counts, packings that reach random close packing (and a denser one at
// size ratio 5), and agglo-pack as a user runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <vector>

#include <omp.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/experiments/overlap.hpp"
#include "agglo/experiments/packing.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/measures/geometry.hpp"
#include "app_runner.hpp"
#include "test_scale.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

TEST(SizeSampler, VolumeFractionIsEqualInTenEqualDiameterBins) {
  // docs/model.md#packing: uniform in particle volume fraction between d_min and d_max. Each bin's
  // volume fraction f_k is a ratio estimator; its standard error by the delta method is
  // sqrt(var(v (1_k - f_k)) / n) / mean(v). With 20 bins at 3 standard errors about one seed in 20
  // fails somewhere by chance: the seed is fixed, so the test is deterministic.
  const std::size_t n = 100000;
  const int bins = 10;
  for (double ratio : {2.0, 5.0}) {
    Random rng(1);
    const double d_max = 10e-6, d_min = d_max / ratio;
    const std::vector<double> d = sample_diameters(n, d_min, d_max, rng);
    std::vector<double> volume(bins, 0.0);
    double total = 0.0;
    std::vector<int> bin(n);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_GE(d[i], d_min);
      ASSERT_LE(d[i], d_max);
      bin[i] = std::min(bins - 1, static_cast<int>((d[i] - d_min) / (d_max - d_min) * bins));
      const double v = std::pow(d[i], 3);
      volume[bin[i]] += v;
      total += v;
    }
    const double mean = total / n;
    for (int k = 0; k < bins; ++k) {
      const double f = volume[k] / total;
      double var = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double y = std::pow(d[i], 3) * ((bin[i] == k ? 1.0 : 0.0) - f);
        var += y * y;
      }
      const double se = std::sqrt(var / n / n) / mean;
      EXPECT_NEAR(f, 0.1, 3 * se) << "size ratio " << ratio << ", bin " << k << ", se " << se;
    }
  }
  // Size ratio 1: one size.
  Random rng(1);
  for (double v : sample_diameters(1000, 10e-6, 10e-6, rng))
    ASSERT_EQ(v, 10e-6);
}

TEST(RandomPlacement, NoOverlapInsideTheBoxAtTheStartFraction) {
  Random rng(3);
  const std::vector<double> d = sample_diameters(4000, 2e-6, 10e-6, rng);
  const Placement placed = random_placement(d, 0.3, 2600.0, rng);
  const ParticleStore& p = placed.particles;
  ASSERT_EQ(p.size(), d.size());
  EXPECT_FALSE(any_overlap(p));
  double solid = 0.0;
  std::set<std::int64_t> ids;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    for (double c : {p.x[i], p.y[i], p.z[i]}) {
      EXPECT_GE(c - r, placed.box.lo.x);
      EXPECT_LE(c + r, placed.box.hi.x);
    }
    solid += sphere_volume(r);
    ids.insert(p.id[i]);
    // Ids number the draws from 1: particle id k has the k-th diameter.
    EXPECT_EQ(2.0 * r, d[static_cast<std::size_t>(p.id[i] - 1)]);
  }
  EXPECT_EQ(ids.size(), d.size());
  EXPECT_EQ(*ids.begin(), 1);
  EXPECT_NEAR(solid / placed.box.volume(), 0.3, 1e-12);
}

TEST(RandomPlacement, TooDenseAStartIsRefusedNamingTheKey) {
  Random rng(3);
  try {
    random_placement(sample_diameters(400, 10e-6, 10e-6, rng), 0.45, 2600.0, rng, 2000);
    ADD_FAILURE() << "placed 400 equal spheres at 0.45 by random sequential addition";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pack.packing_fraction_start = 0.45"), std::string::npos)
        << e.what();
  }
}

TEST(SphereBoxVolume, CapsSlabsOctantsAndMonteCarlo) {
  const double r = 1.3, v = sphere_volume(r);
  const Box all{{-10, -10, -10}, {10, 10, 10}};
  EXPECT_DOUBLE_EQ(sphere_box_volume({0, 0, 0}, r, all), v);
  EXPECT_EQ(sphere_box_volume({20, 0, 0}, r, all), 0.0);
  EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, {{0, 0, 0}, {10, 10, 10}}), v / 8, 1e-12 * v);
  EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, {{0, 0, -10}, {10, 10, 10}}), v / 4, 1e-12 * v);
  for (double h : {0.05, 0.4, 0.9, 1.25}) {
    const double cap = sphere_cap_volume(r, r - h);  // beyond a plane at h from the centre
    EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, {{h, -10, -10}, {10, 10, 10}}), cap, 1e-7 * v);
    EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, {{-10, -10, -h}, {10, 10, 10}}), v - cap, 1e-7 * v);
    EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, {{h, 0, 0}, {10, 10, 10}}), cap / 4, 1e-7 * v);
  }
  // Corners cut at random: Monte Carlo points in the sphere.
  Random rng(8);
  for (int t = 0; t < 6; ++t) {
    const Box b{{rng.uniform(-1.2, 0.2), rng.uniform(-1.2, 0.2), rng.uniform(-1.2, 0.2)},
                {rng.uniform(0.3, 1.2), rng.uniform(0.3, 1.2), rng.uniform(0.3, 1.2)}};
    const int n = 200000;
    int in_sphere = 0, in_both = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3 q{rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r)};
      if (norm(q) > r) continue;
      ++in_sphere;
      in_both += q.x >= b.lo.x && q.x <= b.hi.x && q.y >= b.lo.y && q.y <= b.hi.y &&
                 q.z >= b.lo.z && q.z <= b.hi.z;
    }
    const double f = double(in_both) / in_sphere;
    EXPECT_NEAR(sphere_box_volume({0, 0, 0}, r, b) / v, f, 4 * std::sqrt(f * (1 - f) / in_sphere));
  }
}

// Monte Carlo estimate of the solid fraction inside `region`, counting points inside any
// particle (brute force over a coarse bin of the particles): an independent check of the core
// packing fraction.
double monte_carlo_fraction(const ParticleStore& p, const Box& region, int points,
                            std::uint64_t seed) {
  const double edge = 2.0 * p.max_radius();
  const Vec3 lo = region.lo - Vec3{edge, edge, edge};
  const Vec3 size = region.size() + Vec3{2 * edge, 2 * edge, 2 * edge};
  const int nx = int(size.x / edge) + 1, ny = int(size.y / edge) + 1, nz = int(size.z / edge) + 1;
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(nx * ny * nz));
  auto cell = [&](Vec3 x, int& cx, int& cy, int& cz) {
    cx = int((x.x - lo.x) / edge), cy = int((x.y - lo.y) / edge), cz = int((x.z - lo.z) / edge);
    return cx >= 0 && cy >= 0 && cz >= 0 && cx < nx && cy < ny && cz < nz;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    int cx, cy, cz;
    if (cell(p.position(i), cx, cy, cz)) cells[(cz * ny + cy) * nx + cx].push_back(i);
  }
  Random rng(seed);
  int hits = 0;
  for (int k = 0; k < points; ++k) {
    const Vec3 q{rng.uniform(region.lo.x, region.hi.x), rng.uniform(region.lo.y, region.hi.y),
                 rng.uniform(region.lo.z, region.hi.z)};
    int cx, cy, cz;
    cell(q, cx, cy, cz);
    bool inside = false;
    for (int z = cz - 1; z <= cz + 1 && !inside; ++z)
      for (int y = cy - 1; y <= cy + 1 && !inside; ++y)
        for (int x = cx - 1; x <= cx + 1 && !inside; ++x)
          for (std::size_t i : cells[(z * ny + y) * nx + x])
            if (norm2(q - p.position(i)) <= p.radius[i] * p.radius[i]) {
              inside = true;
              break;
            }
    hits += inside;
  }
  return double(hits) / points;
}

// The two packings of the physics tests, made once for the whole suite: 2000 equal spheres, and
// 2000 spheres at size ratio 5, frictionless, at the default pressure (1e4 Pa).
class Packings : public ::testing::Test {
 protected:
  static Config config(double size_ratio) {
    Config c;
    c.pack.particles = 2000;
    c.pack.friction = 0.0;
    c.particles.size_ratio = size_ratio;
    // Table 1's damping capped where it is overdamped, as the presets have it: at size ratio 5
    // the plain viscous damping would force a time step 8x smaller
    // (docs/model.md#time-step-and-stability).
    c.contact.damping = "capped";
    c.run.seed = 7;
    return c;
  }
  static const PackResult& monodisperse() {
    static const PackResult r = make_packing(config(1.0));
    return r;
  }
  // At the default criteria: with the packing's mass scaling and the rattlers out of the
  // unbalanced force ratio, size ratio 5 comes to rest in about 3e5 steps.
  static const PackResult& size_ratio_five() {
    static const PackResult r = make_packing(config(5.0));
    return r;
  }
};

TEST_F(Packings, MonodisperseFrictionlessReachesRandomClosePacking) {
  const PackResult& r = monodisperse();
  RecordProperty("packing_fraction", std::to_string(r.core.packing_fraction));
  RecordProperty("coordination", std::to_string(r.core.coordination));
  std::printf(
      "monodisperse, 2000 particles: core packing fraction %.4f, coordination %.3f "
      "(%zu core particles, %zu rattlers), pressure %.4g Pa, %llu steps\n",
      r.core.packing_fraction, r.core.coordination, r.core.particles, r.core.rattlers, r.pressure,
      static_cast<unsigned long long>(r.steps));
  EXPECT_GE(r.core.packing_fraction, 0.62);
  EXPECT_LE(r.core.packing_fraction, 0.66);
  EXPECT_GE(r.core.coordination, 5.5);
  EXPECT_LE(r.core.coordination, 6.5);
  // At rest, by the criteria it stopped on.
  EXPECT_TRUE(r.rest.at_rest(r.tuning.rest));
  EXPECT_NEAR(r.pressure, 1e4, 0.02 * 1e4);
  // The core fraction agrees with Monte Carlo points (no whole-sphere counting bias).
  const double mc = monte_carlo_fraction(r.particles, r.core.region, 60000, 5);
  EXPECT_NEAR(r.core.packing_fraction, mc, 4 * std::sqrt(mc * (1 - mc) / 60000));
  // The walls enclose every particle, and no pair overlaps beyond what a file may hold.
  for (std::size_t i = 0; i < r.particles.size(); ++i)
    ASSERT_LT(r.particles.x[i], r.box.hi.x);
  EXPECT_FALSE(first_overlap(r.particles, io::kXyzrOverlapTolerance).has_value());
}

TEST_F(Packings, SizeRatioFiveIsDenserThanMonodisperse) {
  const PackResult& five = size_ratio_five();
  // 2000 spheres at size ratio 5 fill a box under 5 d_max wide: its core is taken 1 d_max from
  // the walls (2 d_max would leave a region under one d_max wide).
  const double margin = five.particles.max_radius() * 2.0;
  const CoreMeasures core = [&] {
    CoreMeasures c;
    const Vec3 m{margin, margin, margin};
    c.region = {five.box.lo + m, five.box.hi - m};
    double solid = 0;
    for (std::size_t i = 0; i < five.particles.size(); ++i)
      solid += sphere_box_volume(five.particles.position(i), five.particles.radius[i], c.region);
    c.packing_fraction = solid / c.region.volume();
    return c;
  }();
  std::printf(
      "size ratio 5, 2000 particles: packing fraction %.4f 1 d_max from the walls "
      "(monodisperse: %.4f 2 d_max from them), box %.4f vs %.4f, %llu steps\n",
      core.packing_fraction, monodisperse().core.packing_fraction, five.box_packing_fraction,
      monodisperse().box_packing_fraction, static_cast<unsigned long long>(five.steps));
  EXPECT_GT(core.packing_fraction, monodisperse().core.packing_fraction + 0.02);
  EXPECT_GT(five.box_packing_fraction, monodisperse().box_packing_fraction);
  EXPECT_NEAR(five.pressure, 1e4, 0.02 * 1e4);
  EXPECT_TRUE(five.rest.at_rest(five.tuning.rest));
}

// Size ratio 5 at several sizes and seeds: every packing comes to rest at the default criteria,
// and its progress never runs backwards (before the rattlers were left out of the unbalanced
// force ratio and the box walls' dashpots saw the box's strain, a 1500-sphere packing at size
// ratio 5 was not at rest after 4.5e6 steps and its progress swung between 56 and 61 %).
TEST(Packing, SizeRatioFiveComesToRestForEverySeed) {
  struct Case {
    int particles;
    std::uint64_t seed;
  };
  const std::vector<Case> cases = test::small_scale()
                                      ? std::vector<Case>{{600, 1}, {600, 2}}
                                      : std::vector<Case>{{1000, 2}, {1000, 3}, {3000, 4}};
  for (const Case& k : cases) {
    Config c;
    c.pack.particles = k.particles;
    c.particles.size_ratio = 5.0;
    c.contact.damping = "capped";
    c.run.seed = k.seed;
    double last = 0.0;
    bool backwards = false;
    const PackResult r = make_packing(c, PackTuning{}, [&](const PackProgress& p) {
      backwards = backwards || p.fraction_done < last;
      last = p.fraction_done;
    });
    std::printf(
        "size ratio 5, %d particles, seed %llu: at rest after %llu steps (%.1f s), box "
        "fraction %.4f, %zu rattlers\n",
        k.particles, static_cast<unsigned long long>(k.seed),
        static_cast<unsigned long long>(r.steps), r.compaction_seconds, r.box_packing_fraction,
        r.rest.rattlers);
    EXPECT_TRUE(r.rest.at_rest(r.tuning.rest)) << k.particles << " " << k.seed;
    EXPECT_NEAR(r.pressure, 1e4, 0.02 * 1e4);
    EXPECT_FALSE(backwards) << k.particles << " " << k.seed;
    EXPECT_DOUBLE_EQ(last, 1.0);
  }
}

// A box wall moving with the affine strain that carries the particles (frame_velocity) damps
// only their motion relative to that strain: a sphere at rest in the frame feels the spring
// alone; the same wall without the frame pulls it through the dashpot at gamma times its speed.
TEST(BoxWall, ItsDashpotSeesTheParticlesMotionRelativeToTheStrain) {
  const double r = 5e-6, overlap = 1e-9, speed = 0.3, gamma = 5e-5;
  for (const bool frame : {true, false}) {
    ParticleStore p;
    p.add(1, {0, 0, r - overlap}, r, 2600.0);
    ContactParams c;
    c.friction = 0.0;  // frictionless, as before the defaults came from Config
    c.gamma_n = gamma;
    Simulation sim(std::move(p), c, 1e-9, 0.1 * r);
    PlanarWall floor;
    floor.normal = {0, 0, 1};
    floor.velocity = {0, 0, -speed};  // moving away from the sphere, as while the box expands
    if (frame) floor.frame_velocity = floor.velocity;
    sim.add_wall(floor);
    sim.prime_forces();
    // The force the sphere exerts on the wall, along the wall's normal (compression negative).
    const double spring = 1000.0 * overlap;
    const double expected = frame ? -spring : -(spring - gamma * speed);
    EXPECT_NEAR(sim.walls()[0].force.z, expected, 1e-12 * spring) << frame;
  }
}

TEST(Packing, SameBitsForAnyThreadCount) {
  // Results do not depend on the thread count. A small packing (300 spheres) at 1 and 2
  // threads ends at the same step with the same positions.
  Config c;
  c.pack.particles = 300;
  c.run.seed = 11;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const PackResult one = make_packing(c);
  omp_set_num_threads(2);
  const PackResult two = make_packing(c);
  omp_set_num_threads(before);
  ASSERT_EQ(one.steps, two.steps);
  ASSERT_EQ(one.particles.size(), two.particles.size());
  for (std::size_t i = 0; i < one.particles.size(); ++i) {
    ASSERT_EQ(one.particles.x[i], two.particles.x[i]) << i;
    ASSERT_EQ(one.particles.y[i], two.particles.y[i]) << i;
    ASSERT_EQ(one.particles.z[i], two.particles.z[i]) << i;
  }
  EXPECT_EQ(one.pressure, two.pressure);
}

class PackApp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "agglo_pack_app/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string dir_;
};

TEST_F(PackApp, BadConfigurationExitsTwoNamingTheKey) {
  const std::string out = dir_ + "/out";
  struct Case {
    std::string set, key;
  } cases[] = {{"pack.pressure=-1", "pack.pressure"},
               {"pack.presure=1e4", "pack.presure"},
               {"pack.packing_fraction_start=0.7", "pack.packing_fraction_start"},
               {"pack.particles=1", "pack.particles"},
               {"pack.friction=-0.2", "pack.friction"}};
  for (const Case& c : cases) {
    const test::AppResult r = test::run_app("pack", "--set " + c.set + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.set << "\n" << r.output;
    EXPECT_NE(r.output.find("agglo-pack: error:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.key), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out + "/packing.xyzr"));
  }
}

TEST_F(PackApp, WritesThePackingItsReportAndALammpsFile) {
  const std::string out = dir_ + "/out", lammps = dir_ + "/packing.data";
  const test::AppResult r =
      test::run_app("pack",
                    "--set pack.particles=400 --set contact.damping=capped --seed 3 --threads 1 "
                    "--quiet --out " +
                        out + " --lammps " + lammps);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ParticleStore p = io::read_xyzr(out + "/packing.xyzr", 2600.0);
  EXPECT_EQ(p.size(), 400u);
  std::ifstream in(out + "/pack.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"particles", "packing_fraction", "coordination", "pressure", "steps",
                          "wall_seconds", "seed", "config_toml", "time_split"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["particles"].get<int>(), 400);
  EXPECT_EQ(j["seed"].get<int>(), 3);
  EXPECT_NEAR(j["pressure"].get<double>(), 1e4, 200.0);
  EXPECT_TRUE(j["time_split"].contains("placement_seconds"));
  EXPECT_TRUE(j["time_split"].contains("compaction_seconds"));
  // The recorded configuration loads back to the one that ran.
  const Config back = parse_config(j["config_toml"].get<std::string>(), "pack.json");
  EXPECT_EQ(back.pack.particles, 400);
  EXPECT_EQ(back.run.seed, 3u);
  std::ifstream data(lammps);
  std::string first;
  std::getline(data, first);
  EXPECT_NE(first.find("LAMMPS data file"), std::string::npos);
}

}  // namespace
}  // namespace agglo
