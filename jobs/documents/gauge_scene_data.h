// The files of jobs/documents/gauge_scenes/, embedded by jobs/CMakeLists.txt (gauge_scene_data.cpp.in).
#pragma once

#include <string_view>

namespace sievebench::jobs::gauge_data {

struct EmbeddedFile {
  std::string_view name;   // file name in jobs/documents/gauge_scenes/
  std::string_view text;
};

extern const EmbeddedFile kFiles[];
extern const int kFileCount;

}  // namespace sievebench::jobs::gauge_data
