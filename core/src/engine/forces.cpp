#include "agglo/engine/forces.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <immintrin.h>

#include "agglo/base/reduce.hpp"
#include "agglo/base/thread_share.hpp"
#include "agglo/base/vector_clones.hpp"
#include "agglo/engine/pair_coefficients.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/contact_laws.hpp"

namespace agglo {

namespace {

// a if `condition`, else b: a select, not a branch, when both are already computed.
inline double pick(bool condition, double a, double b) {
  return condition ? a : b;
}

// The spring carried into the tangent plane of normal n with its length kept
// (spring_onto_tangent_plane(), with a select for a spring with nothing left in the plane) and
// advanced by v_t dt: the expressions of the laws' functions, branch-free, for the vector loops.
[[gnu::always_inline]] inline Vec3 advanced_spring(Vec3 old, Vec3 n, double spring_dt, Vec3 vt) {
  const Vec3 projected = old - dot(old, n) * n;
  const double projected2 = norm2(projected);
  const double keep_length = std::sqrt(norm2(old) / projected2);
  const bool degenerate = projected2 <= 0.0;
  return {pick(degenerate, 0.0, keep_length * projected.x) + spring_dt * vt.x,
          pick(degenerate, 0.0, keep_length * projected.y) + spring_dt * vt.y,
          pick(degenerate, 0.0, keep_length * projected.z) + spring_dt * vt.z};
}

// Pairs per unit of work of the threaded kernels: small enough to share out evenly, large enough
// for the vector loop inside.
constexpr std::size_t kPairBlock = 512;

// Pairs a chunk of contact_forces_of_block() takes through its three passes. The chunk's
// particles (20 KB), the values handed from one pass to the next (a dozen buffers of this
// length, 12 KB) and its forces and sliding flags (9 KB), all on the stack, stay in L1 cache.
constexpr std::size_t kChunkPairs = 128;

// The two particles of each pair of a chunk, field by field: what pass 1 reads, loaded from the
// particle rows (PairForces::particle_rows) by load_pair_particles().
struct ChunkParticles {
  alignas(64) double xi[kChunkPairs], yi[kChunkPairs], zi[kChunkPairs], ri[kChunkPairs];
  alignas(64) double vxi[kChunkPairs], vyi[kChunkPairs], vzi[kChunkPairs];
  alignas(64) double wxi[kChunkPairs], wyi[kChunkPairs], wzi[kChunkPairs];
  alignas(64) double xj[kChunkPairs], yj[kChunkPairs], zj[kChunkPairs], rj[kChunkPairs];
  alignas(64) double vxj[kChunkPairs], vyj[kChunkPairs], vzj[kChunkPairs];
  alignas(64) double wxj[kChunkPairs], wyj[kChunkPairs], wzj[kChunkPairs];
};

// The forces of a chunk's pairs, field by field, as its passes leave them: the fields of the
// pairs' force rows (PairForces::force_rows), in their order, written out once the last pass
// is done.
struct ChunkForces {
  alignas(64) double fx[kChunkPairs], fy[kChunkPairs], fz[kChunkPairs];
  alignas(64) double tx[kChunkPairs], ty[kChunkPairs], tz[kChunkPairs];
  alignas(64) double normal[kChunkPairs], capillary[kChunkPairs];
  // The sliding flags as 64-bit lanes: a byte store in the vector loop would make GCC take 32
  // pairs at a time, and the doubles of 32 pairs do not fit in the registers.
  alignas(64) std::int64_t sliding[kChunkPairs];
};

// A particle's row: x, y, z, R, vx, vy, vz, 1/m in its first 64 bytes, wx, wy, wz and zeros in the
// next. One row is two cache lines, where the same fields of the structure of arrays are ten.
constexpr std::size_t kRow = 16;

}  // namespace

void PairForces::resize(std::size_t pairs, std::size_t particles) {
  for (auto* f : {&nx, &ny, &nz, &gap})
    f->resize(pairs);
  sliding.resize(pairs);
  particle_rows.resize(kRow * particles);  // the zeros after the spin are never written
  force_rows.resize(kPairRow * pairs);
}

namespace {

// The particles of the chunk's pairs from the pair `from` of the chunk on, one field at a time:
// the portable loader, and the tail of the vector one.
inline void load_pair_particles_scalar(std::size_t begin, std::size_t from, std::size_t count,
                                       const int* __restrict first, const int* __restrict second,
                                       const double* __restrict rows, ChunkParticles& c) {
  for (std::size_t k = from; k < count; ++k) {
    const double* a = rows + kRow * static_cast<std::size_t>(first[begin + k]);
    const double* b = rows + kRow * static_cast<std::size_t>(second[begin + k]);
    c.xi[k] = a[0], c.yi[k] = a[1], c.zi[k] = a[2], c.ri[k] = a[3];
    c.vxi[k] = a[4], c.vyi[k] = a[5], c.vzi[k] = a[6];
    c.wxi[k] = a[8], c.wyi[k] = a[9], c.wzi[k] = a[10];
    c.xj[k] = b[0], c.yj[k] = b[1], c.zj[k] = b[2], c.rj[k] = b[3];
    c.vxj[k] = b[4], c.vyj[k] = b[5], c.vzj[k] = b[6];
    c.wxj[k] = b[8], c.wyj[k] = b[9], c.wzj[k] = b[10];
  }
}

// Fills `c` with the chunk's particles. Two versions, chosen at load time for the processor
// (GCC's function multiversioning): copies, and with AVX-512 eight rows at a time turned into
// eight fields in registers. Both copy the same doubles: pass 1's bits do not depend on which ran.
__attribute__((target("default"))) void load_pair_particles(std::size_t begin, std::size_t count,
                                                            const int* __restrict first,
                                                            const int* __restrict second,
                                                            const double* __restrict rows,
                                                            ChunkParticles& c) {
  load_pair_particles_scalar(begin, 0, count, first, second, rows, c);
}

// GCC 12's AVX-512 headers start some intrinsics from a self-initialised `__Y`, which its own
// -Wmaybe-uninitialized then reports where they are inlined: a known false alarm, silenced here.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// Eight 64-byte rows (one a pair, of the side `index` names) as eight vectors of one field each:
// an 8 x 8 transpose in three rounds of shuffles. Hardware gathers are slower here than the
// loads they replace (AMD's cores: 17.5 cycles for eight doubles); eight loads and 24 shuffles
// fetch eight fields of eight pairs.
__attribute__((target("avx512f"))) inline void transpose8(const __m512d r[8], __m512d out[8]) {
  __m512d t[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
    t[2 * k + 1] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
  }
  const __m512i even = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i odd = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  __m512d u[8];
  for (int h = 0; h < 2; ++h) {                                               // rows 0-3, then 4-7
    u[4 * h + 0] = _mm512_permutex2var_pd(t[4 * h + 0], even, t[4 * h + 2]);  // fields 0, 4
    u[4 * h + 1] = _mm512_permutex2var_pd(t[4 * h + 0], odd, t[4 * h + 2]);   // fields 2, 6
    u[4 * h + 2] = _mm512_permutex2var_pd(t[4 * h + 1], even, t[4 * h + 3]);  // fields 1, 5
    u[4 * h + 3] = _mm512_permutex2var_pd(t[4 * h + 1], odd, t[4 * h + 3]);   // fields 3, 7
  }
  out[0] = _mm512_shuffle_f64x2(u[0], u[4], 0x44);
  out[4] = _mm512_shuffle_f64x2(u[0], u[4], 0xEE);
  out[2] = _mm512_shuffle_f64x2(u[1], u[5], 0x44);
  out[6] = _mm512_shuffle_f64x2(u[1], u[5], 0xEE);
  out[1] = _mm512_shuffle_f64x2(u[2], u[6], 0x44);
  out[5] = _mm512_shuffle_f64x2(u[2], u[6], 0xEE);
  out[3] = _mm512_shuffle_f64x2(u[3], u[7], 0x44);
  out[7] = _mm512_shuffle_f64x2(u[3], u[7], 0xEE);
}

__attribute__((target("avx512f"))) inline void transpose_rows(const double* __restrict rows,
                                                              const int* __restrict index,
                                                              std::size_t offset, __m512d out[8]) {
  __m512d r[8];
  for (int k = 0; k < 8; ++k)
    r[k] = _mm512_load_pd(rows + kRow * static_cast<std::size_t>(index[k]) + offset);
  transpose8(r, out);
}

__attribute__((target("avx512f"))) void load_pair_particles(std::size_t begin, std::size_t count,
                                                            const int* __restrict first,
                                                            const int* __restrict second,
                                                            const double* __restrict rows,
                                                            ChunkParticles& c) {
  const std::size_t whole = count - count % 8;
  for (std::size_t k = 0; k < whole; k += 8) {
    __m512d f[8];
    transpose_rows(rows, first + begin + k, 0, f);
    _mm512_store_pd(c.xi + k, f[0]);
    _mm512_store_pd(c.yi + k, f[1]);
    _mm512_store_pd(c.zi + k, f[2]);
    _mm512_store_pd(c.ri + k, f[3]);
    _mm512_store_pd(c.vxi + k, f[4]);
    _mm512_store_pd(c.vyi + k, f[5]);
    _mm512_store_pd(c.vzi + k, f[6]);
    transpose_rows(rows, first + begin + k, 8, f);
    _mm512_store_pd(c.wxi + k, f[0]);
    _mm512_store_pd(c.wyi + k, f[1]);
    _mm512_store_pd(c.wzi + k, f[2]);
    transpose_rows(rows, second + begin + k, 0, f);
    _mm512_store_pd(c.xj + k, f[0]);
    _mm512_store_pd(c.yj + k, f[1]);
    _mm512_store_pd(c.zj + k, f[2]);
    _mm512_store_pd(c.rj + k, f[3]);
    _mm512_store_pd(c.vxj + k, f[4]);
    _mm512_store_pd(c.vyj + k, f[5]);
    _mm512_store_pd(c.vzj + k, f[6]);
    transpose_rows(rows, second + begin + k, 8, f);
    _mm512_store_pd(c.wxj + k, f[0]);
    _mm512_store_pd(c.wyj + k, f[1]);
    _mm512_store_pd(c.wzj + k, f[2]);
  }
  load_pair_particles_scalar(begin, whole, count, first, second, rows, c);
}

// Writes the chunk's forces out as the rows of its `count` pairs, and its sliding flags as bytes,
// from L1. Two versions, as the loader; both copy the same doubles.
inline void store_chunk_forces_scalar(const ChunkForces& c, std::size_t from, std::size_t count,
                                      double* __restrict rows, std::uint8_t* __restrict sliding) {
  for (std::size_t k = from; k < count; ++k) {
    sliding[k] = static_cast<std::uint8_t>(c.sliding[k]);
    double* row = rows + kPairRow * k;
    row[0] = c.fx[k], row[1] = c.fy[k], row[2] = c.fz[k];
    row[3] = c.tx[k], row[4] = c.ty[k], row[5] = c.tz[k];
    row[6] = c.normal[k], row[7] = c.capillary[k];
  }
}

__attribute__((target("default"))) void store_chunk_forces(const ChunkForces& c, std::size_t count,
                                                           double* __restrict rows,
                                                           std::uint8_t* __restrict sliding) {
  store_chunk_forces_scalar(c, 0, count, rows, sliding);
}

// Eight pairs' eight fields turned into their eight rows in registers, and their eight flags
// narrowed to bytes in one instruction.
__attribute__((target("avx512f"))) void store_chunk_forces(const ChunkForces& c, std::size_t count,
                                                           double* __restrict rows,
                                                           std::uint8_t* __restrict sliding) {
  const std::size_t whole = count - count % 8;
  for (std::size_t k = 0; k < whole; k += 8) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(sliding + k),
                     _mm512_cvtepi64_epi8(_mm512_load_si512(c.sliding + k)));
    const __m512d fields[8] = {_mm512_load_pd(c.fx + k),     _mm512_load_pd(c.fy + k),
                               _mm512_load_pd(c.fz + k),     _mm512_load_pd(c.tx + k),
                               _mm512_load_pd(c.ty + k),     _mm512_load_pd(c.tz + k),
                               _mm512_load_pd(c.normal + k), _mm512_load_pd(c.capillary + k)};
    __m512d r[8];
    transpose8(fields, r);
    for (int m = 0; m < 8; ++m)
      _mm512_store_pd(rows + kPairRow * (k + m), r[m]);
  }
  store_chunk_forces_scalar(c, whole, count, rows, sliding);
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// What one pass of a chunk leaves for the next, per pair of the chunk.
struct ChunkScratch {
  alignas(64) double vn[kChunkPairs];  // v_n at the contact point (m/s)
  alignas(64) double vtx[kChunkPairs], vty[kChunkPairs], vtz[kChunkPairs];              // v_t (m/s)
  alignas(64) double trial_x[kChunkPairs], trial_y[kChunkPairs], trial_z[kChunkPairs];  // f_t*
  alignas(64) double limit[kChunkPairs];      // the Coulomb threshold mu max(0, f_e + f_d) (N)
  alignas(64) double k_t[kChunkPairs];        // the tangential law's stiffness, where it varies
  alignas(64) double magnitude[kChunkPairs];  // |f_t*| (N)
};

// The contact arithmetic of the `count` pairs from pair `begin` on: the pair arrays are read and
// written at the pair's index, the chunk's forces (fx ... capillary, ChunkForces) at its place in
// the chunk. A function of its own, with
// every array a restrict parameter: inside an OpenMP region GCC would reload the arrays through
// the region's shared data and not vectorise. Built for AVX-512, AVX2 and the baseline, which give
// the same bits (base/vector_clones.hpp).
//
// Three passes over the chunk instead of one loop: the geometry and the contact point's
// velocity; the normal force, the spring and the trial tangential force; the Coulomb test and the
// outputs. One loop holds more live values than AVX2's sixteen registers, and GCC's spills
// to the stack cost more than the whole arithmetic (one loop: 1.69x the time of a dry step,
// bench/RESULTS.md); each pass's values fit, and what a pass hands on goes through L1. Each value
// is the same expression as in one loop, so the bits are those of contact_law.hpp's functions.
//
// Branch-free: every pair runs the contact arithmetic and the pairs apart (a third or more of
// the list) select zeros, so the loops vectorise. Each select keeps the bits of the branchy form
// (a pair apart has no spring, no dashpot and no friction: docs/model.md#contact-forces); a
// division or a root of a lane that is then thrown away may give inf or NaN, never a trap.
//
// Normal and Tangential are the contact laws (laws/contact.hpp); their per-pair constants are
// read only where a law has them (the arrays are empty otherwise).
template <class Normal, class Tangential>
AGGLO_TEMPLATE_CLONES void contact_forces_of_chunk(
    std::size_t begin, std::size_t count, const ChunkParticles& __restrict c,
    const double* __restrict gamma_n, const double* __restrict gamma_t,
    const double* __restrict normal_constant, const double* __restrict tangential_constant,
    double* __restrict spring_x, double* __restrict spring_y, double* __restrict spring_z,
    double* __restrict fx, double* __restrict fy, double* __restrict fz, double* __restrict nx,
    double* __restrict ny, double* __restrict nz, double* __restrict tx, double* __restrict ty,
    double* __restrict tz, double* __restrict normal, double* __restrict capillary,
    double* __restrict gap, std::int64_t* __restrict sliding, double k_n, double k_t,
    double friction, double spring_dt) {
  ChunkScratch s;
  // Pass 1: n, h and the velocity of j relative to i at the contact point
  // (docs/model.md#contact-geometry).
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t q = begin + k;
    const double ri = c.ri[k], rj = c.rj[k];
    const Vec3 d{c.xj[k] - c.xi[k], c.yj[k] - c.yi[k], c.zj[k] - c.zi[k]};
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const Vec3 wi{c.wxi[k], c.wyi[k], c.wzi[k]}, wj{c.wxj[k], c.wyj[k], c.wzj[k]};
    const Vec3 vc = Vec3{c.vxj[k] - c.vxi[k], c.vyj[k] - c.vyi[k], c.vzj[k] - c.vzi[k]} -
                    cross(rj * wj + ri * wi, n);
    const double vn = dot(vc, n);
    const Vec3 vt = vc - vn * n;
    nx[q] = n.x;
    ny[q] = n.y;
    nz[q] = n.z;
    gap[q] = dist - ri - rj;
    s.vn[k] = vn;
    s.vtx[k] = vt.x;
    s.vty[k] = vt.y;
    s.vtz[k] = vt.z;
  }
  // Pass 2: f_e + f_d, the spring carried into the tangent plane and advanced
  // (spring_onto_tangent_plane()), the trial force and the threshold (tangential_force()).
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t q = begin + k;
    const Vec3 n{nx[q], ny[q], nz[q]};
    const double h = gap[q];
    const bool touching = h < 0.0;
    const Vec3 vt{s.vtx[k], s.vty[k], s.vtz[k]};
    const double gn = gamma_n[q], gt = gamma_t[q];
    double root = 0.0, nc = 0.0,
           tc = 0.0;  // sqrt(-h) and the laws' constants, where they read them
    if constexpr (Normal::needs_root || Tangential::needs_root)
      root = std::sqrt(pick(touching, -h, 0.0));
    if constexpr (Normal::per_pair) nc = normal_constant[q];
    if constexpr (Tangential::per_pair) tc = tangential_constant[q];
    const double fe = pick(touching, Normal::elastic(k_n, nc, h, root), 0.0);
    const double kt = Tangential::stiffness(k_t, tc, root);
    // Apart this is -gn * 0 = -0, which fe + fd turns into +0 (fe is +0): the bits of 0. The
    // select goes on v_n, not on the product, so the load of gn is not a conditional one.
    const double fd = -gn * pick(touching, s.vn[k], 0.0);
    const Vec3 spring = advanced_spring({spring_x[q], spring_y[q], spring_z[q]}, n, spring_dt, vt);
    const Vec3 trial = -(kt * spring + gt * vt);
    const double pressing = fe + fd;
    // The liquid bridge's pull, f_c, is added by capillary_forces_of_chunk().
    normal[k] = pressing;
    // The advanced spring, before the Coulomb test of pass 3 keeps or resets it.
    spring_x[q] = spring.x;
    spring_y[q] = spring.y;
    spring_z[q] = spring.z;
    s.trial_x[k] = trial.x;
    s.trial_y[k] = trial.y;
    s.trial_z[k] = trial.z;
    s.limit[k] = friction * pick(0.0 < pressing, pressing, 0.0);  // std::max(0.0, ...)
    s.magnitude[k] = norm(trial);
    if constexpr (Tangential::per_pair) s.k_t[k] = kt;
  }
  // Pass 3: the Coulomb test, the spring's reset, the force on j and the torque lever n x f_t.
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t q = begin + k;
    const Vec3 n{nx[q], ny[q], nz[q]};
    const bool touching = gap[q] < 0.0;
    const double gt = gamma_t[q];
    const Vec3 vt{s.vtx[k], s.vty[k], s.vtz[k]};
    const Vec3 spring{spring_x[q], spring_y[q], spring_z[q]};
    const Vec3 trial{s.trial_x[k], s.trial_y[k], s.trial_z[k]};
    const double limit = s.limit[k], magnitude = s.magnitude[k];
    double kt = k_t;
    if constexpr (Tangential::per_pair) kt = s.k_t[k];  // 0 apart: a reset thrown away below
    const bool slides = !(magnitude <= limit);
    const Vec3 cut = (limit / magnitude) * trial;
    const Vec3 reset = (-1.0 / kt) * (cut + gt * vt);
    const Vec3 ft{pick(touching, pick(slides, cut.x, trial.x), 0.0),
                  pick(touching, pick(slides, cut.y, trial.y), 0.0),
                  pick(touching, pick(slides, cut.z, trial.z), 0.0)};
    spring_x[q] = pick(touching, pick(slides, reset.x, spring.x), 0.0);
    spring_y[q] = pick(touching, pick(slides, reset.y, spring.y), 0.0);
    spring_z[q] = pick(touching, pick(slides, reset.z, spring.z), 0.0);
    const double fn = normal[k];
    const Vec3 f = fn * n + ft;
    const Vec3 nxft = cross(n, ft);
    fx[k] = f.x;
    fy[k] = f.y;
    fz[k] = f.z;
    tx[k] = pick(touching, nxft.x, 0.0);
    ty[k] = pick(touching, nxft.y, 0.0);
    tz[k] = pick(touching, nxft.z, 0.0);
    capillary[k] = 0.0;
    sliding[k] = touching & slides;
  }
}

// Adds the capillary force of each liquid bond among the `count` pairs from pair `begin` on to
// the forces contact_forces_of_chunk() left, at the gaps it found, under the bridge law `Law`
// (laws/bridge.hpp): bridge_force<Law>() term for term, as vector passes on every pair of the chunk
// with selects.
template <class Law>
AGGLO_TEMPLATE_CLONES void capillary_forces_of_chunk(
    std::size_t begin, std::size_t count, const double* __restrict bond_volume,
    const double* __restrict bridge_force, const double* __restrict shape_a,
    const double* __restrict shape_b, double* __restrict bond_scale,
    double* __restrict bond_scale_volume, const double* __restrict gap, const double* __restrict nx,
    const double* __restrict ny, const double* __restrict nz, double* __restrict fx,
    double* __restrict fy, double* __restrict fz, double* __restrict normal,
    double* __restrict capillary, double contact_angle) {
  // Integer counts, so that the tests vectorise. The bonds first and alone: a dry chunk (every
  // chunk of a dry run) then reads one array, not two, before it returns.
  std::int64_t bonds = 0;
  for (std::size_t k = 0; k < count; ++k)
    bonds += bond_volume[begin + k] > 0.0;
  if (bonds == 0) return;  // dry, or no liquid here
  // Each bond's scale again where its V_b is not the one it was worked out for (a new list, a
  // bond formed or broken, the liquid handed out anew: under the uniform rule a change of N
  // changes every bond): the whole chunk then, as a vector pass.
  std::int64_t stale = 0;
  for (std::size_t k = 0; k < count; ++k)
    stale += !(bond_scale_volume[begin + k] == bond_volume[begin + k]);
  if (stale != 0) {
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t q = begin + k;
      bond_scale[q] = Law::bond_scale(bond_volume[q], shape_a[q], shape_b[q]);
      bond_scale_volume[q] = bond_volume[q];
    }
  }
  alignas(64) double decay[kChunkPairs];           // the law's decay argument, then its decay
  alignas(64) std::int64_t holds[kChunkPairs];     // a stretched bridge within its rupture distance
  const double shape = 1.0 + 0.5 * contact_angle;  // within_rupture_distance()'s divisor
  const auto stretched_bridges = [&]<bool kUnitShape>() {
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t q = begin + k;
      const double vb = bond_volume[q], h = gap[q];
      // At theta = 0 (the paper's) h / 1 is h to the bit: no division.
      const double g = kUnitShape ? h : h / shape;
      // Stretched (h >= 0) and within_rupture_distance(): at h = 0, g^3 = 0 <= V_b.
      holds[k] = (vb > 0.0) & (h >= 0.0) & (g * g * g <= vb);
      decay[k] = Law::decay_argument(h, bond_scale[q]);
    }
  };
  if (shape == 1.0)
    stretched_bridges.template operator()<true>();
  else
    stretched_bridges.template operator()<false>();
  if constexpr (requires { Law::fast_decay(0.0); }) {
    // The fast form on every pair, as a vector pass (on the pairs that are no bridge it computes
    // what no one reads); decay() itself, after it, for the bridges that hold outside its range:
    // gaps of a few ulps or none (|x| < 2^-54) and tiny bridges stretched hundreds of decay
    // lengths (|x| >= 512), rare both.
    alignas(64) double argument[kChunkPairs];
    std::int64_t outside = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const double x = decay[k];
      argument[k] = x;
      outside += (holds[k] != 0) & !Law::in_fast_range(x);
      decay[k] = Law::fast_decay(x);
    }
    if (outside != 0)
      for (std::size_t k = 0; k < count; ++k)
        if (holds[k] != 0 && !Law::in_fast_range(argument[k])) decay[k] = Law::decay(argument[k]);
  } else {
    for (std::size_t k = 0; k < count; ++k)
      decay[k] = Law::decay(decay[k]);
  }
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t q = begin + k;
    const double h = gap[q];
    const bool bonded = bond_volume[q] > 0.0;
    // Zero off the bonds, so the sums below are unconditional: selects on the sums would be turned
    // into stores under a branch, which do not vectorise. Adding +0 keeps every force's bits (a
    // force of exactly -0 would become +0, which no later sum or product can tell apart).
    const double fc = pick(
        bonded,
        pick(h < 0.0, bridge_force[q], pick(holds[k] != 0, bridge_force[q] * decay[k], 0.0)), 0.0);
    capillary[k] = fc;
    normal[k] += fc;
    fx[k] += fc * nx[q];
    fy[k] += fc * ny[q];
    fz[k] += fc * nz[q];
  }
}

// Adds the bridges' lubrication force (laws/bridge_viscosity.hpp: lubrication_force(), term for
// term) of the liquid bonds among the `count` pairs from pair `begin` on, after their capillary
// force. Only runs with a viscosity (the paper's model has none), so it reads the velocities
// again rather than have the contact passes keep v_n for it: v_n = (v_j - v_i) . n, spin having
// no part along n.
AGGLO_VECTOR_CLONES void lubrication_forces_of_chunk(
    std::size_t begin, std::size_t count, const int* __restrict first, const int* __restrict second,
    const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
    const double* __restrict bond_volume, const double* __restrict lubrication,
    const double* __restrict lubrication_gap, const double* __restrict gap,
    const double* __restrict nx, const double* __restrict ny, const double* __restrict nz,
    double* __restrict fx, double* __restrict fy, double* __restrict fz,
    double* __restrict normal) {
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t q = begin + k;
    const int i = first[q], j = second[q];
    const double vn = (vx[j] - vx[i]) * nx[q] + (vy[j] - vy[i]) * ny[q] + (vz[j] - vz[i]) * nz[q];
    const double h = gap[q], floor = lubrication_gap[q];
    // std::max(h, h_min), as lubrication_force() takes it.
    const double fv =
        pick(bond_volume[q] > 0.0, -lubrication[q] * vn / pick(h < floor, floor, h), 0.0);
    normal[k] += fv;
    fx[k] += fv * nx[q];
    fy[k] += fv * ny[q];
    fz[k] += fv * nz[q];
  }
}

// The contact forces of pairs [begin, end), kChunkPairs at a time, under the contact laws and the
// bridge law `Law`.
template <class Normal, class Tangential, class Law>
void contact_forces_of_block(std::size_t begin, std::size_t end, const ParticleStore& p,
                             const PairList& pairs, const PairCoefficients& coeff, PairState& state,
                             const ContactParams& c, double spring_dt, PairForces& out) {
  ChunkParticles particles;
  ChunkForces forces;
  for (std::size_t from = begin; from < end; from += kChunkPairs) {
    const std::size_t count = std::min(end - from, kChunkPairs);
    load_pair_particles(from, count, pairs.first.data(), pairs.second.data(),
                        out.particle_rows.data(), particles);
    contact_forces_of_chunk<Normal, Tangential>(
        from, count, particles, coeff.gamma_n.data(), coeff.gamma_t.data(),
        coeff.normal_constant.data(), coeff.tangential_constant.data(), state.spring_x.data(),
        state.spring_y.data(), state.spring_z.data(), forces.fx, forces.fy, forces.fz,
        out.nx.data(), out.ny.data(), out.nz.data(), forces.tx, forces.ty, forces.tz, forces.normal,
        forces.capillary, out.gap.data(), forces.sliding, c.k_n, c.k_t, c.friction, spring_dt);
    capillary_forces_of_chunk<Law>(
        from, count, state.bond_volume.data(), coeff.bridge_force.data(),
        coeff.bridge_shape_a.data(), coeff.bridge_shape_b.data(), coeff.bond_scale.data(),
        coeff.bond_scale_volume.data(), out.gap.data(), out.nx.data(), out.ny.data(), out.nz.data(),
        forces.fx, forces.fy, forces.fz, forces.normal, forces.capillary, c.contact_angle);
    if (!coeff.lubrication.empty())
      lubrication_forces_of_chunk(from, count, pairs.first.data(), pairs.second.data(), p.vx.data(),
                                  p.vy.data(), p.vz.data(), state.bond_volume.data(),
                                  coeff.lubrication.data(), coeff.lubrication_gap.data(),
                                  out.gap.data(), out.nx.data(), out.ny.data(), out.nz.data(),
                                  forces.fx, forces.fy, forces.fz, forces.normal);
    store_chunk_forces(forces, count, out.force_rows.data() + kPairRow * from,
                       out.sliding.data() + from);
  }
}

}  // namespace

void compute_pair_forces(const ParticleStore& p, const PairList& pairs,
                         const PairCoefficients& coeff, PairState& state, const ContactParams& c,
                         double spring_dt, PairForces& out) {
  const std::size_t np = pairs.size();
  const std::size_t blocks = (np + kPairBlock - 1) / kPairBlock;
  if (coeff.bond_scale.size() != np || coeff.bond_scale_volume.size() != np)
    throw std::logic_error(
        "compute_pair_forces: PairCoefficients::update() not called for the list");
  if (out.particle_rows.size() != kRow * p.size())
    throw std::logic_error(
        "compute_pair_forces: PairForces::resize() not called for the particles");
  // The particles as rows, each thread its share, before any thread reads them.
  const IndexRange share = thread_share(p.size());
  double* __restrict rows = out.particle_rows.data();
  for (std::size_t i = share.begin; i < share.end; ++i) {
    double* row = rows + kRow * i;
    row[0] = p.x[i], row[1] = p.y[i], row[2] = p.z[i], row[3] = p.radius[i];
    row[4] = p.vx[i], row[5] = p.vy[i], row[6] = p.vz[i], row[7] = p.inv_mass[i];
    row[8] = p.wx[i], row[9] = p.wy[i], row[10] = p.wz[i];
  }
#pragma omp barrier
  // The laws chosen once, outside the loop; each thread of the team chooses the same.
  with_contact_laws(
      c.normal_law, c.tangential_law, [&]<class Normal, class Tangential>(Normal, Tangential) {
        with_bridge_law(c.bridge_law, [&]<class Law>(Law) {
#pragma omp for schedule(static)
          for (std::size_t b = 0; b < blocks; ++b) {
            const std::size_t begin = b * kPairBlock, end = std::min(np, (b + 1) * kPairBlock);
            contact_forces_of_block<Normal, Tangential, Law>(begin, end, p, pairs, coeff, state, c,
                                                             spring_dt, out);
          }
        });
      });
}

namespace {
// The sign of a pair's force on its first (side 0) and second (side 1) particle.
constexpr double kSideSign[2] = {-1.0, 1.0};
}  // namespace

namespace {

// Each particle of the calling thread's share, one row a pair: the portable version.
__attribute__((target("default"))) void gather_force_rows(ParticleStore& p, const PairList& pairs,
                                                          const PairForces& f) {
  const int* __restrict start = pairs.gather_start.data();
  const int* __restrict pair = pairs.gather_pair.data();
  const auto* __restrict side = pairs.gather_side.data();
  const double* __restrict rows = f.force_rows.data();
  const IndexRange share = thread_share(p.size());
  for (std::size_t i = share.begin; i < share.end; ++i) {
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const double* row = rows + kPairRow * static_cast<std::size_t>(pair[e]);
      // The pair's force acts on its second particle; its first particle takes the opposite. A
      // load, not a branch: the sides of a particle's pairs follow no pattern a predictor learns.
      const double sign = kSideSign[side[e]];
      sfx += sign * row[0];
      sfy += sign * row[1];
      sfz += sign * row[2];
      stx += row[3];
      sty += row[4];
      stz += row[5];
    }
    const double r = p.radius[i];
    p.fx[i] = sfx;
    p.fy[i] = sfy;
    p.fz[i] = sfz;
    p.tx[i] = -r * stx;
    p.ty[i] = -r * sty;
    p.tz[i] = -r * stz;
  }
}

// The same sums with a row in one register: each lane adds what the portable version's variable
// of that field adds, in the same order (a sign of 1 on the torques multiplies exactly), so the
// bits are the same.
__attribute__((target("avx512f"))) void gather_force_rows(ParticleStore& p, const PairList& pairs,
                                                          const PairForces& f) {
  const int* __restrict start = pairs.gather_start.data();
  const int* __restrict pair = pairs.gather_pair.data();
  const auto* __restrict side = pairs.gather_side.data();
  const double* __restrict rows = f.force_rows.data();
  // Lanes: fx, fy, fz, tx, ty, tz, and f_n and f_c, which no one reads of the sums.
  const __m512d sign[2] = {_mm512_set_pd(0, 0, 1, 1, 1, -1, -1, -1),
                           _mm512_set_pd(0, 0, 1, 1, 1, 1, 1, 1)};
  const IndexRange share = thread_share(p.size());
  alignas(64) double sum[8];
  for (std::size_t i = share.begin; i < share.end; ++i) {
    __m512d acc = _mm512_setzero_pd();
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const __m512d row = _mm512_load_pd(rows + kPairRow * static_cast<std::size_t>(pair[e]));
      acc = _mm512_add_pd(acc, _mm512_mul_pd(sign[side[e]], row));
    }
    _mm512_store_pd(sum, acc);
    const double r = p.radius[i];
    p.fx[i] = sum[0];
    p.fy[i] = sum[1];
    p.fz[i] = sum[2];
    p.tx[i] = -r * sum[3];
    p.ty[i] = -r * sum[4];
    p.tz[i] = -r * sum[5];
  }
}

}  // namespace

void gather_pair_forces(ParticleStore& p, const PairList& pairs, const PairForces& f) {
  gather_force_rows(p, pairs, f);
}

void update_wall_candidates(const ParticleStore& p, const PairList& pairs,
                            const std::vector<PlanarWall>& walls,
                            std::vector<WallContacts>& contacts,
                            std::vector<WallCandidates>& candidates) {
  candidates.resize(walls.size());
  const double skin = pairs.skin();
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const PlanarWall& wall = walls[w];
    WallCandidates& list = candidates[w];
    const Vec3 moved = wall.point - list.point;
    const bool fresh = list.list_build == pairs.builds() && list.particle_count == p.size() &&
                       wall.normal.x == list.normal.x && wall.normal.y == list.normal.y &&
                       wall.normal.z == list.normal.z && norm2(moved) < 0.25 * skin * skin;
    if (fresh) continue;
    // Since this build a particle moves less than a skin (skin/2 from where the pair list saw it,
    // which may be skin/2 from here) and the wall less than skin/2: a gap of two skins cannot
    // close before the next build.
    list.particles.clear();
    WallContacts& wc = contacts[w];
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (wall.gap(p.position(i), p.radius[i]) < 2.0 * skin) {
        list.particles.push_back(static_cast<int>(i));
      } else {
        // Out of reach, hence out of contact: no spring, no force (as every contact that opens).
        wc.spring_x[i] = wc.spring_y[i] = wc.spring_z[i] = 0.0;
        wc.force_x[i] = wc.force_y[i] = wc.force_z[i] = 0.0;
      }
    }
    list.point = wall.point;
    list.normal = wall.normal;
    list.list_build = pairs.builds();
    list.particle_count = p.size();
  }
}

namespace {

// Wall candidates a chunk of add_wall_forces_of_laws() takes at a time.
constexpr std::size_t kWallChunk = 64;

// A chunk of one wall's candidates, field by field: what wall_contacts_of_chunk() reads (the
// gap, the particle, its spring) and what it leaves for the particles and the wall's state.
struct WallChunk {
  alignas(64) double h[kWallChunk], r[kWallChunk];
  // The contact's dashpots and the laws' constants at R* = r, m* = m.
  alignas(64) double gamma_n[kWallChunk], gamma_t[kWallChunk];
  alignas(64) double normal_constant[kWallChunk], tangential_constant[kWallChunk];
  alignas(64) double vx[kWallChunk], vy[kWallChunk], vz[kWallChunk];
  alignas(64) double wx[kWallChunk], wy[kWallChunk], wz[kWallChunk];
  alignas(64) double spring_x[kWallChunk], spring_y[kWallChunk], spring_z[kWallChunk];
  alignas(64) double force_x[kWallChunk], force_y[kWallChunk], force_z[kWallChunk];
  alignas(64) double torque_x[kWallChunk], torque_y[kWallChunk], torque_z[kWallChunk];
};

// The wall contacts of the chunk's `count` candidates: the contact law of a pair whose second
// body is the wall, seen from the particle along nw = -normal, with R* = r and m* = m (a wall is
// of the particles' material). Branch-free, as contact_forces_of_chunk(), whose selects and
// expressions it repeats: every candidate runs the arithmetic, and one that does not touch
// selects a spring and a force of +0 and a torque of -0, which leave the particle's sums as they
// were to the bit (x - (+0) and x + (-0) are x for every x, signed zeros included). Touching, each
// value is the expression of the laws' functions (spring_onto_tangent_plane(),
// tangential_force(), contact_dashpots()) term for term.
template <class Normal, class Tangential>
AGGLO_TEMPLATE_CLONES void wall_contacts_of_chunk(WallChunk& __restrict w, std::size_t count,
                                                  const ContactParams& c, Vec3 nw,
                                                  Vec3 wall_velocity, double friction,
                                                  double spring_dt) {
  const double k_n = c.k_n, k_t = c.k_t;
  for (std::size_t k = 0; k < count; ++k) {
    const double h = w.h[k], r = w.r[k];
    const bool touching = h < 0.0;
    const Vec3 v{w.vx[k], w.vy[k], w.vz[k]}, spin{w.wx[k], w.wy[k], w.wz[k]};
    const Vec3 vc = wall_velocity - v - cross(r * spin, nw);
    const double vn = dot(vc, nw);
    const Vec3 vt = vc - vn * nw;
    const double gn = w.gamma_n[k], gt = w.gamma_t[k];
    double root = 0.0;
    if constexpr (Normal::needs_root || Tangential::needs_root)
      root = std::sqrt(pick(touching, -h, 0.0));
    const double fe = Normal::elastic(k_n, w.normal_constant[k], h, root);
    const double kt = Tangential::stiffness(k_t, w.tangential_constant[k], root);
    const double fd = -gn * vn;
    const Vec3 spring =
        advanced_spring({w.spring_x[k], w.spring_y[k], w.spring_z[k]}, nw, spring_dt, vt);
    const Vec3 trial = -(kt * spring + gt * vt);
    const double pressing = fe + fd;
    const double limit = friction * pick(0.0 < pressing, pressing, 0.0);  // std::max(0.0, ...)
    const double magnitude = norm(trial);
    const bool slides = !(magnitude <= limit);
    const Vec3 cut = (limit / magnitude) * trial;
    const Vec3 reset = (-1.0 / kt) * (cut + gt * vt);
    const Vec3 ft{pick(slides, cut.x, trial.x), pick(slides, cut.y, trial.y),
                  pick(slides, cut.z, trial.z)};
    const Vec3 on_wall = pressing * nw + ft;
    const Vec3 torque = -r * cross(nw, ft);
    w.spring_x[k] = pick(touching, pick(slides, reset.x, spring.x), 0.0);
    w.spring_y[k] = pick(touching, pick(slides, reset.y, spring.y), 0.0);
    w.spring_z[k] = pick(touching, pick(slides, reset.z, spring.z), 0.0);
    w.force_x[k] = pick(touching, on_wall.x, 0.0);
    w.force_y[k] = pick(touching, on_wall.y, 0.0);
    w.force_z[k] = pick(touching, on_wall.z, 0.0);
    w.torque_x[k] = pick(touching, torque.x, -0.0);
    w.torque_y[k] = pick(touching, torque.y, -0.0);
    w.torque_z[k] = pick(touching, torque.z, -0.0);
  }
}

template <class Normal, class Tangential>
void add_wall_forces_of_laws(ParticleStore& p, const PairForces& f, std::vector<PlanarWall>& walls,
                             std::vector<WallContacts>& contacts,
                             const std::vector<WallCandidates>& candidates, const ContactParams& c,
                             double spring_dt) {
  const IndexRange share = thread_share(p.size());
  const double* __restrict rows = f.particle_rows.data();
  WallChunk chunk;
  // The last particle's R and 1/m, and its dashpots and constants: a wall's candidates mostly
  // share them (all of them in a granule of one size), and they are a function of R and m alone.
  double last_r = -1.0, last_inv_mass = -1.0;
  double gn = 0.0, gt = 0.0, nc = 0.0, tc = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const PlanarWall& wall = walls[w];
    WallContacts& wc = contacts[w];
    const std::vector<int>& near = candidates[w].particles;
    // Seen from the particle (i), the wall (j) lies along -normal.
    const Vec3 nw = -wall.normal;
    const Vec3 wall_velocity = wall.velocity - wall.frame_velocity;
    // Each thread the candidates in its share of the particles (the list is ascending): a particle
    // that touches two walls (a corner of a box) takes them in wall order from the one thread
    // that also summed its pairs, so no barrier is needed between the walls or before them.
    const auto first = std::lower_bound(near.begin(), near.end(), static_cast<int>(share.begin));
    const auto last = std::lower_bound(first, near.end(), static_cast<int>(share.end));
    const int* const list = near.data() + (first - near.begin());
    const std::size_t total = static_cast<std::size_t>(last - first);
    for (std::size_t from = 0; from < total; from += kWallChunk) {
      const std::size_t count = std::min(total - from, kWallChunk);
      const int* const ids = list + from;
      // From the particles' rows, which the pair kernel made of this step's particles: the
      // fields of a candidate in two cache lines, not eleven.
      for (std::size_t k = 0; k < count; ++k) {
        const double* row = rows + kRow * static_cast<std::size_t>(ids[k]);
        const int i = ids[k];
        const double r = row[3];
        chunk.h[k] = wall.gap({row[0], row[1], row[2]}, r);
        chunk.r[k] = r;
        const double inv_mass = row[7];
        if (!(r == last_r && inv_mass == last_inv_mass)) {
          const Dashpots d = contact_dashpots<Normal, Tangential>(c, r, 1.0 / inv_mass);
          gn = d.normal, gt = d.tangential;
          nc = Normal::constant(c, r), tc = Tangential::constant(c, r);
          last_r = r, last_inv_mass = inv_mass;
        }
        chunk.gamma_n[k] = gn, chunk.gamma_t[k] = gt;
        chunk.normal_constant[k] = nc, chunk.tangential_constant[k] = tc;
        chunk.vx[k] = row[4], chunk.vy[k] = row[5], chunk.vz[k] = row[6];
        chunk.wx[k] = row[8], chunk.wy[k] = row[9], chunk.wz[k] = row[10];
        chunk.spring_x[k] = wc.spring_x[i];
        chunk.spring_y[k] = wc.spring_y[i];
        chunk.spring_z[k] = wc.spring_z[i];
      }
      wall_contacts_of_chunk<Normal, Tangential>(chunk, count, c, nw, wall_velocity, wall.friction,
                                                 spring_dt);
      for (std::size_t k = 0; k < count; ++k) {
        const int i = ids[k];
        wc.spring_x[i] = chunk.spring_x[k];
        wc.spring_y[i] = chunk.spring_y[k];
        wc.spring_z[i] = chunk.spring_z[k];
        wc.force_x[i] = chunk.force_x[k];
        wc.force_y[i] = chunk.force_y[k];
        wc.force_z[i] = chunk.force_z[k];
        p.fx[i] -= chunk.force_x[k];
        p.fy[i] -= chunk.force_y[k];
        p.fz[i] -= chunk.force_z[k];
        p.tx[i] += chunk.torque_x[k];
        p.ty[i] += chunk.torque_y[k];
        p.tz[i] += chunk.torque_z[k];
      }
    }
  }
}

}  // namespace

void add_wall_forces(ParticleStore& p, const PairForces& f, std::vector<PlanarWall>& walls,
                     std::vector<WallContacts>& contacts,
                     const std::vector<WallCandidates>& candidates, const ContactParams& c,
                     double spring_dt) {
  if (f.particle_rows.size() != kRow * p.size())
    throw std::logic_error("add_wall_forces: no particle rows of this step (compute_pair_forces)");
  with_contact_laws(c.normal_law, c.tangential_law,
                    [&]<class Normal, class Tangential>(Normal, Tangential) {
                      add_wall_forces_of_laws<Normal, Tangential>(p, f, walls, contacts, candidates,
                                                                  c, spring_dt);
                    });
}

void sum_wall_forces(std::vector<PlanarWall>& walls, const std::vector<WallContacts>& contacts,
                     const std::vector<WallCandidates>& candidates) {
  // Each wall's total in the blocks of ordered_sum() (reduce.hpp), each summed in particle order:
  // the particles off a list hold zeros, which change no sum, so this is the sum over every
  // particle, bit for bit, for any thread count.
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const WallContacts& wc = contacts[w];
    const std::vector<int>& near = candidates[w].particles;
    Vec3 total, block;
    std::size_t current = 0;
    for (const int particle : near) {
      const std::size_t i = static_cast<std::size_t>(particle);
      if (i / kReduceBlock != current) {
        total += block;
        block = {};
        current = i / kReduceBlock;
      }
      block += Vec3{wc.force_x[i], wc.force_y[i], wc.force_z[i]};
    }
    total += block;
    walls[w].force = total;
  }
}

void add_body_acceleration(ParticleStore& p, Vec3 g) {
  const IndexRange share = thread_share(p.size());
  for (std::size_t i = share.begin; i < share.end; ++i) {
    const double m = 1.0 / p.inv_mass[i];
    p.fx[i] += m * g.x;
    p.fy[i] += m * g.y;
    p.fz[i] += m * g.z;
  }
}

}  // namespace agglo
