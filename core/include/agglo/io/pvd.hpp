#pragma once
// ParaView collection files (.pvd): the list of a series' frames, each a file and its physical
// time, which ParaView's time slider walks through. Written whole, atomically, after every frame,
// so an interrupted run always leaves a collection that opens; read back when a run resumes (and by
// agglo-render), so the reader treats the file as outside input.
#include <string>
#include <vector>

namespace agglo::io {

struct PvdEntry {
  double time = 0;   // the frame's physical time (s)
  std::string file;  // the frame's file, relative to the folder holding the .pvd
};

// Reads the DataSet entries of a collection, in file order. Accepts what ParaView and VTK write
// (an XML declaration, comments, extra attributes such as group and part, either quote style).
// Anything else is an InputError naming the file and line: not a VTKFile of type "Collection", a
// DataSet without a timestep or file, a timestep that is not a finite number, an unterminated tag.
std::vector<PvdEntry> read_pvd(const std::string& path);

// Writes a collection through write_file_atomically (times as the shortest text that reads back to
// the same double).
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

// A collection kept in memory and on disk: every add() rewrites the file.
class PvdCollection {
 public:
  // A new, empty collection; nothing is written until the first add().
  explicit PvdCollection(std::string path);

  // Reopens a collection for a resumed run, keeping its entries with time <= keep_until (the
  // checkpoint's time: later frames belong to the interrupted part the run does again). A missing
  // file gives an empty collection; a malformed one an InputError.
  static PvdCollection reopen(std::string path, double keep_until);

  // Appends a frame and rewrites the file. Entries at or after `time` are dropped first: a
  // resumed run that writes a frame again replaces it instead of listing it twice, and the times
  // stay strictly increasing.
  void add(double time, const std::string& file);

  // Drops the entries from `count` on (to bring several collections to a common length).
  void truncate(std::size_t count);

  const std::vector<PvdEntry>& entries() const { return entries_; }
  const std::string& path() const { return path_; }
  // The number of entries that would remain if a frame at `time` were added now, before it.
  std::size_t kept_before(double time) const;

 private:
  std::string path_;
  std::vector<PvdEntry> entries_;
};

}  // namespace agglo::io
