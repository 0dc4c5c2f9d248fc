#pragma once
// The engine's state as the common trajectory model (coarse/snapshot.hpp), for the H5MD writer.
#include <vector>

#include "coarse/snapshot.hpp"
#include "sim/engine/contact_forces.hpp"
#include "sim/engine/system.hpp"

namespace mm::sim {

coarse::Snapshot export_snapshot(const System& s, const std::vector<ContactRecord>* contacts,
                                 bool velocities);

}  // namespace mm::sim
