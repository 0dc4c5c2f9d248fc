#pragma once
// The inner loop of the neighbour build: which members of a run of binned particles are
// neighbours of particle a (index above a, centres closer than a's reach plus theirs). Two
// implementations that give the same list bit for bit: a scalar one, branch-free, and one with
// AVX-512 masks that tests 8 members per instruction and compacts the kept ones in a register.
// The build takes the AVX-512 one where the CPU has it (decided once, at load time).

#include <cstddef>
#include <cstdint>

#include "sim/engine/cpu_avx512.hpp"

namespace mm::sim {

// Particle a and its reach (radius plus skin), and the binned members' coordinates, radii and
// indices, in the order of the cells.
struct ScanQuery {
  std::uint32_t a;
  double x, y, z, reach;
};
struct BinnedMembers {
  const double *x, *y, *z, *radius;
  const std::uint32_t* index;
  double L, half;
};

// Appends the neighbours of q among members [begin, end) to out[m...] and returns the new m.
// out must have room for m + (end - begin) + 7 entries: the AVX-512 version writes (does not
// keep) up to 7 past the last kept one.
std::size_t scan_members_scalar(const ScanQuery& q, const BinnedMembers& b, std::uint32_t begin,
                                std::uint32_t end, std::uint32_t* out, std::size_t m);
std::size_t scan_members_avx512(const ScanQuery& q, const BinnedMembers& b, std::uint32_t begin,
                                std::uint32_t end, std::uint32_t* out, std::size_t m);
// A run [begin, end) of the binned members: one to three adjacent cells.
struct MemberRange {
  std::uint32_t begin, end;
};
// scan_members over each of a particle's ranges in turn, in one call: the build made 9 to 18
// calls per particle, and in a dilute state a call's set-up cost about what its one group of
// members did. out must have room for m + (all ranges' members) + 7 entries.
std::size_t scan_ranges_scalar(const ScanQuery& q, const BinnedMembers& b, const MemberRange* ranges, int count,
                               std::uint32_t* out, std::size_t m);
std::size_t scan_ranges_avx512(const ScanQuery& q, const BinnedMembers& b, const MemberRange* ranges, int count,
                               std::uint32_t* out, std::size_t m);
inline bool cpu_has_avx512_scan() { return cpu_avx512().f && cpu_avx512().vl; }

}  // namespace mm::sim
