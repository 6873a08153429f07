#pragma once
// Sums that give the same bits for any thread count: the range is cut into fixed blocks (not one
// per thread), each block summed in order, and the block sums added in block order.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace agglo {

inline constexpr std::size_t kReduceBlock = 1024;

// Sum of term(i) for i in [0, n). `T` needs T{} as zero and +=.
template <class T, class Term>
T ordered_sum(std::size_t n, Term term) {
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<T> partial(blocks, T{});
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < blocks; ++b) {
    T s{};
    const std::size_t end = std::min(n, (b + 1) * kReduceBlock);
    for (std::size_t i = b * kReduceBlock; i < end; ++i)
      s += term(i);
    partial[b] = s;
  }
  T total{};
  for (const T& s : partial)
    total += s;
  return total;
}

}  // namespace agglo
