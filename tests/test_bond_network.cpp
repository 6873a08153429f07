// The force network by size class of pair (measures/bond_network.hpp) and agglo-bonds: Rumpf's
// formula for equal spheres all holding one force, a hand-worked polydisperse set whose classes
// add up to the whole, the factorisation of S_R / Phi, and the app's figures against a sum over the
// frame's own contacts file read here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <nlohmann/json.hpp>

#include "agglo/io/xyzr.hpp"
#include "agglo/measures/bond_network.hpp"
#include "app_runner.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

TEST(BondNetwork, EqualSpheresAllHoldingOneForceGiveRumpfsFormula) {
  // Ten spheres of radius R, twelve pairs each in tension at F over l = 2R: S_R / Phi must be
  // Rumpf's Z F / (pi d^2) over gamma / R, i.e. Z F / (4 pi gamma R), with Z = 2.4.
  const double R = 3e-6, F = 2.5e-7, gamma = 0.072, kappa = 0.4;
  const std::vector<double> radius(10, R);
  std::vector<NetworkPair> pairs;
  for (int k = 0; k < 12; ++k)
    pairs.push_back({k % 10, (k + 3) % 10, -F, 2 * R});
  const BondNetwork net = bond_network(radius, pairs, 3, kappa);
  ASSERT_EQ(net.classes.size(), 1u);  // equal radii: one class whatever was asked
  EXPECT_DOUBLE_EQ(net.coordination(), 2.4);
  EXPECT_DOUBLE_EQ(net.tension_fraction(), 1.0);
  EXPECT_DOUBLE_EQ(net.size_factor(), 1.0);
  EXPECT_NEAR(net.rumpf_over_phi(net.all, gamma), 2.4 * F / (4 * kPi * gamma * R),
              1e-14 * 2.4 * F / (4 * kPi * gamma * R));
  // Touching spheres at the largest force carry kappa R over 2R each.
  EXPECT_NEAR(net.all.tensile_moment / net.all.touching_moment, F / (kappa * R), 1e-14);
  EXPECT_EQ(net.classes[0].pairs, 12u);
}

TEST(BondNetwork, ClassesSplitThePairsAsWorkedOutByHandAndAddUpToTheWhole) {
  // Radii 1, 1, 2, 4 (metres, to keep the arithmetic readable), two classes in log R: the edge is
  // at 2, so the spheres of radius 1 are class 0 and those of 2 and 4 class 1.
  const std::vector<double> radius = {1, 1, 2, 4};
  const std::vector<NetworkPair> pairs = {
      {0, 1, -1.0, 2.0},  // class (0,0), tension
      {1, 2, -2.0, 3.0},  // (0,1), tension
      {2, 3, 5.0, 6.0},   // (1,1), compression
      {3, 0, -0.5, 5.0},  // (0,1), tension, listed larger first
  };
  const double kappa = 1.0, gamma = 1.0;
  const BondNetwork net = bond_network(radius, pairs, 2, kappa);
  ASSERT_EQ(net.class_edges.size(), 3u);
  EXPECT_DOUBLE_EQ(net.class_edges[1], 2.0);
  ASSERT_EQ(net.classes.size(), 3u);
  const PairClass &c00 = net.classes[0], &c01 = net.classes[1], &c11 = net.classes[2];
  EXPECT_EQ(c00.small, 0);
  EXPECT_EQ(c01.large, 1);
  EXPECT_EQ(c11.small, 1);
  EXPECT_EQ(c00.pairs, 1u);
  EXPECT_EQ(c01.pairs, 2u);
  EXPECT_EQ(c11.pairs, 1u);
  EXPECT_EQ(c01.tensile, 2u);
  EXPECT_EQ(c11.tensile, 0u);
  EXPECT_DOUBLE_EQ(c01.tensile_force, 2.5);
  EXPECT_DOUBLE_EQ(c01.tensile_moment, 2.0 * 3.0 + 0.5 * 5.0);
  EXPECT_DOUBLE_EQ(c01.touching_moment, std::sqrt(2.0) * 3.0 + 2.0 * 5.0);
  EXPECT_DOUBLE_EQ(c11.compressive_moment, 30.0);
  EXPECT_DOUBLE_EQ(c00.touching_moment, 2.0);
  EXPECT_EQ(net.all.pairs, 4u);
  EXPECT_EQ(net.all.tensile, 3u);
  EXPECT_DOUBLE_EQ(net.all.tensile_moment, 10.5);
  EXPECT_DOUBLE_EQ(net.mean_radius, 2.0);
  EXPECT_DOUBLE_EQ(net.mean_radius_cubed, 74.0 / 4);
  EXPECT_DOUBLE_EQ(net.solid_volume, 4.0 / 3.0 * kPi * 74.0);
  // S_R / Phi = sum |f| l <R> / (3 gamma V_s), and the same as the product of its factors
  // Z x_t <|f| l>_t / (gamma <R>^2) g / (8 pi).
  const double whole = 10.5 * 2.0 / (3.0 * 4.0 / 3.0 * kPi * 74.0);
  EXPECT_NEAR(net.rumpf_over_phi(net.all, gamma), whole, 1e-15);
  const double factors = net.coordination() * net.tension_fraction() * (10.5 / 3) / (2.0 * 2.0) *
                         net.size_factor() / (8 * kPi);
  EXPECT_NEAR(net.rumpf_over_phi(net.all, gamma), factors, 1e-15);
  EXPECT_NEAR(net.rumpf_over_phi(c00, gamma) + net.rumpf_over_phi(c01, gamma) +
                  net.rumpf_over_phi(c11, gamma),
              whole, 1e-15);
}

TEST(BondNetwork, ThreeClassesNumberTheirPairsInOrder) {
  // Radii 1, 2, 4, 8 over three classes of equal width in log R: edges 1, 2, 4, 8, so the spheres
  // are classes 0, 1, 2, 2 (8 is r_max, in the last class). The six class pairs in order (0,0),
  // (0,1), (0,2), (1,1), (1,2), (2,2); one pair each into (1,2) and (2,2), listed both ways.
  const std::vector<double> radius = {1, 2, 4, 8};
  const BondNetwork net = bond_network(radius,
                                       {{1, 2, -1.0, 6.0},   // (1,2)
                                        {3, 2, -2.0, 12.0},  // (2,2)
                                        {2, 1, -3.0, 6.0},   // (1,2) again
                                        {0, 3, 4.0, 9.0}},   // (0,2), compression
                                       3, 1.0);
  ASSERT_EQ(net.classes.size(), 6u);
  const int expect[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(net.classes[c].small, expect[c][0]) << c;
    EXPECT_EQ(net.classes[c].large, expect[c][1]) << c;
  }
  EXPECT_NEAR(net.class_edges[1], 2.0, 1e-15);
  EXPECT_NEAR(net.class_edges[2], 4.0, 1e-15);
  EXPECT_EQ(net.classes[4].pairs, 2u);
  EXPECT_DOUBLE_EQ(net.classes[4].tensile_moment, 6.0 + 18.0);
  EXPECT_DOUBLE_EQ(net.classes[4].touching_moment, 2 * std::sqrt(8.0) * 6.0);
  EXPECT_EQ(net.classes[5].pairs, 1u);
  EXPECT_DOUBLE_EQ(net.classes[5].touching_moment, std::sqrt(32.0) * 12.0);
  EXPECT_EQ(net.classes[2].pairs, 1u);
  EXPECT_DOUBLE_EQ(net.classes[2].compressive_moment, 36.0);
  for (int c : {0, 1, 3})
    EXPECT_EQ(net.classes[c].pairs, 0u) << c;
}

TEST(BondNetwork, RefusesPairsOutsideTheSetAndNoClasses) {
  EXPECT_THROW(bond_network({1.0, 1.0}, {{0, 2, -1.0, 1.0}}, 1, 1.0), std::invalid_argument);
  EXPECT_THROW(bond_network({1.0, 1.0}, {{-1, 1, -1.0, 1.0}}, 1, 1.0), std::invalid_argument);
  EXPECT_THROW(bond_network({1.0}, {}, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(bond_network({1.0, 0.0}, {}, 1, 1.0), std::invalid_argument);
  EXPECT_THROW(bond_network({1.0, std::nan("")}, {}, 1, 1.0), std::invalid_argument);
}

class BondsApp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "agglo_bonds_app/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string dir_;
};

TEST_F(BondsApp, FiguresAreTheSumsOverTheFramesContactsFile) {
  const std::string granule = dir_ + "/granule.xyzr", run = dir_ + "/compress";
  io::write_xyzr(granule, fcc_ball(15e-6, 5e-6, 0.001, 2600.0));
  const std::string preset = std::string(AGGLO_SOURCE_DIR) + "/data/presets/paper.toml";
  ASSERT_EQ(test::run_app("compress",
                          "--granule " + granule + " --config " + preset +
                              " --set compress.relax_time=2e-6 --set compress.strain_max=0.02"
                              " --set compress.platen_speed=0.02 --set compress.vtk_every=2000"
                              " --quiet --out " +
                              run)
                .exit_code,
            0);
  const std::string json = dir_ + "/bonds.json";
  const test::AppResult r =
      test::run_app("bonds", run + "/vtk --frame 1 --config " + preset +
                                 " --set capillary.surface_tension=0.05 --out " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j;
  std::ifstream(json) >> j;

  // The sums worked out here from the frame's files, read with VTK's reader.
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((run + "/vtk/contacts_000001.vtp").c_str());
  reader->Update();
  vtkPolyData* contacts = reader->GetOutput();
  vtkNew<vtkXMLPolyDataReader> preader;
  preader->SetFileName((run + "/vtk/particles_000001.vtp").c_str());
  preader->Update();
  vtkDataArray* radius = preader->GetOutput()->GetPointData()->GetArray("radius");
  ASSERT_NE(radius, nullptr);
  double sum_r = 0, sum_r3 = 0;
  const vtkIdType n = radius->GetNumberOfTuples();
  for (vtkIdType i = 0; i < n; ++i) {
    sum_r += radius->GetTuple1(i);
    sum_r3 += std::pow(radius->GetTuple1(i), 3);
  }
  vtkDataArray* fn = contacts->GetCellData()->GetArray("normal_force");
  vtkDataArray* branch = contacts->GetCellData()->GetArray("branch");
  ASSERT_NE(fn, nullptr);
  ASSERT_NE(branch, nullptr);
  std::size_t tensile = 0;
  double moment = 0, compressive = 0;
  for (vtkIdType c = 0; c < contacts->GetNumberOfCells(); ++c) {
    double l[3];
    branch->GetTuple(c, l);
    const double length = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    const double f = fn->GetTuple1(c);
    if (f < 0) {
      ++tensile;
      moment += -f * length;
    } else {
      compressive += f * length;
    }
  }
  ASSERT_GT(tensile, 10u);  // a wet granule under load: bonds in tension and contacts pressed
  ASSERT_GT(compressive, 0.0);
  const std::size_t pairs = static_cast<std::size_t>(contacts->GetNumberOfCells());
  EXPECT_EQ(j["particles"].get<std::size_t>(), static_cast<std::size_t>(n));
  EXPECT_EQ(j["all"]["pairs"].get<std::size_t>(), pairs);
  EXPECT_EQ(j["all"]["tensile"].get<std::size_t>(), tensile);
  EXPECT_DOUBLE_EQ(j["coordination"].get<double>(), 2.0 * pairs / n);
  EXPECT_NEAR(j["all"]["tensile_moment"].get<double>(), moment, 1e-12 * moment);
  EXPECT_NEAR(j["all"]["compressive_moment"].get<double>(), compressive, 1e-12 * compressive);
  const double mean_r = sum_r / n, solid = 4.0 / 3.0 * kPi * sum_r3;
  EXPECT_NEAR(j["all"]["rumpf_over_phi"].get<double>(), moment * mean_r / (3 * 0.05 * solid),
              1e-12 * moment * mean_r / (3 * 0.05 * solid));
  EXPECT_DOUBLE_EQ(j["surface_tension"].get<double>(), 0.05);
  // The per-bond figures: means over the pairs in tension, in units of gamma <R> and gamma <R>^2.
  EXPECT_NEAR(j["all"]["mean_tensile_moment_over_gamma_r2"].get<double>(),
              moment / tensile / (0.05 * mean_r * mean_r),
              1e-12 * moment / tensile / (0.05 * mean_r * mean_r));
  EXPECT_NEAR(j["all"]["tension_fraction"].get<double>(), double(tensile) / pairs, 1e-15);
  EXPECT_DOUBLE_EQ(j["all"]["share_of_rumpf"].get<double>(), 1.0);
  // Equal spheres touching at Richefeu's largest force would carry kappa R over 2R each.
  const double kappa = j["kappa"].get<double>();
  const double touching = tensile * kappa * mean_r * 2 * mean_r;
  EXPECT_NEAR(j["all"]["carried_over_touching"].get<double>(), moment / touching,
              1e-12 * moment / touching);
  EXPECT_NE(r.output.find("S_R/Phi"), std::string::npos) << r.output;
}

TEST_F(BondsApp, BadInputExitsTwoNamingWhatIsWrong) {
  auto r = test::run_app("bonds", dir_ + "/nothing_here");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nothing_here"), std::string::npos) << r.output;
  r = test::run_app("bonds", dir_ + " --classes 9");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--classes"), std::string::npos) << r.output;
  r = test::run_app("bonds",
                    dir_ + " --set capillary.surface_tension=0 --out " + dir_ + "/bonds.json");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("capillary.surface_tension"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/bonds.json"));
}

}  // namespace
}  // namespace agglo
