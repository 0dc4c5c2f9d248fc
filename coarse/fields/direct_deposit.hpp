#pragma once
// Direct path: every particle (contact) deposits its charges onto the grid nodes within the
// kernel's cutoff (of its branch segment), with the exact kernel value (closed-form line
// integral). Periodic images are exact: nodes are visited over the unwrapped index range covering
// [x - c, x + c] and wrapped modulo n, so a kernel that reaches across a face lands on the far side
// (and a kernel wider than the box sums all its images).
//
// discrete_normalisation: each particle's (contact's) node weights are rescaled so that
// h^3 sum_nodes phi = 1 exactly; grid integrals then equal the particle sums to round-off on any
// grid. The factor differs from 1 by the grid's quadrature error of the kernel (docs/coarse-graining.md).
#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/field_grid.hpp"
#include "coarse/fields/kernel.hpp"

namespace mm::coarse {

struct DepositOptions {
  bool discrete_normalisation = true;
  int threads = 0;  // OpenMP threads; <= 0: OpenMP's default
};

// Throws when the grid cannot resolve the kernel (a particle could miss every node) or the
// kernel is wider than the box.
void check_kernel_fits(const Kernel& kernel, const GridSpec& grid);

// Adds one frame of the snapshot's fields to `sums` (frames += 1).
void deposit_direct(const Kernel& kernel, const CgSources& sources, FieldSums& sums,
                    const DepositOptions& options = {});

}  // namespace mm::coarse
