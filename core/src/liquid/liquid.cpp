#include "agglo/liquid/liquid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "agglo/base/errors.hpp"
#include "agglo/base/reduce.hpp"
#include "agglo/base/vector_clones.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/measures/measure.hpp"

namespace agglo {

namespace {

// The pair list reaches this much beyond the longest h_max in use, so that a slowly growing h_max
// does not rebuild the list every step.
constexpr double kRangeMargin = 1.25;

// The fixed point on any ascending sequence of m gaps, gap(k) the k-th (from 0).
template <class Gap>
std::size_t bond_count(std::size_t m, Gap gap, double total_volume, double contact_angle) {
  if (!(total_volume > 0.0) || m == 0) return 0;
  // N (g_N / (1 + theta/2))^3 < V_L holds for N = 1..N1 and fails beyond: g_N rises with N.
  const auto holds = [&](std::size_t n) {
    return below_rupture_distance(gap(n - 1), total_volume / static_cast<double>(n), contact_angle);
  };
  std::size_t lo = 0, hi = m;  // the largest n with holds(n) lies in [lo, hi]
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo + 1) / 2;
    if (holds(mid))
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

// The pairs below and above the window [lo, hi] (lo <= hi); the rest, a NaN gap among them, are
// in it. A branch-free pass of its own, so that it vectorises: a branch on gap < lo would be
// mispredicted at every tenth pair or so (most listed pairs are bonds, below the window).
struct WindowCounts {
  std::size_t below = 0, above = 0;
};
AGGLO_VECTOR_CLONES WindowCounts count_window(const double* __restrict gap, std::size_t m,
                                              double lo, double hi) {
  std::int64_t below = 0, above = 0;
  for (std::size_t q = 0; q < m; ++q) {
    below += gap[q] < lo;
    above += gap[q] > hi;
  }
  return {static_cast<std::size_t>(below), static_cast<std::size_t>(above)};
}

// The pairs of [begin, end) in the window [lo, hi] (neither below nor above it), in index order,
// written from `out` on. The window is a narrow band of gaps (2 % of the rupture distance): most
// runs of eight pairs have none in it. Each run is first tested as a vector, and only a run with a
// pair in the window is collected one pair at a time: a scalar test of every pair took five times
// as long as count_window(). (Without `omp simd` GCC unrolls a run's eight tests into scalar
// ones.)
constexpr std::size_t kWindowRun = 8;
AGGLO_VECTOR_CLONES void collect_window(const double* __restrict gap, std::size_t begin,
                                        std::size_t end, double lo, double hi, WindowPair* out) {
  // The two tests added, not chained: one branch a pair, the rare one.
  const auto inside = [&](std::size_t q) {
    return static_cast<int>(!(gap[q] < lo)) + static_cast<int>(!(gap[q] > hi)) == 2;
  };
  std::size_t q = begin;
  for (; q + kWindowRun <= end; q += kWindowRun) {
    int hits = 0;
#pragma omp simd reduction(| : hits)
    for (std::size_t k = 0; k < kWindowRun; ++k)
      hits |= static_cast<int>(!(gap[q + k] < lo)) & static_cast<int>(!(gap[q + k] > hi));
    if (hits == 0) continue;
    for (std::size_t k = q; k < q + kWindowRun; ++k)
      if (inside(k)) *out++ = {gap[k], static_cast<int>(k)};
  }
  for (; q < end; ++q)
    if (inside(q)) *out++ = {gap[q], static_cast<int>(q)};
}

// Pairs per block of the uniform rule's threaded passes: fixed, so that what each block does does
// not depend on the thread count.
constexpr std::size_t kUniformBlock = 4096;

// The bonds formed and broken by handing out V_b anew.
struct BondChanges {
  std::int64_t formed = 0, broken = 0;
};

// The uniform rule's V_b for pairs [begin, end): `volume` on the first N pairs in (gap, index)
// order, those up to (last_gap, last), and 0 on the rest. A function of its own, so that it has
// its vector clones (the OpenMP loop around it would be built for the baseline only).
AGGLO_VECTOR_CLONES BondChanges hand_out_volume(const double* __restrict gap, double* __restrict v,
                                                std::size_t begin, std::size_t end, double last_gap,
                                                std::int64_t last, double volume) {
  std::int64_t formed = 0, broken = 0;
  for (std::size_t q = begin; q < end; ++q) {
    const bool bonded =
        (gap[q] < last_gap) | ((gap[q] == last_gap) & (static_cast<std::int64_t>(q) <= last));
    formed += bonded & (v[q] == 0.0);
    broken += !bonded & (v[q] > 0.0);
    v[q] = bonded ? volume : 0.0;
  }
  return {formed, broken};
}

// (gap, pair index) order: the uniform rule's order of the pairs.
bool before(const WindowPair& a, const WindowPair& b) {
  return a.gap < b.gap || (a.gap == b.gap && a.index < b.index);
}

}  // namespace

UniformBonds select_uniform_bonds(const AlignedVector<double>& gaps, double total_volume,
                                  double contact_angle, double centre, double width,
                                  std::vector<WindowPair>& window) {
  const std::size_t m = gaps.size();
  if (!(total_volume > 0.0) || m == 0) return {};
  const double* gap = gaps.data();
  const auto holds = [&](std::size_t n, double nth_gap) {
    return below_rupture_distance(nth_gap, total_volume / static_cast<double>(n), contact_angle);
  };
  for (int widening = 0;; ++widening) {
    // After a few widenings (a jump of the threshold), the window is every pair.
    const bool everything = !(width < INFINITY) || widening >= 6;
    const double lo = everything ? -INFINITY : centre - width;
    const double hi = everything ? INFINITY : centre + width;
    // Counted, then collected, block by block on the team: each block's pairs in the window go
    // after the earlier blocks' (the order does not matter, the window is sorted next).
    const std::size_t blocks = (m + kUniformBlock - 1) / kUniformBlock;
    std::vector<WindowCounts> counts(blocks);
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t begin = b * kUniformBlock, end = std::min(m, begin + kUniformBlock);
      counts[b] = count_window(gap + begin, end - begin, lo, hi);
    }
    std::vector<std::size_t> offset(blocks);
    std::size_t below = 0, above = 0, inside = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t size = std::min(m, (b + 1) * kUniformBlock) - b * kUniformBlock;
      offset[b] = inside;
      // Below and above exclude each other (lo <= hi): the rest are in the window.
      inside += size - counts[b].below - counts[b].above;
      below += counts[b].below;
      above += counts[b].above;
    }
    window.resize(inside);
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t begin = b * kUniformBlock, end = std::min(m, begin + kUniformBlock);
      collect_window(gap, begin, end, lo, hi, window.data() + offset[b]);
    }
    std::sort(window.begin(), window.end(),
              [](const WindowPair& a, const WindowPair& b) { return before(a, b); });
    // The rule holds for the first N pairs and fails beyond; N lies in the window when it holds
    // for all the pairs below it and fails for the first above it. The rule holds the more
    // easily the smaller the gap, so the window's edges decide both: below every gap is < lo,
    // above every gap is > hi. When an edge cannot decide, the window widens.
    const bool too_high = below > 0 && !holds(below, lo);
    const bool too_low = above > 0 && holds(below + inside + 1, hi);
    if (too_high || too_low) {
      width *= 4.0;
      continue;
    }
    std::size_t lo_n = below, hi_n = below + inside;  // the largest n that holds is in here
    while (lo_n < hi_n) {
      const std::size_t mid = lo_n + (hi_n - lo_n + 1) / 2;
      if (holds(mid, window[mid - below - 1].gap))
        lo_n = mid;
      else
        hi_n = mid - 1;
    }
    UniformBonds result;
    result.count = lo_n;
    if (lo_n > below) {
      result.last = window[lo_n - below - 1].index;
    } else if (below > 0) {
      // The last of the pairs below the window: the highest index at their largest gap.
      double largest = -INFINITY;
      for (std::size_t q = 0; q < m; ++q)
        if (gap[q] < lo && gap[q] >= largest) {
          largest = gap[q];
          result.last = static_cast<int>(q);
        }
    }
    return result;
  }
}

std::size_t uniform_bond_count(const std::vector<double>& gaps, double total_volume,
                               double contact_angle) {
  return bond_count(
      gaps.size(), [&](std::size_t k) { return gaps[k]; }, total_volume, contact_angle);
}

double liquid_volume_for_rupture_distance(Simulation& sim, double distance, double contact_angle) {
  if (!(distance > 0.0)) throw InputError("liquid: the debonding distance must be > 0");
  if (sim.pairs().range() < kRangeMargin * distance)
    sim.set_interaction_range(kRangeMargin * distance);
  const AlignedVector<double>& gap = sim.pair_forces().gap;
  const std::size_t bonds = ordered_sum<std::size_t>(
      gap.size(), [&](std::size_t p) -> std::size_t { return gap[p] < distance; });
  const double g = distance / (1.0 + 0.5 * contact_angle);
  return static_cast<double>(bonds) * g * g * g;
}

PendularCheck pendular_check(const Simulation& sim) {
  const AlignedVector<double>& v = sim.pair_state().bond_volume;
  const PairList& pairs = sim.pairs();
  const AlignedVector<double>& radius = sim.particles().radius;
  PendularCheck c;
  std::size_t pendular = 0;
  for (std::size_t p = 0; p < v.size(); ++p) {
    if (!(v[p] > 0.0)) continue;
    const double r = std::min(radius[pairs.first[p]], radius[pairs.second[p]]);
    const double x = v[p] / (r * r * r);
    ++c.bonds;
    pendular += x <= kPendularVolumeLimit;
    c.largest = std::max(c.largest, x);
  }
  c.pendular_fraction =
      c.bonds > 0 ? static_cast<double>(pendular) / static_cast<double>(c.bonds) : 1.0;
  return c;
}

LiquidBonds::LiquidBonds(LiquidParams params) : params_(params) {
  if (!(params.total_volume >= 0.0))
    throw InputError("liquid: the total liquid volume must be >= 0");
  if (params.update_every < 1) throw InputError("liquid.update_every must be >= 1");
}

RangeRequest LiquidBonds::activate(Simulation& sim) {
  // Called again after a widening: each setting below is the same on every call, and the update
  // has changed nothing before it asks.
  free_.assign(sim.particles().size(), 0.0);
  formed_ = broken_ = 0;
  window_width_ = INFINITY;
  const RangeRequest request = update_uniform(sim);
  if (request.decide_again) return request;
  formed_ = 0;  // the bonds made at activation are the starting set, not "formed"
  audit(sim);
  return request;
}

RangeRequest LiquidBonds::after_forces(Simulation& sim) {
  if (!continuing_) {
    ++updates_;
    if (updates_ % static_cast<std::uint64_t>(params_.update_every) != 0) return {};
  }
  const RangeRequest request =
      params_.mode == LiquidMode::uniform ? update_uniform(sim) : update_local(sim);
  continuing_ = request.decide_again;
  return request;
}

void LiquidBonds::keep_as_films(const ParticleStore& particles,
                                const std::vector<PairState::CarryReport::LostBond>& lost) {
  for (const auto& b : lost) {
    const double ri = particles.radius[b.first], rj = particles.radius[b.second];
    const double share = b.volume * ri / (ri + rj);
    free_[b.first] += share;
    free_[b.second] += b.volume - share;
  }
}

double LiquidBonds::range_short_of(const Simulation& sim, double largest_bond) const {
  if (!(largest_bond > 0.0)) return 0.0;
  const double needed = rupture_distance(params_.contact_angle, largest_bond);
  return needed <= sim.pairs().range() ? 0.0 : kRangeMargin * needed;
}

RangeRequest LiquidBonds::update_uniform(Simulation& sim) {
  const AlignedVector<double>& gap = sim.pair_forces().gap;
  // The threshold moves little from one step to the next: only the pairs near the last one
  // are sorted (the window widens by itself when that is not enough). The selection is exact,
  // so the window changes the speed, never the bonds.
  const UniformBonds chosen = select_uniform_bonds(gap, params_.total_volume, params_.contact_angle,
                                                   window_centre_, window_width_, window_);
  const std::size_t bonds = chosen.count;
  const double volume = params_.total_volume / static_cast<double>(std::max<std::size_t>(bonds, 1));
  // Pairs beyond the list's range are not all listed: decide only once h_max is within it.
  if (const double range = range_short_of(sim, volume); range > 0.0) {
    widened_ = true;
    return {range, true};
  }
  // A widening sized on an estimate of N is set again from the exact N, so the range (and with
  // it every later decision) depends on the state alone, not on when the list was built: a
  // resumed run widens exactly as the uninterrupted one.
  const double canonical = kRangeMargin * rupture_distance(params_.contact_angle, volume);
  if (widened_ && canonical != sim.pairs().range()) return {canonical, true};
  widened_ = false;

  AlignedVector<double>& v = sim.pair_state().bond_volume;
  const std::size_t m = v.size();
  const double last_gap = bonds > 0 ? gap[chosen.last] : -INFINITY;
  const int last = chosen.last;
  std::int64_t formed = 0, broken = 0;
  const std::size_t blocks = (m + kUniformBlock - 1) / kUniformBlock;
#pragma omp parallel for schedule(static) reduction(+ : formed, broken)
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t begin = b * kUniformBlock, end = std::min(m, begin + kUniformBlock);
    const BondChanges changes =
        hand_out_volume(gap.data(), v.data(), begin, end, last_gap, last, volume);
    formed += changes.formed;
    broken += changes.broken;
  }
  formed_ += static_cast<std::uint64_t>(formed);
  broken_ += static_cast<std::uint64_t>(broken);
  if (bonds > 0) {
    window_centre_ = last_gap;
    window_width_ = 0.02 * rupture_distance(params_.contact_angle, volume);
  } else {
    window_width_ = INFINITY;
  }
  // With no pair close enough the liquid stays on the particles as films.
  const double film =
      bonds == 0 && !free_.empty() ? params_.total_volume / static_cast<double>(free_.size()) : 0.0;
  std::fill(free_.begin(), free_.end(), film);
  return {};
}

RangeRequest LiquidBonds::update_local(Simulation& sim) {
  const PairList& pairs = sim.pairs();
  const AlignedVector<double>& gap = sim.pair_forces().gap;
  const AlignedVector<double>& radius = sim.particles().radius;
  AlignedVector<double>& v = sim.pair_state().bond_volume;
  const std::size_t m = pairs.size();

  // Ruptures: every bond past its h_max breaks at once, then the volumes are handed out in pair
  // order (= key order), so the result does not depend on threads.
  std::vector<std::pair<int, double>> ruptured;
  for (std::size_t p = 0; p < m; ++p)
    if (v[p] > 0.0 && !within_rupture_distance(gap[p], v[p], params_.contact_angle))
      ruptured.emplace_back(static_cast<int>(p), v[p]);
  for (const auto& [p, volume] : ruptured)
    v[p] = 0.0;
  broken_ += ruptured.size();

  // A share goes equally to the particle's remaining bonds, the last taking the remainder so the
  // split adds up exactly; with no bond left it stays on the particle as free liquid.
  const auto give = [&](int i, double share) {
    int remaining = 0;
    for (int e = pairs.gather_start[i]; e < pairs.gather_start[i + 1]; ++e)
      remaining += v[pairs.gather_pair[e]] > 0.0;
    if (remaining == 0) {
      free_[i] += share;
      return;
    }
    const double each = share / remaining;
    double given = 0.0;
    int seen = 0;
    for (int e = pairs.gather_start[i]; e < pairs.gather_start[i + 1]; ++e) {
      const int q = pairs.gather_pair[e];
      if (!(v[q] > 0.0)) continue;
      const double part = ++seen == remaining ? share - given : each;
      v[q] += part;
      given += part;
    }
  };
  for (const auto& [p, volume] : ruptured) {
    const int i = pairs.first[p], j = pairs.second[p];
    const double share_i = volume * radius[i] / (radius[i] + radius[j]);
    give(i, share_i);
    give(j, volume - share_i);
  }

  // Formation: two particles that touch take the free liquid of both, if they hold any.
  double largest = 0.0;
  for (std::size_t p = 0; p < m; ++p) {
    if (v[p] == 0.0 && gap[p] <= 0.0) {
      const int i = pairs.first[p], j = pairs.second[p];
      const double volume = free_[i] + free_[j];
      if (volume > 0.0) {
        v[p] = volume;
        free_[i] = free_[j] = 0.0;
        ++formed_;
      }
    }
    largest = std::max(largest, v[p]);
  }
  // The bonds are decided: a widening only makes the next step's list reach the largest h_max.
  return {range_short_of(sim, largest), false};
}

double LiquidBonds::liquid_total(const Simulation& sim) const {
  const AlignedVector<double>& v = sim.pair_state().bond_volume;
  return ordered_sum<double>(v.size(), [&](std::size_t p) { return v[p]; }) +
         ordered_sum<double>(free_.size(), [&](std::size_t i) { return free_[i]; });
}

double LiquidBonds::audit(const Simulation& sim) {
  const double total = liquid_total(sim);
  const double scale = params_.total_volume > 0.0 ? params_.total_volume : 1.0;
  const double error = std::abs(total - params_.total_volume) / scale;
  max_audit_error_ = std::max(max_audit_error_, std::isfinite(error) ? error : INFINITY);
  return error;
}

LiquidCounters LiquidBonds::counters(const Simulation& sim) const {
  LiquidCounters c;
  const AlignedVector<double>& v = sim.pair_state().bond_volume;
  const AlignedVector<double>& gap = sim.pair_forces().gap;
  c.bonds =
      ordered_sum<std::size_t>(v.size(), [&](std::size_t p) -> std::size_t { return v[p] > 0.0; });
  c.contacts = ordered_sum<std::size_t>(gap.size(),
                                        [&](std::size_t p) -> std::size_t { return gap[p] < 0.0; });
  c.formed = formed_;
  c.broken = broken_;
  const double n = static_cast<double>(std::max<std::size_t>(sim.particles().size(), 1));
  c.wet_coordination = 2.0 * static_cast<double>(c.bonds) / n;
  const PairList& pairs = sim.pairs();
  c.wet_coordination_without_rattlers =
      coordination(sim.particles().size(), v.size(), pairs.first, pairs.second, [&](std::size_t p) {
        return v[p] > 0.0;
      }).without_rattlers;
  c.contact_coordination = 2.0 * static_cast<double>(c.contacts) / n;
  return c;
}

double LiquidBonds::longest_rupture_distance(const Simulation& sim) const {
  const AlignedVector<double>& v = sim.pair_state().bond_volume;
  double largest = 0.0;
  for (double x : v)
    largest = std::max(largest, x);
  return largest > 0.0 ? rupture_distance(params_.contact_angle, largest) : 0.0;
}

}  // namespace agglo
