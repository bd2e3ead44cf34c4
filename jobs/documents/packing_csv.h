// Reader for packing CSV files `id,type,d_m,x_m,y_m,z_m` (deck frame, SI units), optionally followed
// by the column groups `qw,qx,qy,qz` (clump orientation, unit quaternion body -> deck frame; spheres
// ignore it), `vx_m_s,vy_m_s,vz_m_s` (velocity) and `wx_rad_s,wy_rad_s,wz_rad_s` (angular
// velocity, deck frame), each group complete, groups in any order; on the CSV reader of
// jobs/io/csv.h (quoted fields accepted; spaces around fields, blank lines, CRLF and a BOM ignored).
//
// Contract: the first record is the header and must name these six columns in this order (then the groups);
// every further record is one particle; `type` is the 1-based size-class index
// (size_class = type - 1), `id` an integer. Any malformed row (wrong column count, unparsable or
// non-finite number, type < 1, d_m <= 0, duplicate id) throws std::runtime_error (jobs::CsvError)
// whose message names the source, the 1-based line number and the column, and says what was
// expected; it never quotes the text of the line (the file may be any file the user named, not a
// packing). Nothing is returned on error. Callers read the file with jobs/io/input_file.h (regular
// files only, size limit). The result is plain values: a solver::Scene never refers to a file.
#pragma once

#include <istream>
#include <string>

#include "solver/scene.h"

namespace sievebench::jobs {

solver::ImportedPacking read_packing_csv(std::istream& in, const std::string& source_name);

}  // namespace sievebench::jobs
