#pragma once
// Coordination of a contact network given as pairs of particle indices (0..n-1): the paper's
// C = M/N and C4* = M4/N4 (particles with at least 4 contacts and their contact ends), the
// fractions of particles by contact count, and the rattler-corrected coordination of Goncu,
// Duran & Luding (2010): particles with fewer than `min_contacts` contacts are removed together
// with their contacts, again and again, until every particle left has at least `min_contacts`
// (the k-core of the contact graph). A rattler's contact with a mechanically stable particle
// is removed with it, so the stable particle may become a rattler in the next round.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mm::coarse {

struct CoordinationStats {
  std::size_t particles = 0, contacts = 0;
  double c = 0.0;                    // 2 contacts / N
  double c4_star = 0.0;              // M4/N4 over particles with >= 4 contacts (0 when none)
  double n4_fraction = 0.0;          // N4/N
  double c_rattler_free = 0.0;       // 2 contacts / particles left in the k-core (0 when empty)
  double nonrattler_fraction = 0.0;  // particles left in the k-core / N
  std::array<double, 7> fraction{};  // particles with 0, 1, ..., 5, >= 6 contacts / N
};

// Contacts per particle; throws std::out_of_range for an index >= n.
std::vector<std::uint32_t> contact_counts(std::size_t n, std::span<const std::uint32_t> i,
                                          std::span<const std::uint32_t> j);

// true for the particles removed by the iterative rattler criterion (k-core peeling, O(n + m)).
std::vector<char> iterative_rattlers(std::size_t n, std::span<const std::uint32_t> i,
                                     std::span<const std::uint32_t> j, int min_contacts = 4);

// C, C4*, N4/N and the fractions from per-particle contact counts alone (the rattler-corrected
// fields stay 0: they need the pairs).
CoordinationStats count_statistics(std::span<const std::uint32_t> count, std::size_t contacts);

CoordinationStats coordination_stats(std::size_t n, std::span<const std::uint32_t> i,
                                     std::span<const std::uint32_t> j, int min_contacts = 4);

}  // namespace mm::coarse
