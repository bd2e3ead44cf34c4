// `sievebench simulate --vtk DIR` end to end: a small run (the example scene shrunk to 30 particles,
// 0.1 s of vibration) writes the binary XML frames (default) and, with --vtk-format legacy, the
// ASCII frames of before. A minimal reader written here parses every .vtp (XML header up to the
// appended block, each DataArray's UInt64 byte count and values): the particle frames hold the
// positions and the fields radius_m, size_class, id, velocity_m_s, angular_velocity_rad_s and
// orientation; the deck frames hold the deck
// face and four side walls translated by the deck's displacement; frames.pvd lists every frame;
// passages.vtp has one point per passage seen. The binary particle frames are much smaller than the
// ASCII ones.
#include <stdlib.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct VtpArray {
  std::string type;
  int components = 1;
  std::vector<double> values;  // every component, as double
};

// What a .vtp holds: piece counts, arrays by section ("PointData/radius_m", "Points/Points",
// "Polys/offsets", ...). Throws std::runtime_error on anything it cannot parse.
struct Vtp {
  std::map<std::string, long> counts;  // NumberOfPoints, NumberOfVerts, NumberOfLines, NumberOfPolys
  std::map<std::string, VtpArray> arrays;
  double time_s = NAN;
};

std::string attr(const std::string& tag, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(tag, m, std::regex("\\s" + name + "=\"([^\"]*)\""))) throw std::runtime_error("no " + name + " in " + tag);
  return m[1];
}

Vtp read_vtp(const std::string& bytes) {
  const std::size_t app = bytes.find("<AppendedData encoding=\"raw\">");
  if (app == std::string::npos) throw std::runtime_error("no raw AppendedData");
  const std::size_t data = bytes.find('_', app);
  if (data == std::string::npos) throw std::runtime_error("no '_' starting the appended data");
  const std::string header = bytes.substr(0, app);
  if (header.find("<VTKFile type=\"PolyData\"") == std::string::npos || header.find("byte_order=\"LittleEndian\"") == std::string::npos ||
      header.find("header_type=\"UInt64\"") == std::string::npos) {
    throw std::runtime_error("not a little-endian UInt64-header PolyData file");
  }
  if (bytes.find("</AppendedData>\n</VTKFile>", data) == std::string::npos) throw std::runtime_error("file not closed");
  Vtp v;
  std::smatch m;
  if (std::regex_search(header, m, std::regex("<Piece([^>]*)>"))) {
    for (const char* k : {"NumberOfPoints", "NumberOfVerts", "NumberOfLines", "NumberOfPolys"}) v.counts[k] = std::stol(attr(m[1], k));
  } else {
    throw std::runtime_error("no Piece");
  }
  if (std::regex_search(header, m, std::regex("Name=\"TimeValue\"[^>]*>([^<]*)<"))) v.time_s = std::stod(m[1]);
  // Section of each DataArray: the nearest enclosing PointData / CellData / Points / Verts / ... tag.
  std::string section;
  static const std::regex pattern_79("<(/?)(\\w+)([^>]*)>");
  for (std::sregex_iterator it(header.begin(), header.end(), pattern_79), e; it != e; ++it) {
    const std::string close = (*it)[1], name = (*it)[2], rest = (*it)[3];
    if (name != "DataArray") {
      if (close.empty() && rest.find('/') == std::string::npos) section = name;
      continue;
    }
    if (!close.empty()) continue;                      // </DataArray> of the inline TimeValue
    if (attr(rest, "format") != "appended") continue;  // the inline TimeValue
    VtpArray a;
    a.type = attr(rest, "type");
    a.components = std::stoi(attr(rest, "NumberOfComponents"));
    const std::size_t off = data + 1 + std::stoull(attr(rest, "offset"));
    std::uint64_t n = 0;
    if (off + 8 > bytes.size()) throw std::runtime_error("offset past the end");
    std::memcpy(&n, bytes.data() + off, 8);
    if (off + 8 + n > bytes.size()) throw std::runtime_error("array past the end");
    const std::size_t width = a.type == "Float64" ? 8 : 4;
    if (n % width) throw std::runtime_error("byte count not a multiple of the type size");
    for (std::size_t k = 0; k < n / width; ++k) {
      const char* p = bytes.data() + off + 8 + k * width;
      if (a.type == "Float32") {
        float f;
        std::memcpy(&f, p, 4);
        a.values.push_back(f);
      } else if (a.type == "Int32") {
        std::int32_t i;
        std::memcpy(&i, p, 4);
        a.values.push_back(i);
      } else if (a.type == "Float64") {
        double d;
        std::memcpy(&d, p, 8);
        a.values.push_back(d);
      } else {
        throw std::runtime_error("unexpected type " + a.type);
      }
    }
    v.arrays[section + "/" + attr(rest, "Name")] = std::move(a);
  }
  return v;
}

class VtkOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "sievebench_vtk_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    ASSERT_EQ(run("scene --example", dir_ / "example.json"), 0);
    nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "example.json"));
    s["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 20}},
                                 {{"name", "over"}, {"diameter_m", 0.007}, {"count", 10}}};
    s["run"]["settle_time_s"] = 0.05;
    s["run"]["simulated_time_s"] = 0.1;
    std::ofstream(dir_ / "scene.json") << s.dump();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Test-made paths and fixed flags only (no shell metacharacters); at most 120 s.
  int run(const std::string& args, const fs::path& out) {
    const std::string cmd = "timeout 120 " + std::string(SIEVEBENCH_EXE) + " " + args + " >" + out.string() + " 2>" +
                            (dir_ / "err.txt").string();
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  static std::uintmax_t total_size(const fs::path& dir, const std::string& prefix, const std::string& ext) {
    std::uintmax_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix, 0) == 0 && e.path().extension() == ext) n += e.file_size();
    }
    return n;
  }
  fs::path dir_;
};

TEST_F(VtkOutput, BinaryFramesParseWithEveryFieldDeckAndPassages) {
  ASSERT_EQ(run("simulate " + (dir_ / "scene.json").string() + " --quiet --vtk " + (dir_ / "vtp").string(), dir_ / "out.txt"), 0)
      << slurp(dir_ / "err.txt");
  const fs::path d = dir_ / "vtp";
  ASSERT_TRUE(fs::exists(d / "frames.pvd"));
  const std::string pvd = slurp(d / "frames.pvd");
  std::vector<std::pair<double, std::string>> parts0, parts1;
  static const std::regex pattern_162("<DataSet timestep=\"([^\"]+)\" part=\"(\\d)\" file=\"([^\"]+)\"/>");
  for (std::sregex_iterator it(pvd.begin(), pvd.end(), pattern_162), e;
       it != e; ++it) {
    ((*it)[2] == "0" ? parts0 : parts1).emplace_back(std::stod((*it)[1]), (*it)[3]);
  }
  // 0.1 s at the example scene's output interval (10 ms): frames at t = 0, 0.01, ..., 0.1 (the last
  // one may fall a rounding error past the end).
  ASSERT_GE(parts0.size(), 10u);
  ASSERT_LE(parts0.size(), 11u);
  ASSERT_EQ(parts1.size(), parts0.size());
  bool deck_moved = false;
  double first_deck_x = NAN;
  for (std::size_t f = 0; f < parts0.size(); ++f) {
    SCOPED_TRACE(parts0[f].second);
    const Vtp p = read_vtp(slurp(d / parts0[f].second));
    EXPECT_NEAR(p.time_s, parts0[f].first, 1e-12);
    const long n = p.counts.at("NumberOfPoints");
    ASSERT_GT(n, 0);
    ASSERT_LE(n, 30);
    EXPECT_EQ(p.counts.at("NumberOfVerts"), n);
    const std::map<std::string, int> expected = {{"Points/Points", 3},     {"PointData/radius_m", 1},
                                                 {"PointData/size_class", 1}, {"PointData/id", 1},
                                                 {"PointData/velocity_m_s", 3}, {"PointData/angular_velocity_rad_s", 3},
                                                 {"PointData/orientation", 4}};
    for (const auto& [name, comps] : expected) {
      ASSERT_TRUE(p.arrays.count(name)) << name;
      EXPECT_EQ(p.arrays.at(name).components, comps) << name;
      EXPECT_EQ(p.arrays.at(name).values.size(), static_cast<std::size_t>(n * comps)) << name;
    }
    // Orientations are unit quaternions (Float32 rounding: |q| within 1e-6 of 1).
    const auto& q = p.arrays.at("PointData/orientation").values;
    for (std::size_t k = 0; k + 3 < q.size(); k += 4) {
      EXPECT_NEAR(std::sqrt(q[k] * q[k] + q[k + 1] * q[k + 1] + q[k + 2] * q[k + 2] + q[k + 3] * q[k + 3]), 1.0, 1e-6);
    }
    for (double w : p.arrays.at("PointData/angular_velocity_rad_s").values) EXPECT_TRUE(std::isfinite(w));
    for (double r : p.arrays.at("PointData/radius_m").values) EXPECT_TRUE(std::abs(r - 0.0015) < 1e-9 || std::abs(r - 0.0035) < 1e-9) << r;
    // Settled particles move with the deck once it vibrates: some velocity at the last frame.
    if (f == parts0.size() - 1) {
      double max_v = 0.0;
      for (double v : p.arrays.at("PointData/velocity_m_s").values) max_v = std::max(max_v, std::abs(v));
      EXPECT_GT(max_v, 1e-3);
    }
    const Vtp deck = read_vtp(slurp(d / parts1[f].second));
    EXPECT_EQ(deck.counts.at("NumberOfPolys"), 5);  // deck face + 4 side walls
    EXPECT_GT(deck.counts.at("NumberOfLines"), 0);  // aperture outlines
    ASSERT_TRUE(deck.arrays.count("CellData/part"));
    EXPECT_EQ(deck.arrays.at("CellData/part").values.size(),
              static_cast<std::size_t>(deck.counts.at("NumberOfLines") + deck.counts.at("NumberOfPolys")));
    // First deck point: x + z (a stroke in the x-z plane moves at least one of them).
    const auto& pts = deck.arrays.at("Points/Points").values;
    const double x0 = pts[0] + pts[2];
    if (f == 0) first_deck_x = x0;
    deck_moved = deck_moved || std::abs(x0 - first_deck_x) > 1e-6;
  }
  EXPECT_TRUE(deck_moved) << "the deck geometry follows its displacement X(t)";
  const Vtp pass = read_vtp(slurp(d / "passages.vtp"));
  const long np = pass.counts.at("NumberOfPoints");
  EXPECT_EQ(pass.counts.at("NumberOfVerts"), np);
  for (const char* name : {"PointData/t_s", "PointData/seen_t_s", "PointData/id", "PointData/size_class", "PointData/deck_contacts"}) {
    ASSERT_TRUE(pass.arrays.count(name)) << name;
    EXPECT_EQ(pass.arrays.at(name).values.size(), static_cast<std::size_t>(np)) << name;
  }
  for (long i = 0; i < np; ++i) {
    const double t = pass.arrays.at("PointData/t_s").values[i], seen = pass.arrays.at("PointData/seen_t_s").values[i];
    EXPECT_LE(seen, t + 1e-6);         // seen before it passed ...
    EXPECT_GE(seen, t - 0.01 - 1e-6);  // ... at most one output interval (10 ms) earlier
  }

  // Legacy ASCII: still available, particles only.
  ASSERT_EQ(run("simulate " + (dir_ / "scene.json").string() + " --quiet --vtk " + (dir_ / "legacy").string() +
                    " --vtk-format legacy",
                dir_ / "out2.txt"),
            0)
      << slurp(dir_ / "err.txt");
  ASSERT_TRUE(fs::exists(dir_ / "legacy" / "frames.vtk.series"));
  ASSERT_TRUE(fs::exists(dir_ / "legacy" / "frame_000000.vtk"));
  EXPECT_EQ(slurp(dir_ / "legacy" / "frame_000000.vtk").rfind("# vtk DataFile Version 3.0\n", 0), 0u);
  // Size per particle of the last frame, a moving bed (same seed: same particles in both formats).
  // ASCII writes round-trip doubles (~18 characters per value, ~150 bytes per particle); binary 4
  // bytes per value (44 bytes per particle with its vertex cell) after an XML header (~2 kB) and 13
  // 8-byte array headers of fixed size, which dominate a 30-particle frame (left out: they do not
  // grow with the particles): the array data per particle is below 0.35 of the ASCII
  // bytes per particle (0.29 measured; 0.35 still fails any text or double-precision encoding).
  const std::string last = parts0.back().second;
  const std::string ascii_name = last.substr(0, last.rfind('.')) + ".vtk";
  ASSERT_TRUE(fs::exists(dir_ / "legacy" / ascii_name)) << ascii_name;
  const std::string ascii = slurp(dir_ / "legacy" / ascii_name);
  const Vtp bin = read_vtp(slurp(d / last));
  const double n_last = static_cast<double>(bin.counts.at("NumberOfPoints"));
  double data_bytes = 0.0;
  // Like for like: the arrays both formats hold (the legacy frames have no spin or orientation).
  for (const auto& [name, a] : bin.arrays) {
    if (name == "PointData/angular_velocity_rad_s" || name == "PointData/orientation") continue;
    data_bytes += static_cast<double>(a.values.size()) * (a.type == "Float64" ? 8 : 4);
  }
  EXPECT_LT(data_bytes / n_last, 0.35 * static_cast<double>(ascii.size()) / n_last) << data_bytes << " vs " << ascii.size();
  EXPECT_GT(total_size(dir_ / "legacy", "frame_", ".vtk"), 0u);
}

TEST_F(VtkOutput, UnknownFormatIsAUsageError) {
  EXPECT_EQ(run("simulate " + (dir_ / "scene.json").string() + " --quiet --vtk " + (dir_ / "x").string() + " --vtk-format xml",
                dir_ / "out.txt"),
            2);
  EXPECT_FALSE(fs::exists(dir_ / "x" / "frames.pvd"));
}

}  // namespace
