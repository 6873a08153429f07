// The same run gives the same bits for any thread count (docs/validation.md, "Determinism").
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "agglo/engine/stepper.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/measures/measure.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

struct Final {
  ParticleStore particles;
  std::vector<PlanarWall> walls;
  std::uint64_t builds;
  double kinetic;
};

Final run_with_threads(int threads) {
  omp_set_num_threads(threads);
  ContactParams c;
  c.friction = 0.5;
  c.damping_law = law_index<DampingLaws>("ratio");
  c.laws.set(kDampingRatio, 0.3);
  c.k_t = 800.0;
  const double r_min = 1e-6, r_max = 2e-6;
  ParticleStore p = test::jittered_cluster(8, r_min, r_max, 0.01, 3.0, 7);
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, 5e-11, skin);
  // A box of walls closing in, so walls, rebuilds and friction all take part.
  const double extent = 8 * 2.0 * r_max;
  const Vec3 centre{0.5 * extent - r_max, 0.5 * extent - r_max, 0.5 * extent - r_max};
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      PlanarWall w;
      Vec3 n{};
      (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = -side;
      w.normal = n;
      w.point = centre - (0.5 * extent) * n;
      w.velocity = 2.0 * n;
      w.friction = 0.3;
      sim.add_wall(w);
    }
  }
  sim.run(2000);
  return {sim.particles(), sim.walls(), sim.pairs().builds(), kinetic_energy(sim.particles())};
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

TEST(Determinism, TwoThousandStepsGiveTheSameBitsOnOneAndTwoThreads) {
  const int before = omp_get_max_threads();
  const Final one = run_with_threads(1);
  const Final two = run_with_threads(2);
  omp_set_num_threads(before);
  const ParticleStore& a = one.particles;
  const ParticleStore& b = two.particles;
  EXPECT_GT(one.builds, 1u) << "the run should rebuild its pair list";
  EXPECT_TRUE(same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z));
  EXPECT_TRUE(same_bits(a.vx, b.vx) && same_bits(a.vy, b.vy) && same_bits(a.vz, b.vz));
  EXPECT_TRUE(same_bits(a.wx, b.wx) && same_bits(a.wy, b.wy) && same_bits(a.wz, b.wz));
  EXPECT_TRUE(same_bits(a.fx, b.fx) && same_bits(a.tx, b.tx));
  EXPECT_EQ(std::memcmp(&one.kinetic, &two.kinetic, sizeof(double)), 0);
  for (std::size_t w = 0; w < one.walls.size(); ++w) {
    EXPECT_EQ(std::memcmp(&one.walls[w].force, &two.walls[w].force, sizeof(Vec3)), 0) << w;
  }
  // The run did something: the walls carry load.
  EXPECT_GT(norm(one.walls[0].force), 0.0);
}

}  // namespace
}  // namespace agglo
