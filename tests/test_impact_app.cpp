// agglo-impact as a user runs it: every measure of summary.json recomputed from the run's first
// and last VTK frames alone (particles, bonds and contacts as lines, the wall), and the same files
// on one and two threads.
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>

#include "agglo/io/pvd.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/measures/fragments.hpp"
#include "app_runner.hpp"
#include "files.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

vtkSmartPointer<vtkPolyData> read_vtp(const std::string& path) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u) << path;
  return reader->GetOutput();
}

// What one frame says: the particles (store order, as the lines number them), the bonds and the
// contacts between them, the wall's height.
struct FrameScene {
  std::vector<double> z, radius, mass;
  std::vector<int> fragment;
  std::set<std::pair<long, long>> bonds;   // by particle id
  std::vector<std::pair<int, int>> links;  // bonds and contacts, by point index
  double wall_z = 0;
};

FrameScene read_frame(const std::string& dir, const std::string& particles,
                      const std::string& contacts, const std::string& target) {
  FrameScene f;
  const auto p = read_vtp(dir + "/" + particles);
  const vtkIdType n = p->GetNumberOfPoints();
  vtkDataArray* radius = p->GetPointData()->GetArray("radius");
  vtkDataArray* id = p->GetPointData()->GetArray("id");
  vtkDataArray* fragment = p->GetPointData()->GetArray("fragment");
  EXPECT_TRUE(radius && id && fragment) << particles;
  std::vector<long> ids(static_cast<std::size_t>(n));
  for (vtkIdType k = 0; k < n; ++k) {
    double x[3];
    p->GetPoint(k, x);
    const double r = radius->GetTuple1(k);
    f.z.push_back(x[2]);
    f.radius.push_back(r);
    f.mass.push_back(2600.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    f.fragment.push_back(static_cast<int>(fragment->GetTuple1(k)));
    ids[static_cast<std::size_t>(k)] = static_cast<long>(id->GetTuple1(k));
  }
  const auto c = read_vtp(dir + "/" + contacts);
  vtkDataArray* bond = c->GetCellData()->GetArray("bond_volume");
  vtkDataArray* touching = c->GetCellData()->GetArray("in_contact");
  EXPECT_TRUE(bond && touching) << contacts;
  vtkNew<vtkIdList> ends;
  for (vtkIdType cell = 0; cell < c->GetNumberOfCells(); ++cell) {
    c->GetCellPoints(cell, ends);
    const auto i = static_cast<int>(ends->GetId(0)), j = static_cast<int>(ends->GetId(1));
    const bool bonded = bond->GetTuple1(cell) > 0.0;
    if (bonded) f.bonds.insert(std::minmax(ids[i], ids[j]));
    if (bonded || touching->GetTuple1(cell) != 0.0) f.links.emplace_back(i, j);
  }
  const auto w = read_vtp(dir + "/" + target);
  double x[3];
  w->GetPoint(0, x);
  f.wall_z = x[2];
  return f;
}

nlohmann::json read_json(const std::string& path) {
  return nlohmann::json::parse(test::read_all(path));
}

class ImpactAppRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Its own folder a process: ctest runs each test of the suite in a process of its own, side by
    // side.
    dir_ = ::testing::TempDir() + "agglo_impact_app_" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    io::write_xyzr(dir_ + "/granule.xyzr", test::fcc_cluster(3, 5e-6, 0.0, 0.0, 1));
    const std::string args =
        " --granule " + dir_ +
        "/granule.xyzr --quiet --set contact.damping=capped --set capillary.kappa=0.45"
        " --set impact.velocity=20 --set impact.duration_max=2e-5 --set impact.output_every=500"
        " --set impact.vtk_every=5000";
    one_ = test::run_app("impact", "--threads 1 --out " + dir_ + "/one" + args);
    two_ = test::run_app("impact", "--threads 2 --out " + dir_ + "/two" + args);
  }
  static std::string dir_;
  static test::AppResult one_, two_;
};
std::string ImpactAppRun::dir_;
test::AppResult ImpactAppRun::one_, ImpactAppRun::two_;

TEST_F(ImpactAppRun, EveryMeasureFollowsFromTheFirstAndLastFrames) {
  ASSERT_EQ(one_.exit_code, 0) << one_.output;
  const std::string vtk = dir_ + "/one/vtk";
  const auto particles = io::read_pvd(vtk + "/particles.pvd");
  const auto contacts = io::read_pvd(vtk + "/contacts.pvd");
  const auto target = io::read_pvd(vtk + "/target.pvd");
  ASSERT_GE(particles.size(), 3u);  // launch, every 5000 steps, the end
  const FrameScene first =
      read_frame(vtk, particles.front().file, contacts.front().file, target.front().file);
  const FrameScene last =
      read_frame(vtk, particles.back().file, contacts.back().file, target.back().file);
  const nlohmann::json s = read_json(dir_ + "/one/summary.json");

  // Damage: the bonds at launch that the end no longer holds.
  std::size_t kept = 0;
  for (const auto& b : first.bonds)
    kept += last.bonds.count(b);
  EXPECT_EQ(s["initial_bonds"].get<std::size_t>(), first.bonds.size());
  EXPECT_EQ(s["final_bonds"].get<std::size_t>(), last.bonds.size());
  EXPECT_EQ(s["damage_ratio"].get<double>(), static_cast<double>(first.bonds.size() - kept) /
                                                 static_cast<double>(first.bonds.size()));
  EXPECT_GT(s["damage_ratio"].get<double>(), 0.0);

  // Fragments: the components of the bonds and contacts, and the frame's own fragment array.
  const Fragments f = connected_components(last.z.size(), last.links, last.mass);
  EXPECT_EQ(s["fragments"].get<std::size_t>(), f.count());
  EXPECT_GT(f.count(), 1u);
  EXPECT_EQ(s["fines"].get<std::size_t>(), f.fines());
  EXPECT_NEAR(s["largest_fragment_mass_fraction"].get<double>(), f.largest_mass_fraction(), 1e-12);
  EXPECT_EQ(last.fragment, f.of);
  EXPECT_EQ(std::set<int>(first.fragment.begin(), first.fragment.end()).size(), 1u);

  // Capture: the mass touching the wall.
  double captured = 0, mass = 0;
  for (std::size_t i = 0; i < last.z.size(); ++i) {
    mass += last.mass[i];
    if (last.z[i] - last.radius[i] < last.wall_z) captured += last.mass[i];
  }
  EXPECT_NEAR(s["capture_ratio"].get<double>(), captured / mass, 1e-12);

  // fragments.csv: one row a fragment, with its particles and mass.
  const std::string csv = test::read_all(dir_ + "/one/fragments.csv");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), f.count() + 1);
  EXPECT_NEAR(std::abs(s["energy_balance_error"].get<double>()), 0.0, 1e-3);
}

TEST_F(ImpactAppRun, OneAndTwoThreadsWriteTheSameFiles) {
  ASSERT_EQ(one_.exit_code, 0) << one_.output;
  ASSERT_EQ(two_.exit_code, 0) << two_.output;
  for (const char* file : {"series.csv", "fragments.csv", "final.xyzr"})
    EXPECT_EQ(test::read_all(dir_ + "/one/" + file), test::read_all(dir_ + "/two/" + file)) << file;
  nlohmann::json a = read_json(dir_ + "/one/summary.json"),
                 b = read_json(dir_ + "/two/summary.json");
  for (const char* timing : {"wall_seconds", "particle_steps_per_second", "threads"}) {
    a.erase(timing);
    b.erase(timing);
  }
  EXPECT_EQ(a.dump(), b.dump());
}

}  // namespace
}  // namespace agglo

namespace agglo {
namespace {

// agglo-run with run.experiment = "impact": pack, extract and throw, then reused as done.
TEST(ImpactAppRunStages, AggloRunPacksExtractsAndThrows) {
  const std::string out = ::testing::TempDir() + "agglo_run_impact";
  fs::remove_all(out);
  const std::string args =
      "--out " + out +
      " --threads 1 --set run.experiment=impact --set pack.particles=700"
      " --set granule.particles=100 --set contact.damping=capped --set impact.velocity=5"
      " --set impact.duration_max=1e-5 --set impact.quiet_time=1e-5";
  const test::AppResult first = test::run_app("run", args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("fragments"), std::string::npos) << first.output;
  const nlohmann::json s = read_json(out + "/impact/summary.json");
  EXPECT_EQ(s["impact_velocity"].get<double>(), 5.0);
  EXPECT_EQ(s["particles"].get<std::size_t>(), 100u);
  EXPECT_FALSE(fs::exists(out + "/compress"));
  const test::AppResult again = test::run_app("run", args);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("the impact in"), std::string::npos) << again.output;
  EXPECT_EQ(read_json(out + "/impact/summary.json").dump(), s.dump());
}

}  // namespace
}  // namespace agglo
