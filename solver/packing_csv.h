// Reader for packing CSV files `id,type,d_m,x_m,y_m,z_m` (deck frame, SI units), optionally followed
// by the column groups `qw,qx,qy,qz` (clump orientation, unit quaternion body -> deck frame; spheres
// ignore it), `vx_m_s,vy_m_s,vz_m_s` (velocity) and `wx_rad_s,wy_rad_s,wz_rad_s` (angular
// velocity, deck frame), each group complete, groups in any order.
//
// Contract: the first non-empty line is the header and must name these columns; every further non-empty line is one particle; `type` is the 1-based size-class index
// (size_class = type - 1), `id` an integer. Any malformed row (wrong column count, unparsable or
// non-finite number, type < 1, d_m <= 0, duplicate id) throws std::runtime_error whose message names
// the source, the 1-based line number and the column, and says what was expected; it never quotes
// the text of the line (the file may be any file the user named, not a packing). Nothing is returned
// on error. Callers read the file with jobs/io/input_file.h (regular files only, size limit).
#pragma once

#include <istream>
#include <string>

#include "solver/scene.h"

namespace sievebench::solver {

ImportedPacking read_packing_csv(std::istream& in, const std::string& source_name);

}  // namespace sievebench::solver
