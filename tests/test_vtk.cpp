// VTK frames (docs/apps.md, "Looking at the results"): every array of the particles, contacts
// and platens files read back through VTK's own reader and checked against forces worked out here
// from the contact law's equations on a hand-built scene; the files inline binary, never appended;
// the collections; the observer leaving the trajectory alone; resuming; malformed collections
// refused; agglo-render.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include "agglo/base/errors.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/io/pvd.hpp"
#include "agglo/io/vtk_writer.hpp"
#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "app_runner.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

// Table 1 without friction (these tests were written when that was ContactParams{}).
ContactParams frictionless() {
  ContactParams c;
  c.friction = 0.0;
  return c;
}

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("agglo_vtk_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

vtkSmartPointer<vtkPolyData> read_vtp(const std::string& path) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u) << path;
  vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
  return data;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// --- the hand-built scene --------------------------------------------------------------------
//
//   0 (R 5 µm) at the origin, overlapping 1 (R 5 µm) by 0.1 µm along x, a liquid bridge in the
//     contact too, and a tangential spring of 10 nm along y;
//   2 (R 4 µm) above 0 along y at a gap of 0.5 µm, held by a bridge of 1e-17 m^3;
//   4 (R 4 µm) above 2, overlapping it by 50 nm, with a spring of 100 nm along x: beyond Coulomb;
//   3 (R 3 µm) 0.3 µm past 1 along x: in the pair list but touching nothing, so not a contact;
//   a wall at x = -4.9 µm pressing on 0 by 0.1 µm, another far off at x = 30 µm.
// Every particle moves and spins (arbitrary values), with zero damping and springs primed without
// advancing, so the velocities show in their arrays and nowhere else.
constexpr double kKn = 1000.0, kKt = 800.0, kMu = 0.5, kKappa = 0.45, kLambda = 0.9;
constexpr double kR[5] = {5e-6, 5e-6, 4e-6, 3e-6, 4e-6};
constexpr double kBond02 = 1e-17, kBond01 = 2e-17;
const Vec3 kX[5] = {{0, 0, 0},
                    {9.9e-6, 0, 0},
                    {0, 9.5e-6, 0},
                    {9.9e-6 + 8e-6 + 3e-7, 0, 0},
                    {0, 9.5e-6 + 8e-6 - 5e-8, 0}};

std::size_t pair_index(const Simulation& sim, int i, int j) {
  for (std::size_t q = 0; q < sim.pairs().size(); ++q)
    if (sim.pairs().first[q] == i && sim.pairs().second[q] == j) return q;
  ADD_FAILURE() << "pair " << i << "-" << j << " is not listed";
  return 0;
}

std::unique_ptr<Simulation> hand_built_scene() {
  ParticleStore p;
  for (int k = 0; k < 5; ++k) {
    p.add(10 + k, kX[k], kR[k], 2600.0);
    p.set_velocity(k, {0.1 * k, -0.2, 0.3 + k});
    p.set_angular_velocity(k, {1000.0 * k, 2000.0, -500.0});
  }
  ContactParams c;
  c.k_n = kKn;
  c.k_t = kKt;
  c.gamma_n = c.gamma_t = 0.0;
  c.damping_law = law_index<DampingLaws>("viscous");
  c.friction = kMu;
  c.kappa = kKappa;
  c.contact_angle = 0.0;
  c.laws.set(kLambdaPrefactor, kLambda);
  auto sim = std::make_unique<Simulation>(std::move(p), c, 1e-10, 6e-7);
  PlanarWall left;
  left.name = "left";
  left.point = {-4.9e-6, 0, 0};
  left.normal = {1, 0, 0};
  sim->add_wall(left);
  PlanarWall right;
  right.name = "right";
  right.point = {30e-6, 0, 0};
  right.normal = {-1, 0, 0};
  right.velocity = {-0.5, 0, 0};
  sim->add_wall(right);
  sim->set_interaction_range(3e-6);
  PairState& s = sim->pair_state();
  const std::size_t q01 = pair_index(*sim, 0, 1), q02 = pair_index(*sim, 0, 2),
                    q24 = pair_index(*sim, 2, 4);
  s.bond_volume[q01] = kBond01;
  s.bond_volume[q02] = kBond02;
  s.spring_y[q01] = 1e-8;
  s.spring_x[q24] = 1e-7;
  sim->prime_forces();
  return sim;
}

// The forces of docs/model.md#contact-forces on the scene, worked out term by term.
struct ExpectedPair {
  int i, j;
  double normal, capillary, gap, bond;
  Vec3 n, tangential;
  bool contact, sliding;
  Vec3 force() const { return normal * n + tangential; }
};

std::vector<ExpectedPair> expected_pairs() {
  // 0-1: f_e = k_n 0.1 µm, in-contact bridge -kappa sqrt(R0 R1); trial -k_t xi below mu f_e.
  const double fc01 = -kKappa * std::sqrt(kR[0] * kR[1]);
  // 0-2: eq. 2 at h = 0.5 µm with lambda of eq. 4.
  const double h02 = 9.5e-6 - kR[0] - kR[2];
  const double ratio = kR[0] / kR[2], r_h = 2 * kR[0] * kR[2] / (kR[0] + kR[2]);
  const double lambda = kLambda / std::sqrt(ratio) * std::sqrt(kBond02 / r_h);
  const double fc02 = -kKappa * std::sqrt(kR[0] * kR[2]) * std::exp(-h02 / lambda);
  // 2-4: trial 800 x 1e-7 = 8e-5 N exceeds mu f_e = 0.5 x 5e-5: f_t = 2.5e-5 N against xi.
  return {
      {0, 1, kKn * 1e-7 + fc01, fc01, -1e-7, kBond01, {1, 0, 0}, {0, -kKt * 1e-8, 0}, true, false},
      {0, 2, fc02, fc02, h02, kBond02, {0, 1, 0}, {0, 0, 0}, false, false},
      {2, 4, kKn * 5e-8, 0.0, -5e-8, 0.0, {0, 1, 0}, {-kMu * kKn * 5e-8, 0, 0}, true, true},
  };
}

// Relative to the scale of the quantity: positions differ by 1e-7 of 1e-5 m, forces carry
// round-off of the subtraction there.
void expect_close(double got, double want, double scale, const std::string& what) {
  EXPECT_NEAR(got, want, 1e-8 * scale) << what;
}

void expect_vector(vtkDataArray* a, vtkIdType k, Vec3 want, double scale, const std::string& what) {
  ASSERT_NE(a, nullptr) << what;
  ASSERT_EQ(a->GetNumberOfComponents(), 3) << what;
  expect_close(a->GetComponent(k, 0), want.x, scale, what + ".x");
  expect_close(a->GetComponent(k, 1), want.y, scale, what + ".y");
  expect_close(a->GetComponent(k, 2), want.z, scale, what + ".z");
}

double field(vtkPolyData* d, const char* name) {
  vtkDataArray* a = d->GetFieldData()->GetArray(name);
  EXPECT_NE(a, nullptr) << name;
  return a ? a->GetComponent(0, 0) : NAN;
}

TEST(VtkFrames, TheSceneIsWhatTheTestsAssume) {
  const auto sim = hand_built_scene();
  EXPECT_EQ(sim->pairs().size(), 4u) << "0-1, 0-2, 2-4 and the merely listed 1-3";
  pair_index(*sim, 1, 3);
  EXPECT_EQ(sim->pair_forces().normal(pair_index(*sim, 1, 3)), 0.0);
}

TEST(VtkFrames, ParticlesFileHoldsEveryParticleWithItsState) {
  TempDir dir("particles");
  const auto sim = hand_built_scene();
  io::write_particles_vtp(dir / "p.vtp", *sim, {0.125});
  const auto d = read_vtp(dir / "p.vtp");
  ASSERT_EQ(d->GetNumberOfPoints(), 5);
  EXPECT_EQ(d->GetNumberOfVerts(), 5);
  EXPECT_DOUBLE_EQ(field(d, "TimeValue"), sim->time());
  EXPECT_DOUBLE_EQ(field(d, "strain"), 0.125);
  EXPECT_DOUBLE_EQ(field(d, "step"), 0.0);

  vtkPointData* pd = d->GetPointData();
  for (const char* name : {"radius", "velocity", "angular_velocity", "force", "torque", "id",
                           "coordination", "wet_coordination", "free_liquid"}) {
    ASSERT_NE(pd->GetArray(name), nullptr) << name;
    EXPECT_EQ(pd->GetArray(name)->GetNumberOfTuples(), 5) << name;
  }

  // Forces and torques summed here from the pairs (on j: +f, on i: -f; torque -R (n x f_t) on
  // both) and the wall (k_n x 0.1 µm along +x on particle 0).
  Vec3 force[5], torque[5];
  for (const ExpectedPair& e : expected_pairs()) {
    force[e.j] += e.force();
    force[e.i] -= e.force();
    const Vec3 nxft = cross(e.n, e.tangential);
    torque[e.i] -= kR[e.i] * nxft;
    torque[e.j] -= kR[e.j] * nxft;
  }
  force[0] += Vec3{kKn * 1e-7, 0, 0};
  const int dry[5] = {1, 1, 1, 0, 1}, wet[5] = {2, 1, 1, 0, 0};
  const ParticleStore& p = sim->particles();
  for (int k = 0; k < 5; ++k) {
    double x[3];
    d->GetPoint(k, x);
    EXPECT_EQ(x[0], kX[k].x);
    EXPECT_EQ(x[1], kX[k].y);
    EXPECT_EQ(x[2], kX[k].z);
    EXPECT_EQ(pd->GetArray("radius")->GetComponent(k, 0), kR[k]);
    EXPECT_EQ(pd->GetArray("id")->GetComponent(k, 0), 10 + k);
    expect_vector(pd->GetArray("velocity"), k, {0.1 * k, -0.2, 0.3 + k}, 1e-8, "velocity");
    expect_vector(pd->GetArray("angular_velocity"), k, {1000.0 * k, 2000.0, -500.0}, 1e-8,
                  "angular_velocity");
    expect_vector(pd->GetArray("force"), k, force[k], 1e-4, fmt::format("force {}", k));
    expect_vector(pd->GetArray("force"), k, p.force(k), 1e-12, fmt::format("force {} (state)", k));
    expect_vector(pd->GetArray("torque"), k, torque[k], 1e-9, fmt::format("torque {}", k));
    EXPECT_EQ(pd->GetArray("coordination")->GetComponent(k, 0), dry[k]) << k;
    EXPECT_EQ(pd->GetArray("wet_coordination")->GetComponent(k, 0), wet[k]) << k;
    EXPECT_EQ(pd->GetArray("free_liquid")->GetComponent(k, 0), 0.0) << "no liquid activated";
  }
}

TEST(VtkFrames, ContactsFileHoldsOneLinePerInteractingPairWithItsForces) {
  TempDir dir("contacts");
  const auto sim = hand_built_scene();
  io::write_contacts_vtp(dir / "c.vtp", *sim);
  const auto d = read_vtp(dir / "c.vtp");
  const auto want = expected_pairs();
  ASSERT_EQ(d->GetNumberOfLines(), 3) << "1-3 is listed but exerts nothing: no line";
  ASSERT_EQ(d->GetNumberOfCells(), 3);
  vtkCellData* cd = d->GetCellData();
  for (const char* name : {"normal_force", "capillary_force", "tangential_force", "force", "normal",
                           "branch", "gap", "bond_volume", "in_contact", "sliding"}) {
    ASSERT_NE(cd->GetArray(name), nullptr) << name;
    EXPECT_EQ(cd->GetArray(name)->GetNumberOfTuples(), 3) << name;
  }
  vtkNew<vtkIdList> ends;
  std::vector<bool> seen(want.size(), false);
  for (vtkIdType c = 0; c < 3; ++c) {
    d->GetCellPoints(c, ends);
    ASSERT_EQ(ends->GetNumberOfIds(), 2);
    const int i = static_cast<int>(ends->GetId(0)), j = static_cast<int>(ends->GetId(1));
    const auto e = std::find_if(want.begin(), want.end(),
                                [&](const ExpectedPair& w) { return w.i == i && w.j == j; });
    ASSERT_NE(e, want.end()) << "unexpected line " << i << "-" << j;
    seen[e - want.begin()] = true;
    const std::string what = fmt::format("pair {}-{} ", i, j);
    // The line's ends are the particle centres.
    double a[3], b[3];
    d->GetPoint(i, a);
    d->GetPoint(j, b);
    EXPECT_EQ(a[0], kX[i].x);
    EXPECT_EQ(b[1], kX[j].y);
    expect_close(cd->GetArray("normal_force")->GetComponent(c, 0), e->normal, 1e-4,
                 what + "normal_force");
    expect_close(cd->GetArray("capillary_force")->GetComponent(c, 0), e->capillary, 1e-4,
                 what + "capillary_force");
    expect_vector(cd->GetArray("tangential_force"), c, e->tangential, 1e-4,
                  what + "tangential_force");
    expect_vector(cd->GetArray("force"), c, e->force(), 1e-4, what + "force");
    expect_vector(cd->GetArray("normal"), c, e->n, 1.0, what + "normal");
    expect_vector(cd->GetArray("branch"), c, kX[j] - kX[i], 1e-5, what + "branch");
    expect_close(cd->GetArray("gap")->GetComponent(c, 0), e->gap, 1e-5, what + "gap");
    EXPECT_EQ(cd->GetArray("bond_volume")->GetComponent(c, 0), e->bond) << what;
    EXPECT_EQ(cd->GetArray("in_contact")->GetComponent(c, 0), e->contact ? 1 : 0) << what;
    EXPECT_EQ(cd->GetArray("sliding")->GetComponent(c, 0), e->sliding ? 1 : 0) << what;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), 3);
}

TEST(VtkFrames, PlatensFileHoldsEachWallAsASquareWithItsForce) {
  TempDir dir("platens");
  const auto sim = hand_built_scene();
  const double half = 2e-5;
  io::write_platens_vtp(dir / "w.vtp", *sim, half);
  const auto d = read_vtp(dir / "w.vtp");
  ASSERT_EQ(d->GetNumberOfPolys(), 2);
  ASSERT_EQ(d->GetNumberOfPoints(), 8);
  vtkCellData* cd = d->GetCellData();
  // The particles push the left wall along -x with k_n x 0.1 µm; the right one feels nothing.
  expect_vector(cd->GetArray("force"), 0, {-kKn * 1e-7, 0, 0}, 1e-4, "left force");
  expect_vector(cd->GetArray("force"), 1, {0, 0, 0}, 1e-4, "right force");
  expect_vector(cd->GetArray("normal"), 1, {-1, 0, 0}, 1, "right normal");
  expect_vector(cd->GetArray("velocity"), 1, {-0.5, 0, 0}, 1, "right velocity");
  EXPECT_EQ(cd->GetArray("wall")->GetComponent(1, 0), 1);
  auto* names = vtkStringArray::SafeDownCast(cd->GetAbstractArray("name"));
  ASSERT_NE(names, nullptr);
  EXPECT_EQ(names->GetValue(0), "left");
  EXPECT_EQ(names->GetValue(1), "right");
  // Each square lies in its wall's plane, centred on the foot of the centroid, corners at
  // half-edge x sqrt(2).
  Vec3 centroid{};
  for (const Vec3& x : kX)
    centroid += 0.2 * x;
  vtkNew<vtkIdList> corners;
  for (vtkIdType c = 0; c < 2; ++c) {
    const PlanarWall& w = sim->walls()[c];
    const Vec3 foot = centroid - dot(centroid - w.point, w.normal) * w.normal;
    d->GetCellPoints(c, corners);
    ASSERT_EQ(corners->GetNumberOfIds(), 4);
    for (int k = 0; k < 4; ++k) {
      double x[3];
      d->GetPoint(corners->GetId(k), x);
      const Vec3 at{x[0], x[1], x[2]};
      EXPECT_NEAR(dot(at - w.point, w.normal), 0.0, 1e-18);
      EXPECT_NEAR(norm(at - foot), half * std::sqrt(2.0), 1e-18);
    }
  }
}

TEST(VtkFrames, FreeLiquidIsTheFilmWhenNoPairIsCloseEnoughForABond) {
  // Three spheres 100 µm apart and 3e-18 m^3 of liquid (h_max 1.4 µm): no bond, so the uniform rule
  // leaves the liquid on the particles, a third each.
  TempDir dir("films");
  ParticleStore p;
  for (int k = 0; k < 3; ++k)
    p.add(k, {1e-4 * k, 0, 0}, 5e-6, 2600.0);
  Simulation sim(std::move(p), frictionless(), 1e-10, 1e-6);
  LiquidParams lp;
  lp.total_volume = 3e-18;
  sim.activate_liquid(lp);
  io::write_particles_vtp(dir / "p.vtp", sim);
  const auto d = read_vtp(dir / "p.vtp");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d->GetPointData()->GetArray("free_liquid")->GetComponent(k, 0), 1e-18, 1e-30);
    EXPECT_EQ(d->GetPointData()->GetArray("wet_coordination")->GetComponent(k, 0), 0);
  }
  io::write_contacts_vtp(dir / "c.vtp", sim);
  EXPECT_EQ(read_vtp(dir / "c.vtp")->GetNumberOfCells(), 0);
}

TEST(VtkFrames, FilesAreCompressedInlineBinaryNeverAppended) {
  // ParaView 5.11 on Debian 12 refuses any AppendedData section (docs/apps.md, "Looking at the
  // results").
  TempDir dir("binary");
  const auto sim = hand_built_scene();
  io::FrameWriter frames(dir.path.string());
  frames.write(*sim);
  for (const char* f : {"particles_000000.vtp", "contacts_000000.vtp", "platens_000000.vtp"}) {
    const std::string text = slurp(dir / f);
    EXPECT_EQ(text.find("AppendedData"), std::string::npos) << f;
    EXPECT_EQ(text.find("format=\"appended\""), std::string::npos) << f;
    EXPECT_EQ(text.find("format=\"ascii\""), std::string::npos) << f;
    EXPECT_NE(text.find("format=\"binary\""), std::string::npos) << f;
    EXPECT_NE(text.find("compressor=\"vtkLZ4DataCompressor\""), std::string::npos) << f;
  }
  // No temporary file stays behind.
  for (const auto& e : fs::directory_iterator(dir.path))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(VtkFrames, CollectionsListEveryFrameWithItsTime) {
  TempDir dir("collections");
  const auto sim = hand_built_scene();
  io::FrameWriter frames(dir.path.string());
  std::vector<double> times;
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(frames.write(*sim), static_cast<std::size_t>(k));
    times.push_back(sim->time());
    sim->run(3);
  }
  for (const char* series : {"particles", "contacts", "platens"}) {
    const auto entries = io::read_pvd(dir / (std::string(series) + ".pvd"));
    ASSERT_EQ(entries.size(), 4u) << series;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(entries[k].time, times[k]) << "full precision";
      EXPECT_EQ(entries[k].file, io::FrameWriter::frame_name(series, k));
      EXPECT_EQ(field(read_vtp(dir / entries[k].file), "TimeValue"), times[k]);
      if (k > 0) {
        EXPECT_GT(entries[k].time, entries[k - 1].time);
      }
    }
  }
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

std::unique_ptr<Simulation> wet_cluster() {
  ParticleStore p = test::jittered_cluster(4, 3e-6, 5e-6, 0.02, 0.05, 3);
  ContactParams c;
  c.friction = 0.4;
  auto sim = std::make_unique<Simulation>(std::move(p), c, 1e-10, 6e-7);
  test::enclose_in_walls(*sim, 0.3);
  LiquidParams lp;
  lp.mode = LiquidMode::local;
  lp.total_volume = liquid_volume(sim->particles(), 0.02);
  sim->activate_liquid(lp);
  return sim;
}

TEST(VtkFrames, WritingFramesLeavesTheTrajectoryBitwiseAlone) {
  TempDir dir("trajectory");
  const auto plain = wet_cluster();
  const auto observed = wet_cluster();
  io::FrameWriter frames(dir.path.string());
  for (int chunk = 0; chunk < 20; ++chunk) {
    plain->run(25);
    observed->run(25);
    frames.write(*observed, {0.01 * chunk});
  }
  EXPECT_EQ(frames.frames(), 20u);
  const ParticleStore &a = plain->particles(), &b = observed->particles();
  for (auto field : {&ParticleStore::x, &ParticleStore::y, &ParticleStore::z, &ParticleStore::vx,
                     &ParticleStore::vy, &ParticleStore::vz, &ParticleStore::wx, &ParticleStore::wy,
                     &ParticleStore::wz, &ParticleStore::fx, &ParticleStore::fy, &ParticleStore::fz,
                     &ParticleStore::tx, &ParticleStore::ty, &ParticleStore::tz})
    EXPECT_TRUE(same_bits(a.*field, b.*field));
  EXPECT_TRUE(same_bits(plain->pair_state().bond_volume, observed->pair_state().bond_volume));
  EXPECT_TRUE(same_bits(plain->pair_state().spring_x, observed->pair_state().spring_x));
  EXPECT_TRUE(same_bits(plain->liquid()->free_liquid(), observed->liquid()->free_liquid()));
  for (std::size_t w = 0; w < plain->walls().size(); ++w)
    EXPECT_EQ(std::memcmp(&plain->walls()[w].force, &observed->walls()[w].force, sizeof(Vec3)), 0);
}

TEST(VtkFrames, AResumedRunKeepsItsEarlierFramesAndListsNoneTwice) {
  TempDir dir("resume");
  const std::string d = dir.path.string();
  std::vector<double> times;
  {
    const auto sim = hand_built_scene();
    io::FrameWriter frames(d);
    for (int k = 0; k < 5; ++k) {
      frames.write(*sim);
      times.push_back(sim->time());
      sim->run(2);
    }
  }
  // The run is interrupted after frame 4 and resumes from a checkpoint at frame 2's time: frames
  // 3 and 4 are dropped, frame 2 written again replaces itself, then the run goes on.
  const auto sim = hand_built_scene();
  sim->run(4);
  io::FrameWriterOptions resume;
  resume.resume = true;
  resume.resume_time = sim->time();
  io::FrameWriter frames(d, resume);
  EXPECT_EQ(frames.frames(), 3u);
  EXPECT_EQ(frames.write(*sim), 2u) << "the checkpoint's own frame replaces itself";
  sim->run(2);
  EXPECT_EQ(frames.write(*sim), 3u);
  for (const char* series : {"particles", "contacts", "platens"}) {
    const auto entries = io::read_pvd(d + "/" + series + ".pvd");
    ASSERT_EQ(entries.size(), 4u) << series;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(entries[k].time, times[k]) << series << " " << k;
      EXPECT_EQ(entries[k].file, io::FrameWriter::frame_name(series, k));
      EXPECT_TRUE(fs::exists(d + "/" + entries[k].file));
    }
  }

  // Interrupted between two collection updates: particles.pvd lists one frame more. Resuming
  // keeps the frames all three list.
  auto longer = io::read_pvd(d + "/particles.pvd");
  longer.push_back({1.0, "particles_000003.vtp"});
  io::write_pvd(d + "/particles.pvd", longer);
  io::FrameWriterOptions resume_all;
  resume_all.resume = true;
  EXPECT_EQ(io::FrameWriter(d, resume_all).frames(), 4u);

  // A fresh (not resumed) writer starts its collections anew.
  io::FrameWriter fresh(d);
  EXPECT_EQ(fresh.frames(), 0u);
  fresh.write(*sim);
  EXPECT_EQ(io::read_pvd(d + "/particles.pvd").size(), 1u);

  // Resuming in an empty folder: nothing to keep.
  TempDir empty("resume_empty");
  EXPECT_EQ(io::FrameWriter(empty.path.string(), resume_all).frames(), 0u);
}

TEST(VtkFrames, ResumingRefusesACollectionThatListsAMissingFrame) {
  TempDir dir("missing");
  const auto sim = hand_built_scene();
  io::FrameWriter(dir.path.string()).write(*sim);
  fs::remove(dir / "contacts_000000.vtp");
  io::FrameWriterOptions resume;
  resume.resume = true;
  try {
    io::FrameWriter frames(dir.path.string(), resume);
    FAIL() << "a missing frame file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contacts_000000.vtp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST(Pvd, ReadsWhatParaViewAndVtkWrite) {
  TempDir dir("pvd_read");
  write_text(dir / "a.pvd",
             "<?xml version=\"1.0\"?>\n"
             "<!-- written by hand -->\n"
             "<VTKFile type='Collection' version=\"0.1\" byte_order=\"LittleEndian\">\n"
             "  <Collection>\n"
             "    <DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"f_0.vtp\"/>\n"
             "    <DataSet part='0' file='a&amp;b.vtp' timestep=' 2.5e-6 '></DataSet>\n"
             "    <!-- <DataSet timestep=\"9\" file=\"commented.vtp\"/> -->\n"
             "  </Collection>\n"
             "</VTKFile>\n");
  const auto entries = io::read_pvd(dir / "a.pvd");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[1].file, "a&b.vtp");
  EXPECT_EQ(entries[1].time, 2.5e-6);
  // A round trip keeps every bit of the times and escapes what must be.
  const std::vector<io::PvdEntry> odd = {{0.1, "x\"<y>.vtp"}, {1.0 / 3.0, "z.vtp"}};
  io::write_pvd(dir / "b.pvd", odd);
  const auto back = io::read_pvd(dir / "b.pvd");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].file, odd[0].file);
  EXPECT_EQ(back[1].time, odd[1].time);
}

TEST(Pvd, MalformedCollectionsAreRefusedNamingTheFileAndLine) {
  TempDir dir("pvd_bad");
  const std::string head = "<VTKFile type=\"Collection\">\n<Collection>\n";
  const std::string tail = "</Collection>\n</VTKFile>\n";
  const struct {
    std::string text, says;
    int line;
  } cases[] = {
      {"", "no <VTKFile>", 1},
      {"this is not xml\n", "unexpected text", 1},
      {"<VTKFile type=\"PolyData\">\n</VTKFile>\n", "expected type=\"Collection\"", 1},
      {"<Grid/>\n", "expected <VTKFile>", 1},
      {"<VTKFile type=\"Collection\">\n</VTKFile>\n", "no <Collection>", 3},
      {head + "<DataSet file=\"a.vtp\"/>\n" + tail, "without a timestep", 3},
      {head + "<DataSet timestep=\"1\"/>\n" + tail, "without a file", 3},
      {head + "<DataSet timestep=\"abc\" file=\"a.vtp\"/>\n" + tail, "not a finite number", 3},
      {head + "<DataSet timestep=\"nan\" file=\"a.vtp\"/>\n" + tail, "not a finite number", 3},
      {head + "<DataSet timestep=\"1e999\" file=\"a.vtp\"/>\n" + tail, "not a finite number", 3},
      {head + "<DataSet timestep=\"1\" file=\"a.vtp\"\n", "end of file inside the tag", 4},
      {head + "<DataSet timestep=\"1\" file=\"a.vtp\"/>\n", "end of file inside <Collection>", 4},
      {head + "</VTKFile>\n", "where </Collection>", 3},
      {head + "<DataSet timestep=1 file=\"a.vtp\"/>\n" + tail, "not in quotes", 3},
      {head + "<DataSet timestep=\"1\" timestep=\"2\" file=\"a\"/>\n" + tail, "given twice", 3},
      {head + "<DataSet timestep=\"1\" file=\"a&nbsp;b\"/>\n" + tail, "unknown entity", 3},
      {head + "<Block/>\n" + tail, "expected <DataSet>", 3},
      {head + "<!-- unterminated\n" + tail, "unterminated comment", 3},
      {head + tail + "<VTKFile type=\"Collection\"/>\n", "second top-level", 5},
  };
  int n = 0;
  for (const auto& c : cases) {
    const std::string path = dir / fmt::format("bad{}.pvd", n++);
    write_text(path, c.text);
    try {
      io::read_pvd(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(fmt::format("{}:{}:", path, c.line)), std::string::npos)
          << what << "\n  for: " << c.text;
      EXPECT_NE(what.find(c.says), std::string::npos) << what << "\n  for: " << c.text;
    }
  }
  EXPECT_THROW(io::read_pvd(dir / "absent.pvd"), InputError);
  // Agglo's own collections have increasing times; one that goes back cannot be resumed.
  write_text(dir / "back.pvd", head + "<DataSet timestep=\"2\" file=\"a.vtp\"/>\n" +
                                   "<DataSet timestep=\"1\" file=\"b.vtp\"/>\n" + tail);
  EXPECT_THROW(io::PvdCollection::reopen(dir / "back.pvd", INFINITY), InputError);
}

// --- agglo-render ---------------------------------------------------------------------------

bool can_render() {
  const char* display = std::getenv("DISPLAY");
  return (display && *display) || std::system("command -v xvfb-run > /dev/null 2>&1") == 0;
}

// Two spheres in contact (compressive, 2 µN) and one held at a distance by a bridge (tensile).
std::unique_ptr<Simulation> two_colour_scene() {
  ParticleStore p;
  p.add(0, {0, 0, 0}, 5e-6, 2600.0);
  p.add(1, {9.998e-6, 0, 0}, 5e-6, 2600.0);
  p.add(2, {0, 1.03e-5, 0}, 5e-6, 2600.0);
  ContactParams c;
  c.friction = 0.0;  // frictionless, as before the defaults came from Config
  c.gamma_n = c.gamma_t = 0;
  auto sim = std::make_unique<Simulation>(std::move(p), c, 1e-10, 1e-6);
  sim->set_interaction_range(2e-6);
  sim->pair_state().bond_volume[pair_index(*sim, 0, 2)] = 2e-17;
  sim->prime_forces();
  return sim;
}

vtkSmartPointer<vtkImageData> read_png(const std::string& path) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput();
}

TEST(Render, DrawsAPictureOfTheRequestedSizeWithBothForceColours) {
  if (!can_render()) GTEST_SKIP() << "no DISPLAY and no xvfb-run: agglo-render cannot draw here";
  TempDir dir("render");
  const auto sim = two_colour_scene();
  io::FrameWriter(dir / "vtk").write(*sim);
  const std::string png = dir / "frame.png";
  const auto r = test::run_app("render", dir / "vtk" + " --out " + png + " --size 320x240");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(png)) << r.output;

  const vtkSmartPointer<vtkImageData> image = read_png(png);
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 320);
  EXPECT_EQ(dims[1], 240);
  const int channels = image->GetNumberOfScalarComponents();
  ASSERT_GE(channels, 3);
  const auto* px = static_cast<const unsigned char*>(image->GetScalarPointer());
  std::size_t drawn = 0, red = 0, blue = 0;
  double sum = 0, sum2 = 0;
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < dims[0]; ++x) {
      const unsigned char* c = px + (static_cast<std::size_t>(y) * dims[0] + x) * channels;
      const int r8 = c[0], g8 = c[1], b8 = c[2];
      const double grey = (r8 + g8 + b8) / 3.0;
      sum += grey;
      sum2 += grey * grey;
      if (r8 < 250 || g8 < 250 || b8 < 250) ++drawn;
      // The colour bar (right 18 %) holds both colours whatever the frame: count left of it.
      if (x < 0.8 * dims[0]) {
        if (r8 > b8 + 30 && r8 > g8 + 30) ++red;
        if (b8 > r8 + 30) ++blue;
      }
    }
  const double n = static_cast<double>(dims[0]) * dims[1];
  const double variance = sum2 / n - (sum / n) * (sum / n);
  EXPECT_GT(drawn, n * 0.02) << "the picture is nearly blank";
  EXPECT_GT(variance, 100.0) << "the picture is nearly uniform";
  EXPECT_GT(red, 20u) << "no compressive (red) contact drawn";
  EXPECT_GT(blue, 20u) << "no tensile (blue) contact drawn";
}

// Calls f(x, y, rgb) for each pixel of `png` left of the colour bar (the right 18 %).
template <class F>
void for_each_pixel(const std::string& png, F f) {
  const vtkSmartPointer<vtkImageData> image = read_png(png);
  int dims[3];
  image->GetDimensions(dims);
  const int channels = image->GetNumberOfScalarComponents();
  const auto* px = static_cast<const unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < 0.8 * dims[0]; ++x)
      f(x, y, px + (static_cast<std::size_t>(y) * dims[0] + x) * channels);
}

// Pixels of `png` whose colour is within `tolerance` (of 255) of `rgb` in every channel.
std::size_t pixels_near(const std::string& png, const double rgb[3], int tolerance) {
  std::size_t n = 0;
  for_each_pixel(png, [&](int, int, const unsigned char* c) {
    bool near = true;
    for (int a = 0; a < 3; ++a)
      near = near && std::abs(c[a] - 255.0 * rgb[a]) <= tolerance;
    n += near;
  });
  return n;
}

// An impact's frame: two fragments apart (ids 0 and 1) above the target wall.
TEST(Render, ColoursByFragmentAndDrawsTheImpactsTargetWall) {
  if (!can_render()) GTEST_SKIP() << "no DISPLAY and no xvfb-run: agglo-render cannot draw here";
  TempDir dir("render_fragment");
  ParticleStore p;
  p.add(0, {0, 0, 1e-5}, 5e-6, 2600.0);
  p.add(1, {1e-5, 0, 1e-5}, 5e-6, 2600.0);
  p.add(2, {4e-5, 0, 1e-5}, 5e-6, 2600.0);
  Simulation sim(std::move(p), ContactParams{}, 1e-10, 1e-6);
  PlanarWall wall;
  wall.name = "target";
  wall.point = {0, 0, 0};
  wall.normal = {0, 0, 1};
  sim.add_wall(wall);
  sim.prime_forces();
  const std::vector<int> fragment = {0, 0, 1};
  io::FrameWriterOptions options;
  options.walls = "target";
  io::FrameInfo info;
  info.fragment = &fragment;
  io::FrameWriter(dir / "vtk", options).write(sim, info);
  ASSERT_TRUE(fs::exists(dir / "vtk/target.pvd"));

  // The two colours agglo-render gives ids 0 and 1 (hue 0.6, then 0.6 + 0.618 = 0.218; HSV at
  // saturation 0.75, value 0.9), opaque, lit by a headlight: found near their flat colour on the
  // spheres' faces that look at the camera.
  const double id0[3] = {0.225, 0.495, 0.9}, id1[3] = {0.692, 0.9, 0.225};
  const std::string by_fragment = dir / "fragment.png", grey = dir / "grey.png";
  auto r = test::run_app(
      "render", dir / "vtk" + " --colour fragment --out " + by_fragment + " --size 400x300");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(pixels_near(by_fragment, id0, 40), 50u) << "no particle in fragment 0's colour";
  EXPECT_GT(pixels_near(by_fragment, id1, 40), 50u) << "no particle in fragment 1's colour";
  r = test::run_app("render", dir / "vtk" + " --out " + grey + " --size 400x300");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(pixels_near(grey, id1, 40), 5u) << "grey particles coloured anyway";
  // The wall, a faint translucent square as the platens are (grey 0.55-0.62 at opacity 0.12 over
  // white), is the picture's only light neutral grey once the spheres are coloured: many pixels
  // of it, and --no-platens leaves them out.
  const auto light_grey = [](const std::string& png) {
    std::size_t n = 0;
    for_each_pixel(png, [&](int, int, const unsigned char* c) {
      const bool neutral = std::abs(c[0] - c[1]) <= 4 && std::abs(c[1] - c[2]) <= 4;
      n += neutral && c[0] >= 200 && c[0] <= 250;
    });
    return n;
  };
  const std::size_t with_wall = light_grey(by_fragment);
  EXPECT_GT(with_wall, 5000u) << "no target wall drawn";
  const std::string bare = dir / "bare.png";
  r = test::run_app(
      "render", dir / "vtk" + " --colour fragment --no-platens --out " + bare + " --size 400x300");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(light_grey(bare), with_wall / 10) << "--no-platens left the wall in";
  // A compression's frames have no fragment array: refused by name.
  const auto sim2 = two_colour_scene();
  io::FrameWriter(dir / "plain").write(*sim2);
  r = test::run_app("render", dir / "plain" + " --colour fragment --out " + dir / "x.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'fragment'"), std::string::npos) << r.output;
}

TEST(Render, BadInputIsRefusedWithExitCodeTwoBeforeAnyDrawing) {
  TempDir dir("render_bad");
  auto r = test::run_app("render", dir / "nothing_here --out " + dir / "x.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nothing_here"), std::string::npos) << r.output;
  write_text(dir / "particles.pvd", "<VTKFile type=\"Collection\"><Collection>\n<DataSet/>");
  r = test::run_app("render", dir.path.string() + " --out " + dir / "x.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("particles.pvd:2:"), std::string::npos) << r.output;
  write_text(dir / "particles_000000.vtp", "<VTKFile type=\"PolyData\"> broken");
  r = test::run_app("render", dir / "particles_000000.vtp" + " --out " + dir / "x.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("particles_000000.vtp"), std::string::npos) << r.output;
  r = test::run_app("render", dir.path.string() + " --out " + dir / "x.png --size 10x10");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

}  // namespace
}  // namespace agglo
