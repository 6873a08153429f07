#include "agglo/io/checkpoint.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/binary.hpp"

namespace agglo::io {

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

void write_checkpoint(const std::string& path, const std::string& kind,
                      const std::string& payload) {
  BinaryWriter w;
  for (char c : kCheckpointMagic)
    w.put(c);
  w.put(kCheckpointVersion);
  w.put_string(kind);
  w.put<std::uint64_t>(payload.size());
  const std::string head = w.bytes();
  const std::uint64_t sum = fnv1a(payload);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(head.data(), static_cast<std::streamsize>(head.size()));
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.write(reinterpret_cast<const char*>(&sum), sizeof(sum));
  });
}

std::string read_checkpoint(const std::string& path, const std::string& kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(fmt::format("checkpoint {}: cannot open: {}", path, std::strerror(errno)));
  std::ostringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  const std::string origin = "checkpoint " + path;
  BinaryReader r(bytes, origin);
  char magic[8];
  for (char& c : magic)
    c = r.get<char>();
  if (std::memcmp(magic, kCheckpointMagic, sizeof(magic)) != 0)
    throw InputError(origin + ": not an Agglo checkpoint (bad magic)");
  const auto version = r.get<std::uint32_t>();
  if (version != kCheckpointVersion)
    throw InputError(fmt::format("{}: format version {}, this Agglo reads version {}", origin,
                                 version, kCheckpointVersion));
  const std::string found = r.get_string();
  if (found != kind)
    throw InputError(fmt::format("{}: written by a {} run, not {}", origin, found, kind));
  const auto size = r.get<std::uint64_t>();
  std::string payload;
  payload.resize(0);
  // Length, payload and checksum must account for the whole file.
  const std::size_t head =
      8 + sizeof(std::uint32_t) + sizeof(std::uint64_t) + found.size() + sizeof(std::uint64_t);
  if (bytes.size() != head + size + sizeof(std::uint64_t))
    throw InputError(fmt::format("{}: truncated or damaged ({} bytes, expected {})", origin,
                                 bytes.size(), head + size + sizeof(std::uint64_t)));
  payload = bytes.substr(head, size);
  std::uint64_t sum;
  std::memcpy(&sum, bytes.data() + head + size, sizeof(sum));
  if (sum != fnv1a(payload)) throw InputError(origin + ": damaged (checksum mismatch)");
  return payload;
}

}  // namespace agglo::io
