#include "coarse/trajectory/contact_network.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace mm::coarse {

std::vector<std::uint32_t> contact_counts(std::size_t n, std::span<const std::uint32_t> i,
                                          std::span<const std::uint32_t> j) {
  if (i.size() != j.size())
    throw std::invalid_argument(fmt::format("contact pairs: {} first but {} second indices", i.size(), j.size()));
  std::vector<std::uint32_t> count(n, 0);
  for (std::size_t c = 0; c < i.size(); ++c) {
    if (i[c] >= n || j[c] >= n)
      throw std::out_of_range(fmt::format("contact {} joins particles {} and {}, but there are {}", c,
                                          i[c], j[c], n));
    ++count[i[c]];
    ++count[j[c]];
  }
  return count;
}

std::vector<char> iterative_rattlers(std::size_t n, std::span<const std::uint32_t> i,
                                     std::span<const std::uint32_t> j, int min_contacts) {
  std::vector<std::uint32_t> degree = contact_counts(n, i, j);
  // Adjacency in CSR form: each contact listed at both its ends.
  std::vector<std::size_t> start(n + 1, 0);
  for (std::size_t p = 0; p < n; ++p) start[p + 1] = start[p] + degree[p];
  std::vector<std::uint32_t> neighbour(start[n]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < i.size(); ++c) {
    neighbour[fill[i[c]]++] = j[c];
    neighbour[fill[j[c]]++] = i[c];
  }
  const auto need = static_cast<std::uint32_t>(min_contacts < 0 ? 0 : min_contacts);
  std::vector<char> removed(n, 0);
  std::vector<std::uint32_t> queue;
  for (std::size_t p = 0; p < n; ++p)
    if (degree[p] < need) {
      removed[p] = 1;
      queue.push_back(static_cast<std::uint32_t>(p));
    }
  // Removing a particle takes one contact from each neighbour still present (a contact to a
  // particle removed earlier was already taken when that one left).
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t p = queue[head];
    for (std::size_t e = start[p]; e < start[p + 1]; ++e) {
      const std::uint32_t q = neighbour[e];
      if (removed[q]) continue;
      if (--degree[q] < need) {
        removed[q] = 1;
        queue.push_back(q);
      }
    }
  }
  return removed;
}

CoordinationStats count_statistics(std::span<const std::uint32_t> count, std::size_t contacts) {
  CoordinationStats s;
  s.particles = count.size();
  s.contacts = contacts;
  if (count.empty()) return s;
  std::size_t m4 = 0, n4 = 0;
  std::array<std::size_t, 7> by_count{};
  for (std::uint32_t k : count) {
    ++by_count[k >= 6 ? 6 : k];
    if (k >= 4) {
      m4 += k;
      ++n4;
    }
  }
  const auto N = static_cast<double>(count.size());
  for (int k = 0; k < 7; ++k) s.fraction[k] = static_cast<double>(by_count[k]) / N;
  s.c = 2.0 * static_cast<double>(contacts) / N;
  s.c4_star = n4 ? static_cast<double>(m4) / static_cast<double>(n4) : 0.0;
  s.n4_fraction = static_cast<double>(n4) / N;
  return s;
}

CoordinationStats coordination_stats(std::size_t n, std::span<const std::uint32_t> i,
                                     std::span<const std::uint32_t> j, int min_contacts) {
  if (n == 0) {
    CoordinationStats s;
    s.contacts = i.size();
    return s;
  }
  CoordinationStats s = count_statistics(contact_counts(n, i, j), i.size());
  const std::vector<char> rattler = iterative_rattlers(n, i, j, min_contacts);
  std::size_t kept = 0, kept_contacts = 0;
  for (std::size_t p = 0; p < n; ++p) kept += rattler[p] ? 0 : 1;
  for (std::size_t c = 0; c < i.size(); ++c) kept_contacts += (rattler[i[c]] || rattler[j[c]]) ? 0 : 1;
  s.c_rattler_free = kept ? 2.0 * static_cast<double>(kept_contacts) / static_cast<double>(kept) : 0.0;
  s.nonrattler_fraction = static_cast<double>(kept) / static_cast<double>(n);
  return s;
}

}  // namespace mm::coarse
