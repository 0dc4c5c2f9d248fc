#pragma once
// Verlet half list (pairs i < j) built from a cell list, with the per-contact history stored beside
// it: entry k of the list owns delta_max[k] and the tangential spring xi[k]. At a rebuild the
// history moves to the new list by a merge of the sorted neighbour rows: no hashing, ever.
//
// The list stays valid while the box deforms affinely: a pair left out at the rebuild had distance
// >= a_i + a_j + skin; after an affine scaling s = L/L_ref and non-affine displacements up to d_max
// each, its distance is >= (a_i + a_j + skin) s - 2 d_max, which must stay >= a_i + a_j.

#include <cstdint>
#include <omp.h>
#include <utility>
#include <vector>

#include "sim/engine/particles.hpp"
#include "sim/engine/periodic_cube.hpp"

namespace mm::sim {

// Below this many particles the engine's loops stay serial: OpenMP's start-up and the reduction
// of per-thread force arrays cost more than they save (neighbour build, force loop and
// integrator alike; the force loop has one more threshold, contact_forces.hpp).
inline constexpr std::size_t kThreadedParticles = 2000;
// OpenMP's threads for `particles` particles: all of them from kThreadedParticles, else 1.
int threads_for_particles(std::size_t particles);
// Inside a parallel region: the calling thread's equal share [begin, end) of n consecutive
// items (rows, particles), by its number in the team OpenMP gave.
std::pair<std::size_t, std::size_t> this_threads_share(std::size_t n);
// The same for the rows of a CSR list (`start`: rows + 1 row starts), cut for equal shares of
// its entries: the first rows are longer (pairs across the periodic boundary are theirs).
std::pair<std::size_t, std::size_t> this_threads_entries(const std::vector<std::uint32_t>& start);
// body(begin, end, t) on each of `threads` threads (one: no region) for its own particles: the
// rows of `rows` (a list's row starts) for equal shares of its entries, as the force loop and
// the drift cut them while ThreadSplit does not balance (from kBalancedParticles it moves their
// cut to the threads' measured speeds), or equal shares of n without a list of n rows. A thread that read the
// others' particles would pull their lines across the vCPUs, and they would pull them back at
// the next drift: with the vCPUs apart that cost more than the loop (twenty-third round).
template <class Body>
void on_own_particles(std::size_t n, int threads, const std::vector<std::uint32_t>& rows, Body body) {
  const bool by_rows = rows.size() == n + 1;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const auto [begin, end] = by_rows ? this_threads_entries(rows) : this_threads_share(n);
    body(begin, end, omp_get_thread_num());
  }
}

// Where rows of a CSR list (`start`: rows + 1 row starts) are cut for a share of its entries:
// the first row whose entries before it reach `fraction` of all (the row count if none). The
// force loop's threads, the integrator's and the spatial sort's parts all cut here.
std::size_t first_row_at_share(const std::vector<std::uint32_t>& start, double fraction);

class NeighborList {
 public:
  // skin: extra distance beyond contact; with_spring: keep tangential springs in the history.
  // candidate_skin > skin: the list is filtered from a wider candidate list (skin candidate_skin),
  // which only is built from cells, and only when some particle has moved too far for it since
  // (a two-level Verlet list): the list keeps few entries beyond its contacts, and most of its
  // rebuilds are a filter, not a cell search. The list holds the same pairs either way.
  void configure(double skin, bool with_spring, double candidate_skin = 0.0) {
    skin_ = skin;
    with_spring_ = with_spring;
    candidate_skin_ = candidate_skin;
    candidates_valid_ = false;
  }
  void build(const Particles& p, const PeriodicCube& box);
  // On: build() runs on one thread whatever N (System's ThreadChoice found threads slower). The
  // list is the same either way.
  void set_one_thread(bool on) { one_thread_ = on; }
  // Whether the list still holds, particle by particle, for the loop that moves the particles
  // and checks them in the same pass (System::advance_positions).
  struct DisplacementCheck {
    const double *x_ref, *y_ref, *z_ref;  // positions at the build / L_build
    double L, half, allowed2;
    bool rebuild_anyway;  // no list yet, or the box shrank by more than the skin allows
    bool too_far(std::size_t i, double x, double y, double z) const {
      const double dx = minimum_image(x - x_ref[i] * L, L, half);
      const double dy = minimum_image(y - y_ref[i] * L, L, half);
      const double dz = minimum_image(z - z_ref[i] * L, L, half);
      return !(dx * dx + dy * dy + dz * dz <= allowed2);  // also NaN: the build reports it
    }
  };
  DisplacementCheck displacement_check(std::size_t particles, const PeriodicCube& box) const;
  // The particles were renumbered (order[new] = old): the list keeps only its entries that carry
  // history, in the new numbering, so that the next build() hands that history on. Call build()
  // next; the list is not valid for the force loop in between.
  void renumber(const std::vector<std::uint32_t>& order);

  std::size_t rows() const { return start.empty() ? 0 : start.size() - 1; }
  // First row of part `part` of `parts` that share the entries about equally (rows() for the
  // last): how the force loop splits the rows over threads, and the integrator the particles.
  std::size_t row_split(std::size_t part, std::size_t parts) const;
  std::size_t builds() const { return builds_; }
  std::size_t cell_builds() const { return cell_builds_; }  // builds that searched the cells
  // Changes whenever the entries may have changed (build, renumber, a restore, mark_changed),
  // to a value no list has had (a copy shares it until one of them changes): what the force
  // loop derives from the entries and the thread split (thread_split.hpp) is kept until then.
  std::uint64_t revision() const { return revision_; }
  // For code that edits `start` or `j` by hand.
  void mark_changed();
  double skin() const { return skin_; }

  // CSR rows: neighbours of i are j[start[i] .. start[i+1]), sorted, all > i.
  std::vector<std::uint32_t> start, j;
  // History, one entry per list entry; zero means "not in contact".
  std::vector<double> delta_max, xi_x, xi_y, xi_z;
  std::vector<std::uint8_t> sliding;  // Coulomb state of frictional contacts

 private:
  friend class CheckpointAccess;  // sim/engine/checkpoint.cpp saves and restores the list

  // All pairs closer than a_i + a_j + skin, from the cells, into rows (row_start, row_j).
  void collect_candidates(const Particles& p, const PeriodicCube& box, double skin,
                          std::vector<std::uint32_t>& row_start, std::vector<std::uint32_t>& row_j);
  void bin_into_cells(const Particles& p, int nc, double L);
  void collect_rows(const Particles& p, const PeriodicCube& box, int nc, double skin, std::size_t begin,
                    std::size_t end, std::vector<std::uint32_t>& out, std::uint32_t* counts);
  // How far each particle may move from (x, y, z)_ref L since a build at box length `built` of
  // the pairs within a_i + a_j + built_skin, for those to hold every pair within a_i + a_j +
  // kept_skin (rebuild_anyway: not even standing still, after the box shrank).
  DisplacementCheck check_since(const std::vector<double>& x_ref, const std::vector<double>& y_ref,
                                const std::vector<double>& z_ref, double built, double built_skin, double kept_skin,
                                const PeriodicCube& box) const;
  // Whether every particle is still close enough to where it was at the candidates' build for
  // them to hold all pairs within skin_.
  bool candidates_hold(const Particles& p, const PeriodicCube& box, int threads) const;
  // The list's rows from the candidates' rows: the cell search's test, in its arithmetic.
  void filter_candidates(const Particles& p, const PeriodicCube& box);
  void transfer_history();

  double skin_ = 0.3;
  bool with_spring_ = true;
  std::size_t builds_ = 0, cell_builds_ = 0;
  double candidate_skin_ = 0.0;  // two-level list when > skin_
  bool candidates_valid_ = false;
  double candidates_length_ = 0.0;  // box length at the candidates' build
  std::vector<std::uint32_t> candidate_start_, candidate_j_;
  std::vector<double> candidate_x_ref_, candidate_y_ref_, candidate_z_ref_;  // positions / L then
  std::uint64_t revision_ = 0;
  double length_at_build_ = 0.0, max_radius_ = 0.0;
  std::vector<double> x_ref_, y_ref_, z_ref_;  // positions at the build, scaled by 1/L
  // previous list, kept for the history transfer
  std::vector<std::uint32_t> old_start_, old_j_;
  std::vector<double> old_delta_max_, old_xi_x_, old_xi_y_, old_xi_z_;
  std::vector<std::uint8_t> old_sliding_;
  // cell list of the last build: cells' members in sequence (counting sort), with their data
  std::vector<std::uint32_t> cell_start_, cell_fill_, cell_of_, binned_index_;
  std::vector<int> cell_xyz_;
  std::vector<double> binned_x_, binned_y_, binned_z_, binned_radius_;
  std::vector<std::vector<std::uint32_t>> thread_rows_;  // each thread's rows at a build
  bool one_thread_ = false;
};

}  // namespace mm::sim
