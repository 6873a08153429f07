// Particle-set files (docs/apps.md, "The experiment, step by step"): the .xyzr text format round
// trip to the same bits, the reader's refusal of malformed files with the file and the line (an
// overlapping pair with both ids and both lines, found with the cell grid), and the LAMMPS data
// export, read back by LAMMPS itself when `lmp` is installed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/experiments/overlap.hpp"
#include "agglo/experiments/packing.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/xyzr.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

class Xyzr : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("agglo_xyzr_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The InputError message of reading `text` as a file.
  std::string refusal(const std::string& text) const {
    const std::string path = write("bad.xyzr", text);
    try {
      io::read_xyzr(path, 2600.0);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
  }
  fs::path dir_;
};

// A few spheres far apart with awkward coordinates: no decimal representation shorter than 17
// digits would give them back.
ParticleStore awkward_set() {
  ParticleStore p;
  Random rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 at{1e-4 * k + 1.0 / 3.0 * 1e-7, -std::sqrt(2.0) * 1e-5 + 1e-4 * (k % 7),
                  std::nextafter(1e-5, 1.0) * (k % 11) + 1e-300};
    p.add(k * 13 - 50, at, 1e-6 * (1.0 + 0.1 * rng.uniform()), 2600.0);
  }
  return p;
}

TEST_F(Xyzr, WriteThenReadGivesTheSameBits) {
  const ParticleStore p = awkward_set();
  const std::string path = (dir_ / "set.xyzr").string();
  io::write_xyzr(path, p);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "# id x y z radius");
  const ParticleStore q = io::read_xyzr(path, 2600.0);
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(q.id[i], p.id[i]);
    // Bitwise: == on doubles is what is meant here.
    EXPECT_EQ(q.x[i], p.x[i]) << i;
    EXPECT_EQ(q.y[i], p.y[i]) << i;
    EXPECT_EQ(q.z[i], p.z[i]) << i;
    EXPECT_EQ(q.radius[i], p.radius[i]) << i;
    EXPECT_EQ(q.inv_mass[i], p.inv_mass[i]) << i;
  }
  // And once more: the second file is the same text as the first.
  const std::string again = (dir_ / "again.xyzr").string();
  io::write_xyzr(again, q);
  std::ifstream a(path), b(again);
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
}

TEST_F(Xyzr, MalformedFilesNameTheFileAndTheLine) {
  const std::string head = "# id x y z radius\n1 0 0 0 1e-6\n";
  struct Case {
    std::string text, expect;
  } cases[] = {
      {head + "2 1e-5 0 1e-6\n", ":3: missing column 'radius'"},
      {head + "2 1e-5 0\n", ":3: missing column 'z'"},
      {head + "2 1e-5 zero 0 1e-6\n", ":3: y 'zero' is not a finite number"},
      {head + "2 1e-5 0 0 1e-6x\n", ":3: radius '1e-6x' is not a finite number"},
      {head + "2 1e-5 0 0 nan\n", ":3: radius 'nan' is not a finite number"},
      {head + "2.5 1e-5 0 0 1e-6\n", ":3: id '2.5' is not an integer"},
      {head + "2 1e-5 0 0 -1e-6\n", ":3: radius -1e-6 must be > 0"},
      {head + "2 1e-5 0 0 0\n", ":3: radius 0 must be > 0"},
      {head + "\n# a comment\n1 1e-5 0 0 1e-6\n", ":5: duplicate id 1"},
      {head + "2 1e-5 0 0 1e-6 7\n", ":3: 6 columns, expected 5"},
  };
  for (const Case& c : cases) {
    const std::string msg = refusal(c.text);
    EXPECT_NE(msg.find("bad.xyzr" + c.expect), std::string::npos) << msg;
  }
  EXPECT_NE(refusal("# id x y z radius\n").find("bad.xyzr: no particles"), std::string::npos);
  try {
    io::read_xyzr((dir_ / "missing.xyzr").string(), 2600.0);
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.xyzr: cannot open"), std::string::npos);
  }
}

TEST_F(Xyzr, OverlappingPairNamesBothIdsAndLines) {
  // Particles 10 and 30 overlap by 5 % of the smaller radius; 20 is apart from both. The error
  // names the line of the second of the pair (line 5) and the first's id and line (line 2).
  const std::string text =
      "# id x y z radius\n"
      "10 0 0 0 1e-6\n"
      "20 1e-5 0 0 1e-6\n"
      "# a comment line counts too\n"
      "30 1.9e-6 0 0 1e-6\n";
  const std::string msg = refusal(text);
  EXPECT_NE(msg.find("bad.xyzr:5: particle 30 overlaps particle 10 (line 2)"), std::string::npos)
      << msg;
  // The same pair within the tolerance (1e-4 of a radius, as in a packing under pressure) is
  // accepted.
  const std::string ok =
      write("ok.xyzr", "# id x y z radius\n10 0 0 0 1e-6\n30 1.9999e-6 0 0 1e-6\n");
  EXPECT_EQ(io::read_xyzr(ok, 2600.0).size(), 2u);
  // And refused when the caller asks for no overlap at all; accepted with the check off.
  EXPECT_THROW(io::read_xyzr(ok, 2600.0, 0.0), InputError);
  EXPECT_EQ(io::read_xyzr(write("far.xyzr", text), 2600.0, INFINITY).size(), 3u);
}

TEST(Overlap, CellGridSearchAgreesWithAllPairs) {
  // Random spheres of two sizes, dense enough that some overlap: the pair found is the one the
  // all-pairs scan in reading order finds first.
  Random rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    ParticleStore p;
    for (int k = 0; k < 300; ++k)
      p.add(k, {rng.uniform(0, 1e-4), rng.uniform(0, 1e-4), rng.uniform(0, 1e-4)},
            rng.uniform() < 0.5 ? 1e-6 : 2e-6 + 2e-6 * trial / 20.0, 2600.0);
    std::optional<Overlap> expected;
    for (std::size_t j = 0; j < p.size() && !expected; ++j)
      for (std::size_t i = 0; i < j && !expected; ++i) {
        const double reach = p.radius[i] + p.radius[j] - 1e-2 * std::min(p.radius[i], p.radius[j]);
        if (norm(p.position(j) - p.position(i)) < reach) expected = Overlap{i, j, 0};
      }
    const std::optional<Overlap> found = first_overlap(p, 1e-2);
    ASSERT_EQ(found.has_value(), expected.has_value()) << trial;
    if (found) {
      EXPECT_EQ(found->first, expected->first) << trial;
      EXPECT_EQ(found->second, expected->second) << trial;
    }
  }
}

// The LAMMPS binary, if one is on PATH.
std::string lammps_binary() {
  for (const char* name : {"lmp", "lmp_serial", "lmp_stable", "lammps"}) {
    const std::string probe = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return name;
  }
  return {};
}

TEST_F(Xyzr, LammpsDataFileHasTheAtomsAndIsReadByLammps) {
  Random rng(5);
  const Placement placed =
      random_placement(sample_diameters(300, 2e-6, 10e-6, rng), 0.2, 2600.0, rng);
  const std::string path = (dir_ / "packing.data").string();
  io::write_lammps_data(path, placed.particles, placed.box, "test");

  // The file itself: counts, box, one Atoms line per particle with diameter and density.
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("300 atoms\n1 atom types\n"), std::string::npos);
  EXPECT_NE(text.find(" xlo xhi\n"), std::string::npos);
  const auto atoms = text.find("Atoms # sphere\n\n");
  const auto velocities = text.find("\nVelocities\n\n");
  ASSERT_NE(atoms, std::string::npos);
  ASSERT_NE(velocities, std::string::npos);
  std::istringstream section(text.substr(atoms, velocities - atoms));
  std::string line;
  std::getline(section, line);
  std::getline(section, line);
  int rows = 0;
  while (std::getline(section, line) && !line.empty()) {
    std::istringstream w(line);
    long long id;
    int type;
    double diameter, density, x, y, z;
    ASSERT_TRUE(w >> id >> type >> diameter >> density >> x >> y >> z) << line;
    const std::size_t i = static_cast<std::size_t>(rows);
    EXPECT_EQ(id, placed.particles.id[i]);
    EXPECT_EQ(type, 1);
    EXPECT_EQ(diameter, 2.0 * placed.particles.radius[i]);
    EXPECT_NEAR(density, 2600.0, 1e-9);
    EXPECT_EQ(x, placed.particles.x[i]);
    ++rows;
  }
  EXPECT_EQ(rows, 300);

  // Ids LAMMPS cannot take are refused before anything is written.
  ParticleStore zero = placed.particles;
  zero.id[0] = 0;
  EXPECT_THROW(io::write_lammps_data((dir_ / "zero.data").string(), zero, placed.box, "x"),
               InputError);
  EXPECT_FALSE(fs::exists(dir_ / "zero.data"));

  const std::string lmp = lammps_binary();
  if (lmp.empty()) GTEST_SKIP() << "LAMMPS (lmp) is not installed: read_data not tried";
  const std::string script = write("in.read",
                                   "units si\n"
                                   "atom_style sphere\n"
                                   "boundary f f f\n"
                                   "read_data " +
                                       path +
                                       "\n"
                                       "variable n equal count(all)\n"
                                       "variable m equal mass(all)\n"
                                       "print \"AGGLO atoms ${n} mass ${m}\"\n");
  const std::string log = (dir_ / "lammps.out").string();
  const std::string command =
      lmp + " -in " + script + " -log none -screen " + log + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << "LAMMPS failed: see " << log;
  std::ifstream out(log);
  std::string screen((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  EXPECT_NE(screen.find("AGGLO atoms 300 mass"), std::string::npos) << screen;
  EXPECT_EQ(screen.find("ERROR"), std::string::npos) << screen;
  // The total mass LAMMPS computes from diameter and density is the particles' own.
  double mass = 0;
  for (std::size_t i = 0; i < placed.particles.size(); ++i)
    mass += placed.particles.mass(i);
  const auto at = screen.find("AGGLO atoms 300 mass ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(screen.substr(at + 21)), mass, 1e-9 * mass) << screen;
}

}  // namespace
}  // namespace agglo
