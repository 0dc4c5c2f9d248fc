#pragma once
// Writers of the coarse-grained fields:
//  - fields.h5 (HDF5): /grid (node coordinates x, y, z and attributes n, lo, length, spacing),
//    /fields/<name> with shape [nz][ny][nx] (scalars), [nz][ny][nx][3] (vectors) or
//    [nz][ny][nx][9] (3x3 tensors, row-major: component 3a+b is the (a,b) entry), each with a
//    `unit` attribute; root attributes name the kernel, width, cutoff, method, frames and times
//    averaged, and the sign convention.
//  - fields.xdmf beside it (XDMF 3, 3DCoRectMesh, node-centred attributes pointing into the .h5
//    by its file name) so ParaView opens the fields directly.
//  - profiles as CSV: one row per node of the kept axes, one column per field component.
#include <string>
#include <vector>

#include "coarse/fields/cg_fields.hpp"

namespace mm::coarse {

struct FieldsMetadata {
  std::string kernel;
  double width = 0.0, cutoff = 0.0;
  std::string method;
  std::string source;
  std::string rattlers = "none";
  std::vector<double> times;    // of the frames averaged
  std::vector<long long> steps;
};

// The .xdmf that write_fields_h5 puts beside `path`: its extension replaced by .xdmf.
std::string fields_xdmf_path(const std::string& path);

// Writes `path` (through a temporary file, renamed when complete) and the .xdmf beside it.
// Throws before writing when `path` is its own .xdmf (an `.xdmf` output would be overwritten by
// the text that points into it).
// Errors name the file and the dataset. Returns the .xdmf path.
std::string write_fields_h5(const std::string& path, const CgFields& fields, const FieldsMetadata& meta);

// One line per node of the grid (profiles: the axes with n > 1 give the coordinate columns).
void write_fields_csv(const std::string& path, const CgFields& fields, const FieldsMetadata& meta);

}  // namespace mm::coarse
