#pragma once
// Test helper: a random polydisperse packing (random_packing, frictional particles) of `count`
// particles at volume fraction nu, overlaps and all, for tests of the neighbour search.
#include <cstddef>

#include "sim/engine/initial_packing.hpp"

namespace mm::sim::test {

inline InitialState random_state(std::size_t count, double nu, unsigned seed) {
  ParticleSpec spec;
  spec.count = count;
  spec.initial_volume_fraction = nu;
  spec.seed = seed;
  return random_packing(spec, true);
}

}  // namespace mm::sim::test
