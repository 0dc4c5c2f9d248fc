// Coordination measures of a contact network: C, C4*, fractions and the iterative rattler
// criterion, against hand-built graphs and a brute-force peeling of random graphs.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <stdexcept>

#include "coarse/trajectory/contact_network.hpp"

using mm::coarse::coordination_stats;
using mm::coarse::iterative_rattlers;

namespace {
struct Graph {
  std::size_t n = 0;
  std::vector<std::uint32_t> i, j;
  void add(std::uint32_t a, std::uint32_t b) { i.push_back(a); j.push_back(b); }
};

Graph complete(std::size_t n) {
  Graph g;
  g.n = n;
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = a + 1; b < n; ++b) g.add(a, b);
  return g;
}

// Remove every particle below the threshold at once, recount, repeat: the definition itself.
std::vector<char> brute_force_rattlers(const Graph& g, unsigned need) {
  std::vector<char> gone(g.n, 0);
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<unsigned> deg(g.n, 0);
    for (std::size_t c = 0; c < g.i.size(); ++c)
      if (!gone[g.i[c]] && !gone[g.j[c]]) ++deg[g.i[c]], ++deg[g.j[c]];
    for (std::size_t p = 0; p < g.n; ++p)
      if (!gone[p] && deg[p] < need) gone[p] = 1, changed = true;
  }
  return gone;
}
}  // namespace

TEST(ContactNetwork, CompleteGraphOfFiveHasNoRattlersAndAPendantIsOne) {
  Graph g = complete(5);  // every particle has 4 contacts
  g.n = 6;
  g.add(5, 0);  // particle 5 hangs on one contact
  const auto st = coordination_stats(g.n, g.i, g.j);
  EXPECT_EQ(st.contacts, 11u);
  EXPECT_DOUBLE_EQ(st.c, 22.0 / 6.0);
  EXPECT_DOUBLE_EQ(st.c4_star, (5.0 + 4 * 4.0) / 5.0);  // particle 0 has 5 contacts
  EXPECT_DOUBLE_EQ(st.n4_fraction, 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(st.fraction[1], 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(st.fraction[4], 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(st.fraction[5], 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(st.c_rattler_free, 20.0 / 5.0);  // the pendant's contact leaves with it
  EXPECT_DOUBLE_EQ(st.nonrattler_fraction, 5.0 / 6.0);
}

TEST(ContactNetwork, RemovalCascades) {
  // K5 minus one contact: two particles have 3 contacts and go; the other three had 4, are
  // left with 2 each and go in the next round. The simple C4* filter keeps those three.
  Graph g = complete(5);
  g.i.pop_back();
  g.j.pop_back();  // drops the 3-4 contact
  const auto st = coordination_stats(g.n, g.i, g.j);
  EXPECT_DOUBLE_EQ(st.n4_fraction, 3.0 / 5.0);  // the simple filter keeps 0, 1, 2
  EXPECT_DOUBLE_EQ(st.nonrattler_fraction, 0.0);
  EXPECT_DOUBLE_EQ(st.c_rattler_free, 0.0);
}

TEST(ContactNetwork, PeelingEqualsTheDefinitionOnRandomGraphs) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    Graph g;
    g.n = 200;
    std::uniform_int_distribution<std::uint32_t> pick(0, 199);
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    const int m = 200 + 10 * trial;
    while (static_cast<int>(seen.size()) < m) {
      std::uint32_t a = pick(rng), b = pick(rng);
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      if (seen.insert({a, b}).second) g.add(a, b);
    }
    for (int need : {1, 3, 4, 6})
      EXPECT_EQ(iterative_rattlers(g.n, g.i, g.j, need), brute_force_rattlers(g, need))
          << "trial " << trial << " need " << need;
  }
}

TEST(ContactNetwork, EmptyNetworksAndBadIndices) {
  const auto none = coordination_stats(0, {}, {});
  EXPECT_EQ(none.particles, 0u);
  const auto dilute = coordination_stats(10, {}, {});
  EXPECT_DOUBLE_EQ(dilute.fraction[0], 1.0);
  EXPECT_DOUBLE_EQ(dilute.c_rattler_free, 0.0);
  const std::vector<std::uint32_t> i{0}, j{10};
  EXPECT_THROW(coordination_stats(10, i, j), std::out_of_range);
}
