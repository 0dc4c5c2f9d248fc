#pragma once
// Initial states: a seeded random packing (paper Sect. 3: random, with small overlaps), or a
// LAMMPS data file (atom_style sphere, as peers/lammps/make_init.in writes).
#include <string>

#include "sim/engine/particles.hpp"
#include "sim/scene/scene.hpp"

namespace mm::sim {

struct InitialState {
  Particles particles;
  double box_length = 0.0;
};

// Radii uniform in [radius_min, radius_max]; positions uniform in the cube whose size gives the
// requested volume fraction. Like LAMMPS `create_atoms random`, overlaps are allowed (they form
// the clusters the paper reports at high cohesion); reproducible from the seed.
InitialState random_packing(const ParticleSpec& spec, bool rotation);

// Reads `id type diameter density x y z` atoms of a cubic periodic LAMMPS data file.
InitialState read_lammps_data(const std::string& path, bool rotation);

// The last frame of one of our trajectories (H5MD): positions, radii, masses, velocities.
InitialState read_trajectory_state(const std::string& path, bool rotation);

// Either of the above, chosen by the file's content.
InitialState read_initial_state(const std::string& path, bool rotation);

// n^3 copies of a periodic state in a box n times as long (LAMMPS `replicate n n n`): copy
// (a, b, c) is shifted by (a, b, c) L and keeps the velocities and spins; ids are id + copy *
// (span of the ids), so they stay unique. The copies meet across the old box faces exactly as the
// state met its own periodic images, so the packing and its contacts are the same per particle.
InitialState replicate(const InitialState& state, std::int64_t n);

}  // namespace mm::sim
