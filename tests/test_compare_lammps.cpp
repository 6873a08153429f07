// The input of bench/compare-lammps: a LAMMPS data file written by write_lammps_data and read back
// by read_lammps_data gives the same positions, radii, velocities, spins and box bits, and masses
// within a few roundings (LAMMPS, too, recomputes the mass from diameter and density); a malformed
// file is refused with its file and line. (The physics agreement with LAMMPS itself is the CTest
// compare_lammps_check, which runs bench/compare-lammps --check.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/io/lammps_data.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

class LammpsData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("agglo_lammps_data_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string refusal(const std::string& text) const {
    const std::string file = path("bad.data");
    std::ofstream(file) << text;
    try {
      io::read_lammps_data(file);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
  }
  fs::path dir_;
};

TEST_F(LammpsData, RoundTripKeepsEveryBit) {
  Random rng(3);
  ParticleStore p;
  for (int k = 0; k < 50; ++k) {
    const std::size_t i =
        p.add(3 * k + 1, {rng.uniform(0, 1e-4), rng.uniform(0, 1e-4), rng.uniform(0, 1e-4)},
              rng.uniform(1e-6, 5e-6), 2600.0);
    p.set_velocity(i, {rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-1, 1)});
    p.set_angular_velocity(i, {rng.uniform(-1e3, 1e3), 0.0, rng.uniform(-1e3, 1e3)});
  }
  const Box box{{-1e-5, -2e-5, -3e-5}, {1.1e-4, 1.2e-4, 1.3e-4}};
  io::write_lammps_data(path("w.data"), p, box, "round trip");
  const io::LammpsData back = io::read_lammps_data(path("w.data"));
  ASSERT_EQ(back.particles.size(), p.size());
  EXPECT_EQ(back.box.lo.x, box.lo.x);
  EXPECT_EQ(back.box.hi.z, box.hi.z);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParticleStore& q = back.particles;
    EXPECT_EQ(q.id[i], p.id[i]);
    EXPECT_EQ(q.x[i], p.x[i]);
    EXPECT_EQ(q.z[i], p.z[i]);
    EXPECT_EQ(q.radius[i], p.radius[i]);
    EXPECT_EQ(q.vx[i], p.vx[i]);
    EXPECT_EQ(q.vz[i], p.vz[i]);
    EXPECT_EQ(q.wx[i], p.wx[i]);
    EXPECT_EQ(q.wy[i], p.wy[i]);
    EXPECT_NEAR(q.mass(i), p.mass(i), 1e-15 * p.mass(i));
  }
}

TEST_F(LammpsData, MalformedFilesAreRefusedWithTheLine) {
  const std::string head =
      "title\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # "
      "sphere\n\n";
  EXPECT_NE(refusal(head + "1 1 0.1 2600 0.5 0.5 0.5\n").find("announces 2 atoms"),
            std::string::npos);
  EXPECT_NE(refusal(head + "1 1 0.1 2600 0.5 0.5\n").find("bad.data:12:"), std::string::npos);
  EXPECT_NE(refusal(head + "1 1 0.1 2600 0.5 0.5 x\n2 1 0.1 2600 0.2 0.2 0.2\n")
                .find("'x' is not a finite number"),
            std::string::npos);
  EXPECT_NE(refusal(head + "1 1 0.1 2600 0.5 0.5 0.5\n1 1 0.1 2600 0.2 0.2 0.2\n")
                .find("duplicate atom id 1"),
            std::string::npos);
  EXPECT_NE(refusal(head + "1 1 0.1 2600 0.5 0.5 0.5\n2 1 0.1 2600 0.2 0.2 0.2\n\nVelocities\n\n"
                           "3 0 0 0 0 0 0\n")
                .find("velocity of atom 3"),
            std::string::npos);
  EXPECT_NE(refusal("title\n\n1 atoms\n0 1 xlo xhi\n\nAtoms # sphere\n\n1 1 0.1 2600 0 0 0\n")
                .find("lacks the box"),
            std::string::npos);
}

}  // namespace
}  // namespace agglo
