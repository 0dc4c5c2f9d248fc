#pragma once
// Names shared by the H5MD writer and reader, so the two cannot drift apart
// (the layout itself is documented in docs/trajectory-format.md).

#include "coarse/snapshot.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace mm::coarse::h5md {

inline constexpr const char* kParticles = "/particles/all";
inline constexpr const char* kBox = "/particles/all/box";
inline constexpr const char* kContacts = "/contacts/all";
inline constexpr const char* kObservables = "/observables";

// Written at every flush()/close(): the frames (on /particles/all) and observable rows (on each
// /observables/<name>) that the flushed state holds. Rows beyond it may be half written by a
// process killed between flushes, so the reader ignores them.
inline constexpr const char* kCompleteFrames = "complete_frames";
inline constexpr const char* kCompleteRows = "complete_rows";

// Optional per-contact columns beyond id_i, id_j, force.
struct Vec3Column {
  const char* name;
  std::vector<Vec3> Contacts::*member;
};
struct ScalarColumn {
  const char* name;
  std::vector<double> Contacts::*member;
};
inline constexpr std::array<Vec3Column, 4> kVec3Columns{{
    {"force_normal", &Contacts::force_normal},
    {"force_tangential", &Contacts::force_tangential},
    {"branch", &Contacts::branch},
    {"contact_point", &Contacts::contact_point},
}};
inline constexpr std::array<ScalarColumn, 2> kScalarColumns{{
    {"overlap", &Contacts::overlap},
    {"delta_max", &Contacts::delta_max},
}};

// Target chunk sizes: large arrays ~256 KiB per chunk; per-frame scalars 1024 rows (8 KiB), so a
// short trajectory does not pay a large chunk per series.
inline constexpr std::size_t kArrayChunkBytes = 64 * 1024;
inline constexpr std::size_t kSeriesChunkBytes = 4 * 1024;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

}  // namespace mm::coarse::h5md
