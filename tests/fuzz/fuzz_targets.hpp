#pragma once
// The entry points behind Agglo's fuzz targets, one per reader of outside input. The libFuzzer
// executables (AGGLO_FUZZ=ON) and the regression test of the normal suite call the same functions,
// so an input that once crashed a reader is replayed by every build, sanitizers included.
//
// Each returns normally both for input it accepts and for input it refuses with an InputError (the
// clean error an app turns into exit code 2). Anything else escapes: another exception type, a
// broken round-trip property (reported as std::logic_error), or a crash the sanitizers catch.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace agglo::fuzz {

// The TOML configuration with the validation of every key: the bytes are one document; lines after
// a first NUL byte are applied as --set overrides. An accepted configuration must survive
// to_toml -> parse unchanged, since checkpoints carry it that way.
void config(const std::uint8_t* data, std::size_t size);

// A .xyzr particle set, overlap check included.
void xyzr(const std::uint8_t* data, std::size_t size);

// A checkpoint of agglo-compress. The first byte picks how the rest is used: even, as the whole
// file; odd, as the payload of a file with a valid header and checksum, so the decoder of the
// state behind the checksum is reached as well (a file made by hand can carry any payload).
void checkpoint(const std::uint8_t* data, std::size_t size);

// A LAMMPS data file (atom_style sphere), as bench/compare-lammps reads one; an accepted file must
// write back and read to the same bits.
void lammps_data(const std::uint8_t* data, std::size_t size);

// A ParaView collection reopened for appending when a run resumes, then one frame added and the
// written file read back.
void pvd(const std::uint8_t* data, std::size_t size);

struct Target {
  const char* name;
  void (*run)(const std::uint8_t*, std::size_t);
};
const std::vector<Target>& targets();

}  // namespace agglo::fuzz
