#pragma once
// What each particle and each contact of a snapshot deposits onto the grid (the "charges" of the
// coarse-graining), resolved once per snapshot so both the direct and the FFT path use the same.
#include <array>
#include <string>
#include <vector>

#include "coarse/fields/field_grid.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse {

// Rattlers (particles with fewer than min_contacts contacts) for the fabric/coordination fields:
// none: every particle and contact counts; once: drop rattlers and their contacts one time (the
// paper's C4*); iterative: repeat until no remaining particle has fewer than min_contacts.
enum class RattlerMode { none, once, iterative };
RattlerMode parse_rattler_mode(const std::string& name);

struct ContactStatistics {
  std::size_t particles = 0, contacts = 0;
  double coordination = 0.0;          // C = 2 (contacts) / particles
  std::size_t particles_4 = 0;        // N4: particles with >= 4 contacts
  double coordination_4 = 0.0;        // C4* = M4 / N4, M4 = sum of their contact counts
  std::size_t kept_particles = 0;     // after the chosen rattler removal
  std::size_t kept_contacts = 0;
};

struct CgSources {
  Box box;
  std::vector<Vec3> position;  // wrapped into the box
  std::vector<std::array<double, field_sums::particle_count>> particle;
  std::vector<Vec3> segment_start;  // x_j (wrapped)
  std::vector<Vec3> segment;        // l = x_i - x_j, minimum image
  std::vector<std::array<double, 9>> contact;  // f (x) l, row-major
  ContactStatistics stats;
  double mean_radius = 0.0;
};

// Validates the snapshot (orthogonal periodic box, finite data, known contact ids, |l| below half
// a box length) and builds the charges; errors name snapshot.source.
CgSources make_cg_sources(const Snapshot& snapshot, RattlerMode rattlers = RattlerMode::none,
                          int min_contacts = 4);

// Gives particle k the charge V_cell,k (its power-cell volume, from coarse/voronoi): the grid then
// carries sum V_cell phi, and nu_voronoi = (sum V_p phi)/(sum V_cell phi) is the Voronoi-based local
// volume fraction field (its box average is exactly the global nu, since the cells tile the box).
void set_cell_volumes(CgSources& sources, const std::vector<double>& cell_volume);

}  // namespace mm::coarse
