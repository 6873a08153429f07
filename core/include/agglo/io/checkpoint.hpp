#pragma once
// The checkpoint file: a header (magic "AGGLOCKP", format version, the kind of run that wrote it),
// the payload's length, the payload, and a 64-bit FNV-1a checksum of the payload. A damaged or
// foreign file (bad magic, other version or kind, wrong length, bad checksum) is refused with a
// message that says which; files are written to a temporary name and renamed, so a crash while
// writing leaves the previous checkpoint intact.
#include <cstdint>
#include <string>

namespace agglo::io {

inline constexpr char kCheckpointMagic[8] = {'A', 'G', 'G', 'L', 'O', 'C', 'K', 'P'};
inline constexpr std::uint32_t kCheckpointVersion = 1;

std::uint64_t fnv1a(const std::string& bytes);

void write_checkpoint(const std::string& path, const std::string& kind, const std::string& payload);

// The payload of a checkpoint written by a run of `kind`; InputError otherwise.
std::string read_checkpoint(const std::string& path, const std::string& kind);

}  // namespace agglo::io
