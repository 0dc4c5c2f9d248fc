#pragma once
// LAMMPS `dump local` / LIGGGHTS `compute pair/gran/local` contact tables -> Snapshot contacts.
//
// Column mapping (ReadOptions::contact_columns), docs/dump-formats.md:
//  - "lammps-granular": the layout of shared/peers/README.md, `index c_pl[1] c_pl[2] c_pp[1..8]`
//    with property/local patom1 patom2 and pair/local dist fx fy fz p1 p2 p3 p4 under
//    gran/hooke/history: fx fy fz = normal force on atom 1, p1 p2 p3 = its tangential force.
//  - "liggghts" or "liggghts:KEY,KEY,...": compute pair/gran/local with these keywords (any
//    order; the compute writes its fixed order pos vel id force force_normal force_tangential
//    torque history contactArea delta contactPoint heatFlux); default keyword set
//    pos,vel,id,force,force_normal,force_tangential,torque,history,contactArea,delta.
//    `history:N` when the model stores N history values (3 for tangential history).
//  - explicit: "i=COL j=COL f=COL,COL,COL" and/or "fn=... ft=...", optional "cp=..." (contact
//    point) and "delta=COL" (overlap); COL is a header name or a 1-based column number.
// Forces in the file are the force ON atom i BY atom j (LAMMPS pair/local, LIGGGHTS: verified
// against their virials, tests/coarse/test_lammps_*). Pairs listed twice, (i,j) and (j,i), are
// kept once.
#include <array>
#include <string>

#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/read_options.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse::io {

struct ContactColumns {
  int id_i = -1, id_j = -1;
  std::array<int, 3> force{-1, -1, -1}, normal{-1, -1, -1}, tangential{-1, -1, -1}, point{-1, -1, -1};
  int overlap = -1;
};

// Resolves a mapping text against the header of a contact frame (throws ParseError naming the
// file and the missing column).
ContactColumns resolve_contact_columns(const std::string& spec, const LammpsFrame& frame);

struct ContactStats {
  std::size_t rows = 0, zero_force = 0, duplicates = 0;
};

// Contacts of one frame for the particles of `snapshot` (same step), which must contain every id.
Contacts contacts_from_local(const LammpsFrame& frame, const ContactColumns& columns, const Snapshot& snapshot,
                             const ReadOptions& options, ContactStats* stats = nullptr);

}  // namespace mm::coarse::io
