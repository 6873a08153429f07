#include "agglo/io/vtk_writer.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include "agglo/base/errors.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/box.hpp"
#include "agglo/io/atomic_file.hpp"

namespace agglo::io {

namespace {

vtkNew<vtkDoubleArray> double_array(const char* name, int components, std::size_t tuples) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
  return a;
}

template <class Array>
vtkNew<Array> scalar_array(const char* name, std::size_t tuples) {
  vtkNew<Array> a;
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
  return a;
}

void set_vector(vtkDoubleArray* a, std::size_t k, Vec3 v) {
  a->SetTuple3(static_cast<vtkIdType>(k), v.x, v.y, v.z);
}

// TimeValue is the name ParaView looks for when a single .vtp is opened without its collection.
void add_field_data(vtkPolyData* data, const Simulation& sim, const FrameInfo& info) {
  auto time = double_array("TimeValue", 1, 1);
  time->SetValue(0, sim.time());
  data->GetFieldData()->AddArray(time);
  auto step = scalar_array<vtkTypeInt64Array>("step", 1);
  step->SetValue(0, static_cast<vtkTypeInt64>(sim.steps_done()));
  data->GetFieldData()->AddArray(step);
  if (info.strain) {
    auto strain = double_array("strain", 1, 1);
    strain->SetValue(0, *info.strain);
    data->GetFieldData()->AddArray(strain);
  }
}

vtkNew<vtkPoints> particle_centres(const ParticleStore& p) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), p.x[i], p.y[i], p.z[i]);
  return points;
}

// Inline binary, never appended (docs/apps.md, "Looking at the results"). VTK writes the document
// into memory and the file is written from there by write_file_atomically (a temporary name,
// renamed once whole): VTK 9.1's own file path crashes when the disk fills in the middle of a piece
// (it frees position arrays it never allocated, in
// vtkXMLUnstructuredDataWriter::DeletePositionArrays: a SIGSEGV about one full-disk run in forty),
// while a full disk on our side is a RunError naming the file.
void write_polydata(const std::string& path, vtkPolyData* data) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->WriteToOutputStringOn();
  writer->SetInputData(data);
  writer->SetDataModeToBinary();
  // LZ4: a frame in a quarter of zlib's time for files 12 % larger (a frame must cost less than
  // 200 steps, bench/RESULTS.md); ParaView 5.11 from Debian 12 opens both.
  writer->SetCompressorTypeToLZ4();
  writer->SetHeaderTypeToUInt64();
  const int ok = writer->Write();
  const unsigned long code = writer->GetErrorCode();
  if (ok != 1 || code != vtkErrorCode::NoError)
    throw RunError(
        fmt::format("writing {} failed: {}", path, vtkErrorCode::GetStringFromErrorCode(code)));
  const std::string document = writer->GetOutputString();
  write_file_atomically(path, [&](std::ostream& s) { s.write(document.data(), document.size()); });
}

// The pair arrays must describe the current list; they do after every step and every priming.
void check_pair_arrays(const Simulation& sim) {
  const std::size_t n = sim.pairs().size();
  if (sim.pair_forces().gap.size() != n || sim.pair_state().size() != n)
    throw RunError(fmt::format(
        "VTK frame: the pair forces ({}) or pair state ({}) do not match the pair list ({}); "
        "write frames between steps only",
        sim.pair_forces().gap.size(), sim.pair_state().size(), n));
}

}  // namespace

double default_platen_half_size(const ParticleStore& p) {
  if (p.empty()) return 0.0;
  const Vec3 size = bounding_box(p).size();
  return 0.6 * std::max({size.x, size.y, size.z});
}

void write_particles_vtp(const std::string& path, const Simulation& sim, const FrameInfo& info) {
  check_pair_arrays(sim);
  const ParticleStore& p = sim.particles();
  const std::size_t n = p.size();
  vtkNew<vtkPolyData> data;
  data->SetPoints(particle_centres(p));
  vtkNew<vtkCellArray> vertices;
  vertices->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const vtkIdType id = static_cast<vtkIdType>(i);
    vertices->InsertNextCell(1, &id);
  }
  data->SetVerts(vertices);

  // Coordination from the pair arrays, in pair order (both ends of each pair count it).
  std::vector<int> dry(n, 0), wet(n, 0);
  const PairList& pairs = sim.pairs();
  const AlignedVector<double>& gap = sim.pair_forces().gap;
  const AlignedVector<double>& bond = sim.pair_state().bond_volume;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs.first[q], j = pairs.second[q];
    if (gap[q] < 0.0) ++dry[i], ++dry[j];
    if (bond[q] > 0.0) ++wet[i], ++wet[j];
  }
  const LiquidBonds* liquid = sim.liquid();

  auto radius = double_array("radius", 1, n);
  auto velocity = double_array("velocity", 3, n);
  auto spin = double_array("angular_velocity", 3, n);
  auto force = double_array("force", 3, n);
  auto torque = double_array("torque", 3, n);
  auto id = scalar_array<vtkTypeInt64Array>("id", n);
  auto coordination = scalar_array<vtkIntArray>("coordination", n);
  auto wet_coordination = scalar_array<vtkIntArray>("wet_coordination", n);
  auto free_liquid = double_array("free_liquid", 1, n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<vtkIdType>(i);
    radius->SetValue(k, p.radius[i]);
    set_vector(velocity, i, p.velocity(i));
    set_vector(spin, i, p.angular_velocity(i));
    set_vector(force, i, p.force(i));
    set_vector(torque, i, p.torque(i));
    id->SetValue(k, static_cast<vtkTypeInt64>(p.id[i]));
    coordination->SetValue(k, dry[i]);
    wet_coordination->SetValue(k, wet[i]);
    free_liquid->SetValue(
        k, liquid && i < liquid->free_liquid().size() ? liquid->free_liquid()[i] : 0.0);
  }
  vtkPointData* pd = data->GetPointData();
  for (vtkDataArray* a :
       {static_cast<vtkDataArray*>(radius), static_cast<vtkDataArray*>(velocity),
        static_cast<vtkDataArray*>(spin), static_cast<vtkDataArray*>(force),
        static_cast<vtkDataArray*>(torque), static_cast<vtkDataArray*>(id),
        static_cast<vtkDataArray*>(coordination), static_cast<vtkDataArray*>(wet_coordination),
        static_cast<vtkDataArray*>(free_liquid)})
    pd->AddArray(a);
  if (info.fragment) {
    if (info.fragment->size() != n)
      throw std::logic_error("write_particles_vtp: one fragment id per particle expected");
    auto fragment = scalar_array<vtkIntArray>("fragment", n);
    for (std::size_t i = 0; i < n; ++i)
      fragment->SetValue(static_cast<vtkIdType>(i), (*info.fragment)[i]);
    pd->AddArray(fragment);
  }
  pd->SetActiveScalars("radius");
  add_field_data(data, sim, info);
  write_polydata(path, data);
}

void write_contacts_vtp(const std::string& path, const Simulation& sim, const FrameInfo& info) {
  check_pair_arrays(sim);
  const ParticleStore& p = sim.particles();
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  const AlignedVector<double>& bond = sim.pair_state().bond_volume;

  std::vector<std::size_t> listed;
  for (std::size_t q = 0; q < pairs.size(); ++q)
    if (is_interacting(f, q)) listed.push_back(q);
  const std::size_t m = listed.size();

  vtkNew<vtkPolyData> data;
  data->SetPoints(particle_centres(p));
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(m), static_cast<vtkIdType>(2 * m));
  auto normal_force = double_array("normal_force", 1, m);
  auto capillary = double_array("capillary_force", 1, m);
  auto tangential = double_array("tangential_force", 3, m);
  auto force = double_array("force", 3, m);
  auto normal = double_array("normal", 3, m);
  auto branch = double_array("branch", 3, m);
  auto gap = double_array("gap", 1, m);
  auto bond_volume = double_array("bond_volume", 1, m);
  auto in_contact = scalar_array<vtkUnsignedCharArray>("in_contact", m);
  auto sliding = scalar_array<vtkUnsignedCharArray>("sliding", m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t q = listed[k];
    const int i = pairs.first[q], j = pairs.second[q];
    const vtkIdType ends[2] = {i, j};
    lines->InsertNextCell(2, ends);
    const Vec3 n{f.nx[q], f.ny[q], f.nz[q]};
    const Vec3 total = f.force(q);
    const auto c = static_cast<vtkIdType>(k);
    normal_force->SetValue(c, f.normal(q));
    capillary->SetValue(c, f.capillary(q));
    // The kernel keeps f = f_n n + f_t whole; f_t is what remains after the normal part.
    set_vector(tangential, k, total - f.normal(q) * n);
    set_vector(force, k, total);
    set_vector(normal, k, n);
    set_vector(branch, k, p.position(j) - p.position(i));
    gap->SetValue(c, f.gap[q]);
    bond_volume->SetValue(c, bond[q]);
    in_contact->SetValue(c, f.gap[q] < 0.0 ? 1 : 0);
    sliding->SetValue(c, f.sliding[q]);
  }
  data->SetLines(lines);
  vtkCellData* cd = data->GetCellData();
  for (vtkDataArray* a :
       {static_cast<vtkDataArray*>(normal_force), static_cast<vtkDataArray*>(capillary),
        static_cast<vtkDataArray*>(tangential), static_cast<vtkDataArray*>(force),
        static_cast<vtkDataArray*>(normal), static_cast<vtkDataArray*>(branch),
        static_cast<vtkDataArray*>(gap), static_cast<vtkDataArray*>(bond_volume),
        static_cast<vtkDataArray*>(in_contact), static_cast<vtkDataArray*>(sliding)})
    cd->AddArray(a);
  cd->SetActiveScalars("normal_force");
  add_field_data(data, sim, info);
  write_polydata(path, data);
}

void write_platens_vtp(const std::string& path, const Simulation& sim, double half_size,
                       const FrameInfo& info) {
  const ParticleStore& p = sim.particles();
  const auto& walls = sim.walls();
  const std::size_t m = walls.size();
  Vec3 centroid{};
  for (std::size_t i = 0; i < p.size(); ++i)
    centroid += p.position(i);
  if (!p.empty()) centroid = (1.0 / static_cast<double>(p.size())) * centroid;

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> quads;
  auto force = double_array("force", 3, m);
  auto normal = double_array("normal", 3, m);
  auto velocity = double_array("velocity", 3, m);
  auto index = scalar_array<vtkIntArray>("wall", m);
  vtkNew<vtkStringArray> name;
  name->SetName("name");
  name->SetNumberOfValues(static_cast<vtkIdType>(m));
  for (std::size_t w = 0; w < m; ++w) {
    const PlanarWall& wall = walls[w];
    const Vec3 n = (1.0 / norm(wall.normal)) * wall.normal;
    // Two in-plane axes: cross n with the coordinate axis it is least aligned with.
    const Vec3 axis = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z)
                          ? Vec3{1, 0, 0}
                      : std::abs(n.y) <= std::abs(n.z) ? Vec3{0, 1, 0}
                                                       : Vec3{0, 0, 1};
    Vec3 u = cross(n, axis);
    u = (1.0 / norm(u)) * u;
    const Vec3 v = cross(n, u);
    const Vec3 centre = centroid - dot(centroid - wall.point, n) * n;
    vtkIdType corners[4];
    const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    for (int c = 0; c < 4; ++c) {
      const Vec3 at = centre + half_size * (su[c] * u + sv[c] * v);
      corners[c] = points->InsertNextPoint(at.x, at.y, at.z);
    }
    quads->InsertNextCell(4, corners);
    set_vector(force, w, wall.force);
    set_vector(normal, w, wall.normal);
    set_vector(velocity, w, wall.velocity);
    index->SetValue(static_cast<vtkIdType>(w), static_cast<int>(w));
    name->SetValue(static_cast<vtkIdType>(w), wall.name);
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(quads);
  vtkCellData* cd = data->GetCellData();
  cd->AddArray(force);
  cd->AddArray(normal);
  cd->AddArray(velocity);
  cd->AddArray(index);
  cd->AddArray(name);
  add_field_data(data, sim, info);
  write_polydata(path, data);
}

std::string FrameWriter::frame_name(const std::string& series, std::size_t index) {
  return fmt::format("{}_{:06d}.vtp", series, index);
}

FrameWriter::FrameWriter(std::string dir, FrameWriterOptions options)
    : dir_(std::move(dir)),
      options_(options),
      half_size_(options.platen_half_size),
      particles_(dir_ + "/particles.pvd"),
      contacts_(dir_ + "/contacts.pvd"),
      platens_(dir_ + "/" + options.walls + ".pvd") {
  if (!(half_size_ >= 0.0) || !std::isfinite(half_size_))
    throw InputError(fmt::format("VTK frames: platen half size {} must be >= 0", half_size_));
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw RunError(fmt::format("cannot create {}: {}", dir_, ec.message()));
  if (!options_.resume) return;

  PvdCollection* all[3] = {&particles_, &contacts_, &platens_};
  for (PvdCollection* c : all)
    *c = PvdCollection::reopen(c->path(), options_.resume_time);
  // Each frame updates the three collections one after the other: an interruption between two
  // updates leaves one a frame longer. Keep the frames all three list, at the same times.
  std::size_t common = particles_.entries().size();
  for (PvdCollection* c : all)
    common = std::min(common, c->entries().size());
  for (std::size_t k = 0; k < common; ++k)
    for (PvdCollection* c : all)
      if (c->entries()[k].time != particles_.entries()[k].time) common = std::min(common, k);
  for (PvdCollection* c : all) {
    c->truncate(common);
    for (const PvdEntry& e : c->entries())
      if (!std::filesystem::exists(std::filesystem::path(dir_) / e.file))
        throw InputError(fmt::format("{}: lists {}, which is missing: cannot resume the frames",
                                     c->path(), e.file));
  }
}

std::size_t FrameWriter::write(const Simulation& sim, const FrameInfo& info) {
  const double time = sim.time();
  const std::size_t index = particles_.kept_before(time);
  if (half_size_ == 0.0) half_size_ = default_platen_half_size(sim.particles());
  const std::string particles = frame_name("particles", index);
  const std::string contacts = frame_name("contacts", index);
  const std::string platens = frame_name(options_.walls, index);
  write_particles_vtp(dir_ + "/" + particles, sim, info);
  write_contacts_vtp(dir_ + "/" + contacts, sim, info);
  write_platens_vtp(dir_ + "/" + platens, sim, half_size_, info);
  // The collections last: they never list a frame whose files are not all in place.
  particles_.add(time, particles);
  contacts_.add(time, contacts);
  platens_.add(time, platens);
  return index;
}

}  // namespace agglo::io
