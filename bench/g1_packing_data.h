// The G1 pre-settle packing (id,type,d_m,x_m,y_m,z_m), embedded at build time from
// bench/data/G1_packing.csv so binaries do not need the source tree.
#pragma once

namespace sievebench::bench {

extern const char* const kG1PackingCsv;

}  // namespace sievebench::bench
