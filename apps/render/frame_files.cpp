#include "frame_files.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <regex>
#include <vector>

#include <fmt/format.h>

#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include "agglo/base/errors.hpp"
#include "agglo/io/pvd.hpp"

namespace agglo::render {

namespace fs = std::filesystem;

namespace {

// The impact's wall is a series of its own (target_*.vtp), drawn as the platens are.
constexpr int kSeriesCount = 4;
const char* const kSeries[kSeriesCount] = {"particles", "contacts", "platens", "target"};

// Collects what VTK reports, so that a damaged file gives one message naming it instead of VTK's
// console output.
class ErrorCollector : public vtkCommand {
 public:
  static ErrorCollector* New() { return new ErrorCollector; }
  void Execute(vtkObject*, unsigned long, void* data) override {
    if (data && message.empty()) message = static_cast<const char*>(data);
  }
  std::string message;
};

// The frame files before they are read: one path a series (empty when absent), and the first
// platens file of the run, for the strain.
struct Paths {
  std::string series[kSeriesCount];
  std::string first_platens;
  std::optional<double> time;
};

// "particles_000042.vtp" -> ("particles", "000042").
std::optional<std::pair<std::string, std::string>> split_frame_name(const fs::path& file) {
  static const std::regex pattern("^(particles|contacts|platens|target)_([0-9]+)\\.vtp$");
  std::smatch m;
  const std::string name = file.filename().string();
  if (!std::regex_match(name, m, pattern)) return std::nullopt;
  return std::make_pair(m[1].str(), m[2].str());
}

std::string existing(const fs::path& p) {
  return fs::is_regular_file(p) ? p.string() : std::string();
}

// The siblings of a frame file: the same frame number in the other series.
void fill_siblings(const fs::path& dir, const std::string& number, Paths& paths) {
  for (int s = 0; s < kSeriesCount; ++s)
    if (paths.series[s].empty())
      paths.series[s] = existing(dir / fmt::format("{}_{}.vtp", kSeries[s], number));
}

// The lowest-numbered platens_*.vtp of a folder (the run's first frame).
std::string first_platens_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto split = split_frame_name(e.path());
    if (split && split->first == "platens") names.push_back(e.path().string());
  }
  if (names.empty()) return {};
  return *std::min_element(names.begin(), names.end());
}

Paths from_collection(const fs::path& primary, std::optional<std::size_t> frame) {
  const fs::path dir = primary.parent_path().empty() ? fs::path(".") : primary.parent_path();
  const std::vector<io::PvdEntry> entries = io::read_pvd(primary.string());
  if (entries.empty()) throw InputError(fmt::format("{}: lists no frames", primary.string()));
  const std::size_t k = frame.value_or(entries.size() - 1);
  if (k >= entries.size())
    throw InputError(fmt::format("--frame {}: {} lists {} frames (0 to {})", k, primary.string(),
                                 entries.size(), entries.size() - 1));
  Paths paths;
  paths.time = entries[k].time;
  const fs::path chosen = dir / entries[k].file;
  if (!fs::is_regular_file(chosen))
    throw InputError(
        fmt::format("{}: lists {}, which is missing", primary.string(), chosen.string()));
  if (primary.stem() == "platens") paths.first_platens = existing(dir / entries.front().file);
  // The other series: their own collection's entry at the same time, else the sibling file.
  for (int s = 0; s < kSeriesCount; ++s) {
    const fs::path pvd = dir / fmt::format("{}.pvd", kSeries[s]);
    if (!fs::is_regular_file(pvd) || fs::equivalent(pvd, primary)) continue;
    const std::vector<io::PvdEntry> list = io::read_pvd(pvd.string());
    for (const io::PvdEntry& e : list)
      if (e.time == entries[k].time) paths.series[s] = existing(dir / e.file);
    if (s == 2 && !list.empty()) paths.first_platens = existing(dir / list.front().file);
  }
  const auto split = split_frame_name(chosen);
  for (int s = 0; s < kSeriesCount; ++s)
    if (split && split->first == kSeries[s]) paths.series[s] = chosen.string();
  if (split) fill_siblings(dir, split->second, paths);
  if (!split) {
    // A collection of files named otherwise: take the chosen file for the collection's series.
    const std::string stem = primary.stem().string();
    for (int s = 0; s < kSeriesCount; ++s)
      if (stem == kSeries[s]) paths.series[s] = chosen.string();
  }
  if (paths.first_platens.empty() && !paths.series[2].empty())
    paths.first_platens = first_platens_in(dir);
  return paths;
}

Paths from_folder(const fs::path& dir, std::optional<std::size_t> frame) {
  for (const char* series : kSeries)
    if (fs::is_regular_file(dir / fmt::format("{}.pvd", series)))
      return from_collection(dir / fmt::format("{}.pvd", series), frame);
  if (frame)
    throw InputError(
        fmt::format("--frame: {} holds no .pvd collection to count frames in", dir.string()));
  // No collection (say, files copied out of a run): the highest frame number present.
  std::optional<std::pair<std::string, std::string>> newest;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto split = split_frame_name(e.path());
    if (split && (!newest || split->second > newest->second)) newest = split;
  }
  if (!newest)
    throw InputError(
        fmt::format("{}: no particles.pvd and no particles_NNNNNN.vtp frame files in this folder",
                    dir.string()));
  Paths paths;
  fill_siblings(dir, newest->second, paths);
  paths.first_platens = first_platens_in(dir);
  return paths;
}

Paths from_file(const fs::path& file, std::optional<std::size_t> frame) {
  if (file.extension() == ".pvd") return from_collection(file, frame);
  if (frame) throw InputError("--frame applies to a folder or a .pvd collection, not to one .vtp");
  Paths paths;
  const auto split = split_frame_name(file);
  if (!split) {
    paths.series[0] = file.string();  // sorted out by its arrays once read
    return paths;
  }
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  for (int s = 0; s < kSeriesCount; ++s)
    if (split->first == kSeries[s]) paths.series[s] = file.string();
  fill_siblings(dir, split->second, paths);
  paths.first_platens = first_platens_in(dir);
  return paths;
}

std::optional<double> field_value(vtkPolyData* data, const char* name) {
  if (!data) return std::nullopt;
  vtkDataArray* a = data->GetFieldData()->GetArray(name);
  if (!a || a->GetNumberOfTuples() < 1) return std::nullopt;
  return a->GetComponent(0, 0);
}

// The gap between the first platen and the one facing it (m), or none without such a pair.
std::optional<double> platen_gap(vtkPolyData* platens) {
  if (!platens) return std::nullopt;
  vtkDataArray* normals = platens->GetCellData()->GetArray("normal");
  if (!normals || platens->GetNumberOfCells() < 2) return std::nullopt;
  auto centre = [&](vtkIdType c) {
    double b[6];
    platens->GetCellBounds(c, b);
    return std::array<double, 3>{0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  };
  double n0[3];
  normals->GetTuple(0, n0);
  const auto c0 = centre(0);
  for (vtkIdType c = 1; c < platens->GetNumberOfCells(); ++c) {
    double n[3];
    normals->GetTuple(c, n);
    if (n0[0] * n[0] + n0[1] * n[1] + n0[2] * n[2] < -0.99) {
      const auto cc = centre(c);
      return (cc[0] - c0[0]) * n0[0] + (cc[1] - c0[1]) * n0[1] + (cc[2] - c0[2]) * n0[2];
    }
  }
  return std::nullopt;
}

}  // namespace

vtkSmartPointer<vtkPolyData> read_polydata(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(fmt::format("{}: no such file", path));
  vtkNew<vtkXMLPolyDataReader> reader;
  vtkNew<ErrorCollector> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!errors->message.empty() || reader->GetErrorCode() != 0 || !reader->GetOutput()) {
    std::string why = errors->message.empty() ? "not a VTK PolyData file" : errors->message;
    while (!why.empty() && (why.back() == '\n' || why.back() == ' '))
      why.pop_back();
    throw InputError(
        fmt::format("{}: cannot read it as a VTK PolyData (.vtp) file: {}", path, why));
  }
  vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
  return data;
}

Frame load_frame(const std::string& input, std::optional<std::size_t> frame) {
  const fs::path path(input);
  if (!fs::exists(path)) throw InputError(fmt::format("{}: no such file or folder", input));
  const Paths paths = fs::is_directory(path) ? from_folder(path, frame) : from_file(path, frame);

  Frame f;
  f.label = input;
  vtkSmartPointer<vtkPolyData>* slots[kSeriesCount] = {&f.particles, &f.contacts, &f.platens,
                                                       &f.target};
  for (int s = 0; s < kSeriesCount; ++s)
    if (!paths.series[s].empty()) *slots[s] = read_polydata(paths.series[s]);
  // A lone file named otherwise: which series it is shows in its arrays.
  if (f.particles && !f.particles->GetPointData()->GetArray("radius")) {
    if (f.particles->GetCellData()->GetArray("normal_force")) {
      f.contacts = f.particles;
    } else if (f.particles->GetNumberOfPolys() > 0) {
      f.platens = f.particles;
    } else {
      throw InputError(fmt::format(
          "{}: neither particles (point data 'radius'), contacts (cell data 'normal_force') nor "
          "platens (polygons)",
          paths.series[0]));
    }
    f.particles = nullptr;
  }
  if (!f.particles && !f.contacts)
    throw InputError(fmt::format("{}: the frame has neither particles nor contacts", input));

  f.time = paths.time;
  for (vtkPolyData* d : {f.particles.Get(), f.contacts.Get(), f.platens.Get()}) {
    if (!f.time) f.time = field_value(d, "TimeValue");
    if (!f.strain) f.strain = field_value(d, "strain");
  }
  if (!f.strain && f.platens && !paths.first_platens.empty()) {
    // docs/model.md#strain: eps = -ln(1 + dh/h0) = ln(h0/h), from the gap between facing platens.
    const auto h0 = platen_gap(read_polydata(paths.first_platens));
    const auto h = platen_gap(f.platens);
    if (h0 && h && *h0 > 0 && *h > 0) f.strain = std::log(*h0 / *h);
  }
  return f;
}

}  // namespace agglo::render
