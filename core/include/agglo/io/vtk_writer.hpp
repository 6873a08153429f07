#pragma once
// VTK frames for ParaView (docs/apps.md, "Looking at the results"): per frame a particles, a
// contacts and a platens file (.vtp, written by the VTK library's XML writer, LZ4-compressed,
// inline binary: ParaView 5.11 on Debian 12 refuses VTK's default appended mode), tied together by
// three .pvd collections that carry the physical time.
//
// Writing reads the simulation through const references only: an output call must never change a
// trajectory. Every file is written under a temporary name and renamed, so an interrupted run
// leaves only whole files, and the collections are rewritten after each frame, so they always
// list exactly the frames that exist.
//
// The arrays, by name (SI units):
//   particles_NNNNNN.vtp: one vertex per particle; point data radius, velocity, angular_velocity,
//     force, torque, id, coordination (pairs with h < 0), wet_coordination (liquid bonds),
//     free_liquid (m^3, 0 without liquid), and fragment where the caller gives it (FrameInfo).
//   contacts_NNNNNN.vtp: the particle centres as points, one line cell i -> j per interacting
//     pair (see is_interacting()); cell data normal_force (f_n, repulsive positive),
//     capillary_force (f_c <= 0), tangential_force (f_t on j), force (f_n n + f_t, on j),
//     normal (unit, i to j), branch (x_j - x_i), gap (h), bond_volume, in_contact, sliding.
//   platens_NNNNNN.vtp: one square cell per planar wall; cell data force (the particles' force on
//     the wall), normal, velocity, wall (its index), name (a string array).
// Every file also holds field data TimeValue (s; ParaView reads it for single files), step and,
// when the caller gives it, strain.
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "agglo/engine/forces.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/io/pvd.hpp"

namespace agglo {
class Simulation;
}

namespace agglo::io {

// What a frame carries beyond the simulation's own state.
struct FrameInfo {
  // The compression strain (docs/model.md#strain), as field data "strain".
  std::optional<double> strain;
  // The fragment each particle belongs to (measures/fragments.hpp), as the point array
  // "fragment"; left out when null.
  const std::vector<int>* fragment = nullptr;
};

// Whether pair p belongs in a contacts file: in contact (h < 0) or held by a liquid bond at a
// distance with a nonzero capillary force. Pairs merely listed by the Verlet list are not.
inline bool is_interacting(const PairForces& forces, std::size_t p) {
  return forces.gap[p] < 0.0 || forces.capillary(p) != 0.0;
}

// Half-edge (m) of a platen square that spans the particles: 0.6 of the longest edge of their
// bounding box (radii included), so the platen shows past the granule on every side.
double default_platen_half_size(const ParticleStore& particles);

// The single files. Each throws RunError naming the file when it cannot be written.
void write_particles_vtp(const std::string& path, const Simulation& sim,
                         const FrameInfo& info = {});
void write_contacts_vtp(const std::string& path, const Simulation& sim, const FrameInfo& info = {});
// Each wall as a square of half-edge `half_size` (m) in its plane, centred on the foot of the
// particles' centroid.
void write_platens_vtp(const std::string& path, const Simulation& sim, double half_size,
                       const FrameInfo& info = {});

struct FrameWriterOptions {
  // Half-edge of the platen squares (m); 0: default_platen_half_size() at the first frame
  // written, then kept, so the squares do not change size from frame to frame.
  double platen_half_size = 0;
  // Reopen the collections already in the folder and go on with them (a resumed run): frames
  // after resume_time (the checkpoint's time) are dropped, since the run computes them again.
  bool resume = false;
  double resume_time = INFINITY;
  // The name of the walls' files and collection: "platens" (platens_NNNNNN.vtp, platens.pvd) for
  // a compression, "target" for the impact test's wall.
  std::string walls = "platens";
};

// The observer that writes frames into one folder: particles_NNNNNN.vtp, contacts_NNNNNN.vtp,
// platens_NNNNNN.vtp (or the walls' name of the options) and the three collections
// particles.pvd, contacts.pvd, platens.pvd.
class FrameWriter {
 public:
  // Creates `dir` if needed. With options.resume, reads the collections there (InputError for a
  // malformed one, or one listing a frame file that is missing) and brings them to their common
  // length, in case the interruption fell between two collection updates.
  explicit FrameWriter(std::string dir, FrameWriterOptions options = {});

  // Writes the next frame from the current state, at time sim.time(); returns its index NNNNNN.
  // A frame at or before the last listed time replaces the listed frames from that time on.
  std::size_t write(const Simulation& sim, const FrameInfo& info = {});

  // Frames listed in the collections now.
  std::size_t frames() const { return particles_.entries().size(); }
  const std::string& dir() const { return dir_; }
  const PvdCollection& particles() const { return particles_; }
  const PvdCollection& contacts() const { return contacts_; }
  const PvdCollection& platens() const { return platens_; }

  // "particles_000042.vtp" for ("particles", 42).
  static std::string frame_name(const std::string& series, std::size_t index);

 private:
  std::string dir_;
  FrameWriterOptions options_;
  double half_size_;
  PvdCollection particles_, contacts_, platens_;
};

}  // namespace agglo::io
