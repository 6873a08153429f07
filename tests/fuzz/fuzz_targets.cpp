#include "fuzz_targets.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/io/checkpoint.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/pvd.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/setup/config.hpp"

namespace agglo::fuzz {

namespace {

// The readers take file names, as the apps give them: each input goes through a scratch file of
// this process (in memory where /dev/shm exists, so the fuzzer is not bound by the disk).
// They are removed when the process exits.
std::vector<std::string>& scratch_files() {
  static auto* files = new std::vector<std::string>;  // never destroyed: the exit handler reads it
  return *files;
}

std::string scratch(const char* name) {
  static const std::string dir = [] {
    std::atexit([] {
      for (const std::string& f : scratch_files())
        std::remove(f.c_str());
    });
    if (const char* d = std::getenv("AGGLO_FUZZ_SCRATCH")) return std::string(d);
    return std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
  }();
  std::string path = fmt::format("{}/agglo-fuzz-{}-{}", dir, ::getpid(), name);
  auto& files = scratch_files();
  if (std::find(files.begin(), files.end(), path) == files.end()) files.push_back(path);
  return path;
}

std::string write_scratch(const char* name, const std::string& bytes) {
  const std::string path = scratch(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("fuzz: cannot write the scratch file " + path);
  return path;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::logic_error("property broken: " + what);
}

}  // namespace

void config(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string document = input.substr(0, nul);
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::size_t at = nul + 1;
    while (at <= input.size() && overrides.size() < 16) {
      const std::size_t end = std::min(input.find('\n', at), input.size());
      if (end > at) overrides.push_back(input.substr(at, end - at));
      at = end + 1;
    }
  }
  const std::string path = write_scratch("config.toml", document);
  Config c;
  try {
    c = load_config({path}, overrides);
  } catch (const InputError&) {
    return;
  }
  // What a checkpoint and run.json carry must read back to the same configuration.
  const std::string text = to_toml(c);
  try {
    check(to_toml(parse_config(text, "to_toml")) == text, "to_toml -> parse_config -> to_toml");
  } catch (const InputError& e) {
    throw std::logic_error(std::string("to_toml wrote what parse_config refuses: ") + e.what());
  }
}

void xyzr(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      write_scratch("particles.xyzr", std::string(reinterpret_cast<const char*>(data), size));
  ParticleStore p;
  try {
    p = io::read_xyzr(path, 2600.0);
  } catch (const InputError&) {
    return;
  }
  // Full precision: an accepted set written back reads to the same bits.
  const std::string again = scratch("again.xyzr");
  io::write_xyzr(again, p);
  const ParticleStore q = io::read_xyzr(again, 2600.0, std::numeric_limits<double>::infinity());
  check(q.size() == p.size(), "xyzr round trip: count");
  for (std::size_t i = 0; i < p.size(); ++i)
    check(q.id[i] == p.id[i] && std::memcmp(&q.x[i], &p.x[i], sizeof(double)) == 0 &&
              std::memcmp(&q.y[i], &p.y[i], sizeof(double)) == 0 &&
              std::memcmp(&q.z[i], &p.z[i], sizeof(double)) == 0 &&
              std::memcmp(&q.radius[i], &p.radius[i], sizeof(double)) == 0,
          fmt::format("xyzr round trip: particle {}", i));
}

void checkpoint(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  constexpr const char* kind = "agglo-compress";
  std::string path;
  if (data[0] % 2 == 0) {
    path = write_scratch("state.ckpt", rest);
  } else {
    path = scratch("state.ckpt");
    io::write_checkpoint(path, kind, rest);
  }
  try {
    const std::string payload = io::read_checkpoint(path, kind);
    const auto test = CompressionTest::load(payload, "checkpoint " + path);
    (void)test->measure();  // what the resumed run's observers read first
  } catch (const InputError&) {
  }
}

void lammps_data(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      write_scratch("atoms.data", std::string(reinterpret_cast<const char*>(data), size));
  io::LammpsData d;
  try {
    d = io::read_lammps_data(path);
  } catch (const InputError&) {
    return;
  }
  const std::string again = scratch("again.data");
  try {
    io::write_lammps_data(again, d.particles, d.box, "fuzz");
  } catch (const InputError&) {
    return;  // what LAMMPS itself would refuse (an atom outside the box), named by the writer
  }
  const io::LammpsData e = io::read_lammps_data(again);
  check(e.particles.size() == d.particles.size(), "LAMMPS data round trip: count");
  for (std::size_t i = 0; i < d.particles.size(); ++i)
    check(e.particles.id[i] == d.particles.id[i] &&
              std::memcmp(&e.particles.x[i], &d.particles.x[i], sizeof(double)) == 0 &&
              std::memcmp(&e.particles.radius[i], &d.particles.radius[i], sizeof(double)) == 0,
          fmt::format("LAMMPS data round trip: particle {}", i));
}

void pvd(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      write_scratch("series.pvd", std::string(reinterpret_cast<const char*>(data), size));
  io::PvdCollection c(path);
  try {
    const std::vector<io::PvdEntry> entries = io::read_pvd(path);
    // A resumed run keeps the frames up to its checkpoint's time: here, the middle one's.
    const double keep = entries.empty() ? 0.0 : entries[entries.size() / 2].time;
    c = io::PvdCollection::reopen(path, keep);
  } catch (const InputError&) {
    return;
  }
  const double time = c.entries().empty() ? 0.0 : c.entries().back().time + 1.0;
  c.add(time, "frame_next.vtp");
  const std::vector<io::PvdEntry> back = io::read_pvd(path);
  check(back.size() == c.entries().size(), "pvd round trip: count");
  for (std::size_t k = 0; k < back.size(); ++k)
    check(std::memcmp(&back[k].time, &c.entries()[k].time, sizeof(double)) == 0 &&
              back[k].file == c.entries()[k].file,
          fmt::format("pvd round trip: entry {}", k));
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {{"config", config},
                                          {"xyzr", xyzr},
                                          {"checkpoint", checkpoint},
                                          {"lammps_data", lammps_data},
                                          {"pvd", pvd}};
  return all;
}

}  // namespace agglo::fuzz
