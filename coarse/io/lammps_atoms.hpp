#pragma once
// LAMMPS/LIGGGHTS `dump custom` frames -> Snapshot particles (any column order).
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/read_options.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse::io {

// Positions from x y z, else xu yu zu, else xs ys zs / xsu ysu zsu (scaled, triclinic-aware);
// radius from radius or diameter/2 or options.radius; mass from mass or options.density.
// Particles are sorted by id; ids must be unique.
Snapshot snapshot_from_atoms(const LammpsFrame& frame, const ReadOptions& options);

}  // namespace mm::coarse::io
