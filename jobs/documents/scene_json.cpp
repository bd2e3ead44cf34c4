#include "jobs/documents/scene_json.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "jobs/io/input_file.h"
#include "jobs/io/json_reader.h"
#include "jobs/io/json_text.h"
#include "solver/integrate/integrator.h"
#include "jobs/documents/packing_csv.h"
#include "solver/saved_state.h"
#include "solver/shape/shape_library.h"
#include "solver/shape/shape_properties.h"
#include "solver/simulation.h"
#include "solver/size_distribution.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;
namespace sv = solver;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Mass fractions must sum to one within this absolute tolerance (round-off of hand-written decimals
// such as 0.2 + 0.3 + 0.5 is ~1e-16; anything larger is a real inconsistency).
constexpr double kFractionSumTolerance = 1e-9;
const std::vector<std::string> kPackingColumns{"id", "type", "d_m", "x_m", "y_m", "z_m"};
// Inline rows with orientation and velocities (written when any particle has them).
const std::vector<std::string> kPackingColumnsFull{"id",       "type",     "d_m",    "x_m",    "y_m",    "z_m",
                                                   "qw",       "qx",       "qy",     "qz",     "vx_m_s", "vy_m_s",
                                                   "vz_m_s",   "wx_rad_s", "wy_rad_s", "wz_rad_s"};
constexpr double sv::PlacedParticle::*kExtraFields[] = {
    &sv::PlacedParticle::qw,     &sv::PlacedParticle::qx,     &sv::PlacedParticle::qy,       &sv::PlacedParticle::qz,
    &sv::PlacedParticle::vx_m_s, &sv::PlacedParticle::vy_m_s, &sv::PlacedParticle::vz_m_s,   &sv::PlacedParticle::wx_rad_s,
    &sv::PlacedParticle::wy_rad_s, &sv::PlacedParticle::wz_rad_s};

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

double deg_to_rad(double deg) { return deg * (std::numbers::pi / 180.0); }

// Inverse of deg_to_rad that reads back exactly: among the doubles within 8 ulps of r * 180 / pi
// that deg_to_rad maps back to r, the one with the shortest decimal text (so 30 deg is written as 30,
// not 29.999999999999996). parse(dump(s)) == s for every angle that came from a parse.
double rad_to_deg(double rad) {
  if (rad == 0.0) return 0.0;  // also for -0.0, which the ulp walk below would step over +0
  const double guess = rad * (180.0 / std::numbers::pi);
  double best = guess;
  std::size_t best_length = deg_to_rad(guess) == rad ? number_text(guess).size()
                                                     : std::numeric_limits<std::size_t>::max();
  double candidate = guess;
  for (int i = 0; i < 8; ++i) candidate = std::nextafter(candidate, -kInf);
  for (int i = 0; i <= 16; ++i, candidate = std::nextafter(candidate, kInf)) {
    if (deg_to_rad(candidate) != rad) continue;
    const std::size_t length = number_text(candidate).size();
    if (length < best_length) {
      best = candidate;
      best_length = length;
    }
  }
  return best;
}

struct Ctx {
  Reader& reader;
  const ParseOptions& options;
  std::size_t class_count = 0;
};


template <class V, class T, std::size_t I = 0>
constexpr std::size_t index_of() {
  static_assert(I < std::variant_size_v<V>, "type is not an alternative of the variant");
  if constexpr (std::is_same_v<std::variant_alternative_t<I, V>, T>) {
    return I;
  } else {
    return index_of<V, T, I + 1>();
  }
}

template <class V>
struct Alternative {
  std::string_view keyword;
  std::size_t index;
  std::function<V(Obj&, Ctx&)> parse;  // reads every key but "type"
};

template <class V, class T>
Alternative<V> alternative(std::string_view keyword, T (*parse)(Obj&, Ctx&)) {
  return {keyword, index_of<V, T>(), [parse](Obj& o, Ctx& c) { return V{parse(o, c)}; }};
}

template <class V>
std::string_view keyword_of(const std::vector<Alternative<V>>& table, const V& value) {
  for (const auto& row : table) {
    if (row.index == value.index()) return row.keyword;
  }
  throw std::logic_error("scene_json: variant alternative without a keyword row");
}

template <class V>
std::string keyword_list(const std::vector<Alternative<V>>& table) {
  std::string out;
  for (const auto& row : table) out += (out.empty() ? "" : ", ") + std::string(row.keyword);
  return out;
}

// Reads {"type": keyword, ...} (or another selector `key`; with a `fallback` keyword the selector
// may be absent); nullopt (with a problem) for a missing or unknown keyword.
template <class V>
std::optional<V> parse_variant(Obj& o, Ctx& c, const std::vector<Alternative<V>>& table, std::string_view key = "type",
                               std::optional<std::string_view> fallback = std::nullopt) {
  if (!o.valid()) return std::nullopt;
  std::optional<std::string> type = o.string(key, !fallback);
  if (!type && fallback && !o.has(key)) type = std::string(*fallback);
  if (!type) return std::nullopt;
  for (const auto& row : table) {
    if (row.keyword == *type) {
      V value = row.parse(o, c);
      o.finish();
      return value;
    }
  }
  c.reader.add(o.at(key), "unknown " + std::string(key == "type" ? "type" : key) + " \"" + *type +
                              "\"; expected one of: " + keyword_list(table));
  return std::nullopt;
}


sv::SphereShape parse_sphere(Obj&, Ctx&) { return {}; }

// Clump shapes (solver/scene.h): dimensionless parameters; the clump is scaled to the class
// diameter_m (its sieve diameter). Ratios have the suffix _ratio, counts are integers, user members
// are given in a relative length unit (suffix _rel). Range checks beyond types are solver::validate's.
constexpr std::int64_t kMaxShapeCount = 100000;

sv::RodShape parse_rod(Obj& o, Ctx&) {
  sv::RodShape r;
  r.aspect_ratio = o.number_or("aspect_ratio", r.aspect_ratio, kPositive);
  r.sphere_count = static_cast<int>(o.integer("sphere_count", 1, kMaxShapeCount).value_or(r.sphere_count));
  return r;
}

sv::DiscShape parse_disc(Obj& o, Ctx&) {
  sv::DiscShape d;
  d.aspect_ratio = o.number_or("aspect_ratio", d.aspect_ratio, kPositive);
  d.spheres_across = static_cast<int>(o.integer("spheres_across", 1, kMaxShapeCount).value_or(d.spheres_across));
  return d;
}

sv::CuboidShape parse_cuboid(Obj& o, Ctx&) {
  sv::CuboidShape c;
  c.nx = static_cast<int>(o.integer("spheres_x", 1, kMaxShapeCount).value_or(c.nx));
  c.ny = static_cast<int>(o.integer("spheres_y", 1, kMaxShapeCount).value_or(c.ny));
  c.nz = static_cast<int>(o.integer("spheres_z", 1, kMaxShapeCount).value_or(c.nz));
  c.spacing_ratio = o.number_or("spacing_ratio", c.spacing_ratio, kPositive);
  return c;
}

sv::TetrahedronShape parse_tetrahedron(Obj& o, Ctx&) {
  sv::TetrahedronShape t;
  t.spacing_ratio = o.number_or("spacing_ratio", t.spacing_ratio, kPositive);
  return t;
}

sv::DumbbellShape parse_dumbbell(Obj& o, Ctx&) {
  sv::DumbbellShape d;
  d.spacing_ratio = o.number_or("spacing_ratio", d.spacing_ratio, kPositive);
  return d;
}

// {"members": [{"offset_rel": [x, y, z], "radius_rel": r}, ...]}
sv::UserClumpShape parse_user_clump(Obj& o, Ctx& c) {
  sv::UserClumpShape u;
  const json* members = o.require("members");
  if (members == nullptr) return u;
  const std::string pointer = o.at("members");
  if (!members->is_array()) {
    c.reader.add(pointer, std::string("expected an array of {offset_rel, radius_rel}, got ") + members->type_name());
    return u;
  }
  for (std::size_t k = 0; k < members->size(); ++k) {
    Obj m(c.reader, &(*members)[k], pointer + "/" + std::to_string(k));
    if (!m.valid()) continue;
    sv::ClumpMember member;
    if (const json* off = m.require("offset_rel")) {
      if (!off->is_array() || off->size() != 3) {
        c.reader.add(m.at("offset_rel"), "expected [x, y, z]");
      } else {
        member.x = read_number(c.reader, (*off)[0], m.at("offset_rel") + "/0", kAnyFinite).value_or(0.0);
        member.y = read_number(c.reader, (*off)[1], m.at("offset_rel") + "/1", kAnyFinite).value_or(0.0);
        member.z = read_number(c.reader, (*off)[2], m.at("offset_rel") + "/2", kAnyFinite).value_or(0.0);
      }
    }
    member.radius = m.number("radius_rel", kPositive, true).value_or(0.0);
    m.finish();
    u.members.push_back(member);
  }
  return u;
}

const std::vector<Alternative<sv::ShapeSpec>>& shape_table() {
  static const std::vector<Alternative<sv::ShapeSpec>> table{
      alternative<sv::ShapeSpec, sv::SphereShape>("sphere", &parse_sphere),
      alternative<sv::ShapeSpec, sv::RodShape>("rod", &parse_rod),
      alternative<sv::ShapeSpec, sv::DiscShape>("disc", &parse_disc),
      alternative<sv::ShapeSpec, sv::CuboidShape>("cuboid", &parse_cuboid),
      alternative<sv::ShapeSpec, sv::TetrahedronShape>("tetrahedron", &parse_tetrahedron),
      alternative<sv::ShapeSpec, sv::DumbbellShape>("dumbbell", &parse_dumbbell),
      alternative<sv::ShapeSpec, sv::UserClumpShape>("clump", &parse_user_clump),
  };
  return table;
}

sv::RandomPacking parse_random_packing(Obj& o, Ctx&) {
  sv::RandomPacking p;
  p.z_min_m = o.number_or("z_min_m", p.z_min_m, kNonNegative);
  p.z_max_m = o.number("z_max_m", kPositive);
  p.min_gap_m = o.number_or("min_gap_m", p.min_gap_m, kNonNegative);
  p.max_attempts_per_particle = static_cast<int>(
      o.integer("max_attempts_per_particle", 1, std::numeric_limits<int>::max()).value_or(p.max_attempts_per_particle));
  if (p.z_max_m && *p.z_max_m <= p.z_min_m) {
    o.reader().add(o.at("z_max_m"), "must be > z_min_m (" + number_text(p.z_min_m) + ")");
  }
  return p;
}

// Checks that imported particles name existing classes, have unique ids and are not absurdly many;
// `where(k)` gives the pointer and message prefix for particle k.
void check_placed_particles(Ctx& c, const std::vector<sv::PlacedParticle>& particles,
                            const std::function<std::pair<std::string, std::string>(std::size_t, int)>& where) {
  if (particles.empty()) {
    auto [pointer, prefix] = where(0, -1);
    c.reader.add(pointer, prefix + "the packing has no particles");
    return;
  }
  if (static_cast<long long>(particles.size()) > kMaxParticles) {
    auto [pointer, prefix] = where(0, -1);
    c.reader.add(pointer, prefix + std::to_string(particles.size()) + " particles exceed the limit of " +
                              std::to_string(kMaxParticles));
    return;
  }
  std::unordered_map<int, std::size_t> first_with_id;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const sv::PlacedParticle& p = particles[k];
    const bool class_known = p.size_class >= 0 && static_cast<std::size_t>(p.size_class) < c.class_count;
    if (!class_known && c.class_count > 0) {
      auto [pointer, prefix] = where(k, 1);
      c.reader.add(pointer, prefix + "type " + std::to_string(p.size_class + 1) +
                                " is not a class index 1.." + std::to_string(c.class_count));
    }
    auto [it, inserted] = first_with_id.emplace(p.id, k);
    if (!inserted) {
      auto [pointer, prefix] = where(k, 0);
      c.reader.add(pointer, prefix + "duplicate particle id " + std::to_string(p.id));
    }
  }
}

sv::ImportedPacking parse_csv_packing(Obj& o, Ctx& c) {
  sv::ImportedPacking packing;
  const std::optional<std::string> path = o.string("path", true);
  if (!path) return packing;
  const std::string pointer = o.at("path");
  if (path->empty()) {
    c.reader.add(pointer, "must not be empty");
    return packing;
  }
  std::filesystem::path file(*path);
  if (file.is_relative() && !c.options.base_dir.empty()) file = c.options.base_dir / file;
  try {
    std::istringstream in(read_input_file(file, "packing CSV", kMaxCsvInputBytes));
    packing = read_packing_csv(in, *path);
  } catch (const InputFileError& e) {
    c.reader.add(pointer, e.what());
    return packing;
  } catch (const std::exception& e) {
    c.reader.add(pointer, file.string() + ": " + e.what());
    return packing;
  }
  packing.source = *path;
  check_placed_particles(c, packing.particles, [&](std::size_t k, int) {
    return std::make_pair(pointer, file.string() + ": particle " + std::to_string(k + 1) + ": ");
  });
  return packing;
}

sv::ImportedPacking parse_inline_packing(Obj& o, Ctx& c) {
  sv::ImportedPacking packing;
  packing.source = o.string("source").value_or("");
  const std::vector<std::string>* layout = &kPackingColumns;
  if (const json* columns = o.find("columns")) {
    if (*columns == json(kPackingColumnsFull)) {
      layout = &kPackingColumnsFull;
    } else if (*columns != json(kPackingColumns)) {
      c.reader.add(o.at("columns"), "must be " + json(kPackingColumns).dump() + " or " + json(kPackingColumnsFull).dump() +
                                        " when given");
    }
  }
  const json* rows = o.require("particles");
  if (rows == nullptr) return packing;
  const std::string pointer = o.at("particles");
  if (!rows->is_array()) {
    c.reader.add(pointer, std::string("expected an array of [id, type, d_m, x_m, y_m, z_m], got ") +
                              rows->type_name());
    return packing;
  }
  packing.particles.reserve(rows->size());
  bool rows_ok = true;
  for (std::size_t k = 0; k < rows->size(); ++k) {
    const json& row = (*rows)[k];
    const std::string row_pointer = pointer + "/" + std::to_string(k);
    if (!row.is_array() || row.size() != layout->size()) {
      c.reader.add(row_pointer, layout == &kPackingColumns ? std::string("expected [id, type, d_m, x_m, y_m, z_m]")
                                                           : "expected an array of the 16 values named in \"columns\"");
      rows_ok = false;
      continue;
    }
    const std::size_t before = c.reader.problems.size();
    sv::PlacedParticle p;
    p.id = static_cast<int>(read_integer(c.reader, row[0], row_pointer + "/0", std::numeric_limits<int>::min(),
                                         std::numeric_limits<int>::max())
                                .value_or(0));
    p.size_class = static_cast<int>(
        read_integer(c.reader, row[1], row_pointer + "/1", 1, std::numeric_limits<int>::max()).value_or(1) - 1);
    p.diameter_m = read_number(c.reader, row[2], row_pointer + "/2", kPositive).value_or(0.0);
    p.x_m = read_number(c.reader, row[3], row_pointer + "/3", kAnyFinite).value_or(0.0);
    p.y_m = read_number(c.reader, row[4], row_pointer + "/4", kAnyFinite).value_or(0.0);
    p.z_m = read_number(c.reader, row[5], row_pointer + "/5", kAnyFinite).value_or(0.0);
    for (std::size_t col = kPackingColumns.size(); col < layout->size(); ++col)
      p.*kExtraFields[col - kPackingColumns.size()] =
          read_number(c.reader, row[col], row_pointer + "/" + std::to_string(col), kAnyFinite).value_or(0.0);
    if (c.reader.problems.size() != before) rows_ok = false;
    packing.particles.push_back(p);
  }
  if (rows_ok) {
    check_placed_particles(c, packing.particles, [&](std::size_t k, int column) {
      return std::make_pair(column < 0 ? pointer : pointer + "/" + std::to_string(k) + "/" + std::to_string(column),
                            std::string());
    });
  }
  return packing;
}

// A saved bed: {"path": FILE} (solver/saved_state.h format), or {"text": ..., "source": ...}, the
// form the canonical scene carries so that the case key covers the bed's content.
sv::StatePacking parse_state_packing(Obj& o, Ctx& c) {
  sv::StatePacking packing;
  const bool has_path = o.has("path"), has_text = o.has("text");
  if (has_path == has_text) {
    c.reader.add(o.pointer(), "give exactly one of path (a state file) or text");
    return packing;
  }
  std::string pointer;
  if (has_path) {
    const std::optional<std::string> path = o.string("path", true);
    if (!path) return packing;
    pointer = o.at("path");
    if (path->empty()) {
      c.reader.add(pointer, "must not be empty");
      return packing;
    }
    std::filesystem::path file(*path);
    if (file.is_relative() && !c.options.base_dir.empty()) file = c.options.base_dir / file;
    try {
      packing.text = read_input_file(file, "state file", kMaxCsvInputBytes);
    } catch (const InputFileError& e) {
      c.reader.add(pointer, e.what());
      return packing;
    }
    packing.source = *path;
  } else {
    pointer = o.at("text");
    packing.text = o.string("text", true).value_or("");
    packing.source = o.string("source").value_or("");
  }
  try {
    std::istringstream in(packing.text);
    packing.state = sv::read_saved_state(in, packing.source.empty() ? "state" : packing.source);
  } catch (const std::exception& e) {
    c.reader.add(pointer, e.what());
  }
  return packing;
}

const std::vector<Alternative<sv::Packing>>& packing_table() {
  static const std::vector<Alternative<sv::Packing>> table{
      alternative<sv::Packing, sv::RandomPacking>("random", &parse_random_packing),
      alternative<sv::Packing, sv::ImportedPacking>("inline", &parse_inline_packing),
      alternative<sv::Packing, sv::ImportedPacking>("csv", &parse_csv_packing),
      alternative<sv::Packing, sv::StatePacking>("state", &parse_state_packing),
  };
  return table;
}

// Size distributions (solver/scene.h SizeDistribution): "diameter": {"distribution": keyword,
// "basis": "number"|"mass", "min_m", "max_m", law keys} or {"sieve_fractions": [{"lower_m",
// "upper_m", "mass_fraction"}, ...]} (always by mass, bounds from the table). Physical checks
// (positive widths, contiguous intervals, fractions summing to 1) are solver::validate's.
sv::UniformSize parse_uniform_size(Obj&, Ctx&) { return {}; }
sv::NormalSize parse_normal_size(Obj& o, Ctx&) {
  return {o.number("mean_m", kPositive, true).value_or(0.0), o.number("sd_m", kPositive, true).value_or(0.0)};
}
sv::LogNormalSize parse_lognormal_size(Obj& o, Ctx&) {
  return {o.number("median_m", kPositive, true).value_or(0.0), o.number("sigma_ln", kPositive, true).value_or(0.0)};
}
sv::SieveTableSize parse_sieve_table(Obj& o, Ctx& c) {
  sv::SieveTableSize t;
  const json* rows = o.require("sieve_fractions");
  if (rows == nullptr) return t;
  if (!rows->is_array()) {
    c.reader.add(o.at("sieve_fractions"), std::string("expected an array of intervals, got ") + rows->type_name());
    return t;
  }
  for (std::size_t j = 0; j < rows->size(); ++j) {
    Obj r(c.reader, &(*rows)[j], o.at("sieve_fractions") + "/" + std::to_string(j));
    if (!r.valid()) continue;
    sv::SieveFraction f;
    f.lower_m = r.number("lower_m", kPositive, true).value_or(0.0);
    f.upper_m = r.number("upper_m", kPositive, true).value_or(0.0);
    f.mass_fraction = r.number("mass_fraction", kNonNegative, true).value_or(0.0);
    r.finish();
    t.fractions.push_back(f);
  }
  return t;
}

const std::vector<Alternative<sv::SizeLaw>>& size_law_table() {
  static const std::vector<Alternative<sv::SizeLaw>> table{
      alternative<sv::SizeLaw, sv::UniformSize>("uniform", &parse_uniform_size),
      alternative<sv::SizeLaw, sv::NormalSize>("normal", &parse_normal_size),
      alternative<sv::SizeLaw, sv::LogNormalSize>("lognormal", &parse_lognormal_size),
      alternative<sv::SizeLaw, sv::SieveTableSize>("sieve_fractions", &parse_sieve_table),
  };
  return table;
}

struct BasisRow {
  std::string_view keyword;
  sv::SizeBasis basis;
};
constexpr BasisRow kBasisTable[] = {{"number", sv::SizeBasis::number}, {"mass", sv::SizeBasis::mass}};

std::string_view basis_keyword(sv::SizeBasis basis) {
  for (const BasisRow& row : kBasisTable)
    if (row.basis == basis) return row.keyword;
  throw std::logic_error("scene_json: size basis without a keyword row");
}

std::optional<sv::SizeDistribution> parse_distribution(Obj& o, Ctx& c) {
  if (!o.valid()) return std::nullopt;
  const std::optional<std::string> keyword =
      o.has("distribution") ? o.string("distribution", true)
                            : (o.has("sieve_fractions") ? std::optional<std::string>("sieve_fractions") : std::nullopt);
  if (!keyword) {
    if (!o.has("distribution")) c.reader.add(o.at("distribution"), "required: one of " + keyword_list(size_law_table()));
    return std::nullopt;
  }
  const Alternative<sv::SizeLaw>* row = nullptr;
  for (const auto& r : size_law_table())
    if (r.keyword == *keyword) row = &r;
  if (row == nullptr) {
    c.reader.add(o.at("distribution"),
                 "unknown distribution \"" + *keyword + "\"; expected one of: " + keyword_list(size_law_table()));
    return std::nullopt;
  }
  sv::SizeDistribution d;
  d.law = row->parse(o, c);
  if (const auto* table = std::get_if<sv::SieveTableSize>(&d.law)) {
    d.basis = sv::SizeBasis::mass;
    for (const char* key : {"min_m", "max_m", "basis"})
      if (o.has(key)) c.reader.add(o.at(key), "not used with sieve_fractions (the table gives bounds and basis)");
    if (!table->fractions.empty()) {
      d.min_m = table->fractions.front().lower_m;
      d.max_m = table->fractions.back().upper_m;
    }
  } else {
    d.min_m = o.number("min_m", kPositive, true).value_or(0.0);
    d.max_m = o.number("max_m", kPositive, true).value_or(0.0);
    if (auto basis = o.string("basis", true)) {
      bool found = false;
      for (const BasisRow& b : kBasisTable)
        if (b.keyword == *basis) {
          d.basis = b.basis;
          found = true;
        }
      if (!found) c.reader.add(o.at("basis"), "unknown basis \"" + *basis + "\"; expected number or mass");
    }
  }
  o.finish();
  return d;
}

json distribution_to_json(const sv::SizeDistribution& d) {
  json j = std::visit(Overloaded{
                          [](const sv::UniformSize&) { return json::object(); },
                          [](const sv::NormalSize& n) { return json{{"mean_m", n.mean_m}, {"sd_m", n.sd_m}}; },
                          [](const sv::LogNormalSize& l) { return json{{"median_m", l.median_m}, {"sigma_ln", l.sigma_ln}}; },
                          [](const sv::SieveTableSize& t) {
                            json rows = json::array();
                            for (const sv::SieveFraction& f : t.fractions)
                              rows.push_back({{"lower_m", f.lower_m}, {"upper_m", f.upper_m}, {"mass_fraction", f.mass_fraction}});
                            return json{{"sieve_fractions", std::move(rows)}};
                          },
                      },
                      d.law);
  j["distribution"] = keyword_of(size_law_table(), d.law);
  if (!std::holds_alternative<sv::SieveTableSize>(d.law)) {
    j["min_m"] = d.min_m;
    j["max_m"] = d.max_m;
    j["basis"] = basis_keyword(d.basis);
  }
  return j;
}

sv::SizeClass parse_class(Obj& o, Ctx& c) {
  sv::SizeClass k;
  if (auto name = o.string("name", true)) {
    if (name->empty()) c.reader.add(o.at("name"), "must not be empty");
    k.name = *name;
  }
  if (o.has("diameter")) {
    if (o.has("diameter_m")) c.reader.add(o.pointer(), "give exactly one of diameter_m or diameter, not both");
    Obj d(c.reader, o.find("diameter"), o.at("diameter"));
    k.distribution = parse_distribution(d, c);
    // The class diameter is the distribution's mass median x50,3 (scene.h); while the distribution
    // has problems (reported by solver::validate under .../diameter) a placeholder keeps the other
    // checks quiet.
    if (k.distribution)
      k.diameter_m = sv::distribution_problems(*k.distribution).empty() ? sv::reference_diameter(*k.distribution) : 1.0;
  } else {
    k.diameter_m = o.number("diameter_m", kPositive, true).value_or(0.0);
  }
  const bool has_count = o.has("count");
  const bool has_fraction = o.has("mass_fraction");
  if (has_count && has_fraction) {
    c.reader.add(o.pointer(), "give exactly one of count or mass_fraction, not both");
  } else if (!has_count && !has_fraction && o.valid()) {
    c.reader.add(o.pointer(), "give one of count or mass_fraction");
  } else if (has_count) {
    if (auto n = o.integer("count", 1, kMaxParticles)) k.count = static_cast<int>(*n);
  } else if (has_fraction) {
    k.mass_fraction = o.number("mass_fraction", kUnitOpenClosed);
  }
  if (const json* shape = o.find("shape")) {
    Obj s(c.reader, shape, o.at("shape"));
    if (auto spec = parse_variant(s, c, shape_table())) k.shape = *spec;
  }
  o.finish();
  return k;
}

// Particles of one sphere of diameter d: m = rho pi d^3 / 6.
double sphere_mass_kg(double density_kg_m3, double diameter_m) {
  return density_kg_m3 * std::numbers::pi * diameter_m * diameter_m * diameter_m / 6.0;
}

sv::Particles parse_particles(Obj& o, Ctx& c) {
  sv::Particles p;
  p.density_kg_m3 = o.number_or("density_kg_m3", p.density_kg_m3, kPositive);
  p.total_mass_kg = o.number("total_mass_kg", kPositive);
  const bool total_mass_given = o.has("total_mass_kg");

  const std::size_t before = c.reader.problems.size();
  if (const json* classes = o.require("classes")) {
    const std::string pointer = o.at("classes");
    if (!classes->is_array()) {
      c.reader.add(pointer, std::string("expected an array of size classes, got ") + classes->type_name());
    } else if (classes->empty()) {
      c.reader.add(pointer, "needs at least one size class");
    } else {
      for (std::size_t i = 0; i < classes->size(); ++i) {
        Obj k(c.reader, &(*classes)[i], pointer + "/" + std::to_string(i));
        p.classes.push_back(parse_class(k, c));
      }
    }
  }
  c.class_count = p.classes.size();
  const bool classes_ok = c.reader.problems.size() == before && !p.classes.empty();

  if (classes_ok) {
    const std::string pointer = o.at("classes");
    std::map<std::string, std::size_t> first_with_name;
    for (std::size_t i = 0; i < p.classes.size(); ++i) {
      auto [it, inserted] = first_with_name.emplace(p.classes[i].name, i);
      if (!inserted) {
        c.reader.add(pointer + "/" + std::to_string(i) + "/name",
                     "duplicate class name \"" + p.classes[i].name + "\" (also class " + std::to_string(it->second) + ")");
      }
    }
    const bool by_fraction = p.classes.front().mass_fraction.has_value();
    bool mixed = false;
    for (std::size_t i = 1; i < p.classes.size() && !mixed; ++i) {
      if (p.classes[i].mass_fraction.has_value() != by_fraction) {
        c.reader.add(pointer + "/" + std::to_string(i),
                     "mixes count and mass_fraction; every class must use the same one as class 0");
        mixed = true;
      }
    }
    if (!mixed && by_fraction) {
      double sum = 0.0;
      for (const sv::SizeClass& k : p.classes) sum += *k.mass_fraction;
      if (std::fabs(sum - 1.0) > kFractionSumTolerance) {
        c.reader.add(pointer, "mass fractions sum to " + number_text(sum) + ", expected 1 (within 1e-9)");
      }
      if (!total_mass_given) {
        c.reader.add(o.at("total_mass_kg"), "required because the classes give mass_fraction");
      } else if (p.total_mass_kg) {
        double total = 0.0;
        for (std::size_t i = 0; i < p.classes.size(); ++i) {
          const sv::SizeClass& k = p.classes[i];
          // Clumps: their own particle mass (once their shape is buildable; else the sphere estimate,
          // the shape's problem is reported by solver::validate).
          const double m = std::holds_alternative<sv::SphereShape>(k.shape) || !sv::shape_problems(k.shape).empty() ||
                                   !(k.diameter_m > 0.0) || !(p.density_kg_m3 > 0.0)
                               ? sphere_mass_kg(p.density_kg_m3, k.diameter_m)
                               : sv::particle_mass(k, p.density_kg_m3);
          const double n = std::round(*k.mass_fraction * *p.total_mass_kg / m);
          if (n < 1.0) {
            c.reader.add(pointer + "/" + std::to_string(i) + "/mass_fraction",
                         "gives no particle (mass_fraction * total_mass_kg is below half a particle mass)");
          }
          total += n;
        }
        if (total > static_cast<double>(kMaxParticles)) {
          c.reader.add(o.at("total_mass_kg"), "gives " + number_text(total) + " particles, above the limit of " +
                                                  std::to_string(kMaxParticles));
        }
      }
    }
    if (!mixed && !by_fraction) {
      long long total = 0;
      for (const sv::SizeClass& k : p.classes) total += *k.count;
      if (total > kMaxParticles) {
        c.reader.add(pointer, "total particle count " + std::to_string(total) + " exceeds the limit of " +
                                  std::to_string(kMaxParticles));
      }
    }
  }

  if (const json* packing = o.find("packing")) {
    Obj s(c.reader, packing, o.at("packing"));
    if (auto spec = parse_variant(s, c, packing_table())) p.packing = std::move(*spec);
  }
  o.finish();
  return p;
}


// Normal laws (solver/scene.h NormalLawParams), selected by "normal_law" (default "linear").
sv::LinearSpringParams parse_linear_law(Obj& o, Ctx& c) {
  sv::LinearSpringParams p;
  p.tangential_stiffness_ratio = o.number_or("tangential_stiffness_ratio", p.tangential_stiffness_ratio, kPositive);
  const bool has_k = o.has("normal_stiffness_n_per_m");
  const bool has_t = o.has("collision_time_s");
  if (has_k == has_t && o.valid()) {
    c.reader.add(o.pointer(), std::string(has_k ? "give only one" : "give one") +
                                  " of normal_stiffness_n_per_m or collision_time_s");
  } else {
    p.normal_stiffness_n_per_m = o.number("normal_stiffness_n_per_m", kPositive);
    p.collision_time_s = o.number("collision_time_s", kPositive);
  }
  return p;
}

// Poisson ratio of an isotropic elastic solid: (-1, 0.5].
constexpr Range kPoisson{-1.0, 0.5, true, false};

sv::HertzMindlinParams parse_hertz_law(Obj& o, Ctx&) {
  sv::HertzMindlinParams p;
  p.youngs_modulus_pa = o.number("youngs_modulus_pa", kPositive, true).value_or(0.0);
  p.poisson_ratio = o.number("poisson_ratio", kPoisson, true).value_or(p.poisson_ratio);
  return p;
}

const std::vector<Alternative<sv::NormalLawParams>>& normal_law_table() {
  static const std::vector<Alternative<sv::NormalLawParams>> table{
      alternative<sv::NormalLawParams>(sv::LinearSpringParams::keyword, parse_linear_law),
      alternative<sv::NormalLawParams>(sv::HertzMindlinParams::keyword, parse_hertz_law)};
  return table;
}

sv::ContactParams parse_contact(Obj& o, Ctx& c) {
  sv::ContactParams p;
  p.restitution = o.number_or("restitution", p.restitution, kUnitOpenClosed);
  p.friction = o.number_or("friction", p.friction, kNonNegative);
  p.rolling_friction = o.number_or("rolling_friction", p.rolling_friction, kNonNegative);
  if (auto law = parse_variant(o, c, normal_law_table(), "normal_law", sv::LinearSpringParams::keyword)) p.law = *law;
  return p;
}

sv::Material parse_material(Obj& o, Ctx& c) {
  sv::Material m;
  for (auto [key, target] : {std::pair{"particle_particle", &m.particle_particle},
                             std::pair{"particle_wall", &m.particle_wall}}) {
    const json* v = o.require(key);
    if (v == nullptr) continue;
    Obj contact(c.reader, v, o.at(key));
    *target = parse_contact(contact, c);
  }
  m.clip_attractive_normal_force = o.boolean_or("clip_attractive_normal_force", m.clip_attractive_normal_force);
  o.finish();
  return m;
}


struct HoleRow {
  std::string_view keyword;
  sv::HoleShape shape;
};
constexpr HoleRow kHoleTable[] = {
    {"square", sv::HoleShape::square},
    {"round", sv::HoleShape::round},
    {"slotted", sv::HoleShape::slotted},
};

std::string_view hole_keyword(sv::HoleShape shape) {
  for (const HoleRow& row : kHoleTable) {
    if (row.shape == shape) return row.keyword;
  }
  throw std::logic_error("scene_json: hole shape without a keyword row");
}

sv::PunchedPlate parse_punched_plate(Obj& o, Ctx& c) {
  sv::PunchedPlate p;
  p.aperture_m = o.number("aperture_m", kPositive, true).value_or(0.0);
  p.bar_width_m = o.number("bar_width_m", kPositive, true).value_or(0.0);
  if (auto hole = o.string("hole")) {
    bool found = false;
    for (const HoleRow& row : kHoleTable) {
      if (row.keyword == *hole) {
        p.hole = row.shape;
        found = true;
      }
    }
    if (!found) c.reader.add(o.at("hole"), "unknown hole \"" + *hole + "\"; expected one of: square, round, slotted");
  }
  const bool has_slot = o.has("slot_length_m");
  if (p.hole == sv::HoleShape::slotted) {
    if (auto slot = o.number("slot_length_m", kPositive, true)) {
      p.slot_length_m = *slot;
      if (p.aperture_m > 0.0 && *slot < p.aperture_m) {
        c.reader.add(o.at("slot_length_m"), "must be >= aperture_m (" + number_text(p.aperture_m) + "), got " +
                                                number_text(*slot));
      }
    }
  } else if (has_slot) {
    c.reader.add(o.at("slot_length_m"), "only allowed with \"hole\": \"slotted\"");
  }
  return p;
}

sv::WovenWire parse_woven_wire(Obj& o, Ctx&) {
  sv::WovenWire w;
  w.aperture_m = o.number("aperture_m", kPositive, true).value_or(0.0);
  w.wire_diameter_m = o.number("wire_diameter_m", kPositive, true).value_or(0.0);
  return w;
}

const std::vector<Alternative<sv::DeckSurface>>& surface_table() {
  static const std::vector<Alternative<sv::DeckSurface>> table{
      alternative<sv::DeckSurface, sv::PunchedPlate>("punched_plate", &parse_punched_plate),
      alternative<sv::DeckSurface, sv::WovenWire>("woven_wire", &parse_woven_wire),
  };
  return table;
}

// Inclination strictly between -90 and 90 degrees: a vertical deck has no screening surface on top.
constexpr Range kInclinationDeg{-90.0, 90.0, true, true};
// Stroke / ellipse angles: any direction in the x-z plane.
constexpr Range kAngleDeg{-180.0, 180.0, false, false};

sv::Deck parse_deck(Obj& o, Ctx& c) {
  sv::Deck d;
  d.length_m = o.number_or("length_m", d.length_m, kPositive);
  d.width_m = o.number_or("width_m", d.width_m, kPositive);
  d.thickness_m = o.number_or("thickness_m", d.thickness_m, kPositive);
  if (auto deg = o.number("inclination_deg", kInclinationDeg)) d.inclination_rad = deg_to_rad(*deg);
  d.side_wall_height_m = o.number_or("side_wall_height_m", d.side_wall_height_m, kPositive);
  if (const json* surface = o.find("surface")) {
    Obj s(c.reader, surface, o.at("surface"));
    if (auto spec = parse_variant(s, c, surface_table())) d.surface = *spec;
  }
  o.finish();
  return d;
}


sv::LinearMotion parse_linear(Obj& o, Ctx&) {
  sv::LinearMotion m;
  m.frequency_hz = o.number_or("frequency_hz", m.frequency_hz, kPositive);
  m.amplitude_m = o.number_or("amplitude_m", m.amplitude_m, kNonNegative);
  if (auto deg = o.number("stroke_angle_deg", kAngleDeg)) m.stroke_angle_rad = deg_to_rad(*deg);
  return m;
}

sv::CircularMotion parse_circular(Obj& o, Ctx&) {
  sv::CircularMotion m;
  m.frequency_hz = o.number_or("frequency_hz", m.frequency_hz, kPositive);
  m.radius_m = o.number_or("radius_m", m.radius_m, kNonNegative);
  return m;
}

sv::EllipticalMotion parse_elliptical(Obj& o, Ctx& c) {
  sv::EllipticalMotion m;
  m.frequency_hz = o.number_or("frequency_hz", m.frequency_hz, kPositive);
  m.major_amplitude_m = o.number_or("major_amplitude_m", m.major_amplitude_m, kNonNegative);
  m.minor_amplitude_m = o.number_or("minor_amplitude_m", m.minor_amplitude_m, kNonNegative);
  if (auto deg = o.number("angle_deg", kAngleDeg)) m.angle_rad = deg_to_rad(*deg);
  if (m.minor_amplitude_m > m.major_amplitude_m) {
    c.reader.add(o.at("minor_amplitude_m"), "must be <= major_amplitude_m (" + number_text(m.major_amplitude_m) +
                                                "), got " + number_text(m.minor_amplitude_m));
  }
  return m;
}

const std::vector<Alternative<sv::DeckMotion>>& motion_table() {
  static const std::vector<Alternative<sv::DeckMotion>> table{
      alternative<sv::DeckMotion, sv::LinearMotion>("linear", &parse_linear),
      alternative<sv::DeckMotion, sv::CircularMotion>("circular", &parse_circular),
      alternative<sv::DeckMotion, sv::EllipticalMotion>("elliptical", &parse_elliptical),
  };
  return table;
}


// Time-step kinds are told apart by their single key, not by a "type".
struct TimeStepKind {
  std::string_view key;
  std::function<std::optional<sv::TimeStep>(Obj&)> parse;
};

const std::vector<TimeStepKind>& time_step_table() {
  static const std::vector<TimeStepKind> table{
      {"dt_s",
       [](Obj& o) -> std::optional<sv::TimeStep> {
         if (auto dt = o.number("dt_s", kPositive)) return sv::FixedTimeStep{*dt};
         return std::nullopt;
       }},
      {"fraction_of_contact_time",
       [](Obj& o) -> std::optional<sv::TimeStep> {
         if (auto f = o.number("fraction_of_contact_time", kPositive)) return sv::ContactTimeFraction{*f};
         return std::nullopt;
       }},
  };
  return table;
}

std::optional<sv::TimeStep> parse_time_step(Obj& o, Ctx& c) {
  if (!o.valid()) return std::nullopt;
  std::vector<const TimeStepKind*> present;
  std::string keys;
  for (const TimeStepKind& kind : time_step_table()) {
    if (o.has(kind.key)) present.push_back(&kind);
    keys += (keys.empty() ? "" : ", ") + std::string(kind.key);
  }
  std::optional<sv::TimeStep> result;
  if (present.size() != 1) {
    c.reader.add(o.pointer(), "give exactly one of: " + keys);
  } else {
    result = present.front()->parse(o);
  }
  o.finish();
  return result;
}

// "resolution": "fixed" (default, run as given) | "auto" (default tolerance) |
//   {"mode": "auto"|"fixed", "tolerance_max_abs_delta_r": 0.02, "study": "sweep name",
//    "pilot_seeds": 3, "pilot_time_s": 0.5}   (solver/scene.h AutoResolution, jobs/analysis/auto_resolution.h)
void parse_resolution(const json& value, const std::string& pointer, sv::RunControl& r, Ctx& c) {
  auto mode_of = [&](const std::string& mode, const std::string& at) {
    if (mode == "auto") return true;
    if (mode != "fixed") c.reader.add(at, "unknown resolution mode \"" + mode + "\"; expected auto or fixed");
    return false;
  };
  if (value.is_string()) {
    if (mode_of(value.get<std::string>(), pointer)) r.resolution = sv::AutoResolution{};
    return;
  }
  Obj o(c.reader, &value, pointer);
  if (!o.valid()) return;
  sv::AutoResolution a;
  const std::optional<std::string> mode = o.string("mode");
  if (!mode) c.reader.add(pointer + "/mode", "required: auto or fixed");
  const bool is_auto = mode && mode_of(*mode, o.at("mode"));
  a.tolerance_max_abs_delta_r = o.number_or("tolerance_max_abs_delta_r", a.tolerance_max_abs_delta_r, kPositive);
  if (auto study = o.string("study")) a.study = *study;
  if (auto seeds = o.integer("pilot_seeds", 1, 16)) a.pilot_seeds = static_cast<int>(*seeds);
  a.pilot_time_s = o.number_or("pilot_time_s", a.pilot_time_s, kNonNegative);
  o.finish();
  if (is_auto) r.resolution = a;
}

sv::RunControl parse_run(Obj& o, Ctx& c) {
  sv::RunControl r;
  r.settle_time_s = o.number_or("settle_time_s", r.settle_time_s, kNonNegative);
  r.simulated_time_s = o.number_or("simulated_time_s", r.simulated_time_s, kPositive);
  r.output_interval_s = o.number_or("output_interval_s", r.output_interval_s, kPositive);
  if (const json* ts = o.find("time_step")) {
    Obj t(c.reader, ts, o.at("time_step"));
    if (auto step = parse_time_step(t, c)) r.time_step = *step;
  }
  r.allow_unsafe_time_step = o.boolean_or("allow_unsafe_time_step", r.allow_unsafe_time_step);
  // Seeds are limited to the signed 64-bit range the results database stores.
  if (auto seed = o.integer("seed", 0, std::numeric_limits<std::int64_t>::max())) {
    r.seed = static_cast<std::uint64_t>(*seed);
  }
  r.neighbor_skin_m = o.number("neighbor_skin_m", kPositive);
  r.deletion_depth_m = o.number_or("deletion_depth_m", r.deletion_depth_m, kPositive);
  if (auto name = o.string("integrator")) {
    if (auto kind = sv::integrator_from_name(*name)) {
      r.integrator = *kind;
    } else {
      c.reader.add(o.at("integrator"),
                   "unknown integrator \"" + *name + "\"; expected one of: " + sv::integrator_name_list());
    }
  }
  if (const json* res = o.find("resolution")) parse_resolution(*res, o.at("resolution"), r, c);
  if (auto threads = o.integer("threads", 1, sv::kMaxThreads)) r.threads = static_cast<int>(*threads);
  o.finish();
  return r;
}


// "output": {"sieve_intervals_m": [edges ascending]} (solver/scene.h OutputSpec; order and
// coverage are solver::validate's).
sv::OutputSpec parse_output(Obj& o, Ctx& c) {
  sv::OutputSpec out;
  if (const json* edges = o.find("sieve_intervals_m")) {
    const std::string pointer = o.at("sieve_intervals_m");
    if (!edges->is_array()) {
      c.reader.add(pointer, std::string("expected an array of interval edges in metres, got ") + edges->type_name());
    } else {
      for (std::size_t j = 0; j < edges->size(); ++j)
        out.sieve_intervals_m.push_back(
            read_number(c.reader, (*edges)[j], pointer + "/" + std::to_string(j), kPositive).value_or(0.0));
    }
  }
  o.finish();
  return out;
}

sv::Scene parse_structure(const json& document, Ctx& c) {
  sv::Scene s;
  Obj root(c.reader, &document, "");
  if (!root.valid()) return s;
  if (auto name = root.string("name")) {
    if (name->empty()) c.reader.add(root.at("name"), "must not be empty");
    s.name = *name;
  }
  if (const json* v = root.require("particles")) {
    Obj o(c.reader, v, root.at("particles"));
    if (o.valid()) s.particles = parse_particles(o, c);
  }
  if (const json* v = root.require("material")) {
    Obj o(c.reader, v, root.at("material"));
    if (o.valid()) s.material = parse_material(o, c);
  }
  if (const json* v = root.find("deck")) {
    Obj o(c.reader, v, root.at("deck"));
    if (o.valid()) s.deck = parse_deck(o, c);
  }
  if (const json* v = root.find("motion")) {
    Obj o(c.reader, v, root.at("motion"));
    if (auto m = parse_variant(o, c, motion_table())) s.motion = *m;
  }
  if (const json* v = root.find("run")) {
    Obj o(c.reader, v, root.at("run"));
    if (o.valid()) s.run = parse_run(o, c);
  }
  if (const json* v = root.find("output")) {
    Obj o(c.reader, v, root.at("output"));
    if (o.valid()) s.output = parse_output(o, c);
  }
  s.gravity_m_s2 = root.number_or("gravity_m_s2", s.gravity_m_s2, kNonNegative);
  root.finish();
  return s;
}


// "normal_law" is written only for laws other than the default (linear scenes keep their text).
json contact_to_json(const sv::ContactParams& p) {
  json j{{"restitution", p.restitution}, {"friction", p.friction}, {"rolling_friction", p.rolling_friction}};
  std::visit(Overloaded{[&](const sv::LinearSpringParams& l) {
                          j["tangential_stiffness_ratio"] = l.tangential_stiffness_ratio;
                          if (l.normal_stiffness_n_per_m) j["normal_stiffness_n_per_m"] = *l.normal_stiffness_n_per_m;
                          if (l.collision_time_s) j["collision_time_s"] = *l.collision_time_s;
                        },
                        [&](const sv::HertzMindlinParams& h) {
                          j["normal_law"] = keyword_of(normal_law_table(), p.law);
                          j["youngs_modulus_pa"] = h.youngs_modulus_pa;
                          j["poisson_ratio"] = h.poisson_ratio;
                        }},
             p.law);
  return j;
}

json particles_to_json(const sv::Particles& p) {
  json classes = json::array();
  for (const sv::SizeClass& k : p.classes) {
    json c{{"name", k.name}};
    if (k.distribution) c["diameter"] = distribution_to_json(*k.distribution);
    else c["diameter_m"] = k.diameter_m;
    if (k.count) c["count"] = *k.count;
    if (k.mass_fraction) c["mass_fraction"] = *k.mass_fraction;
    json shape = std::visit(
        Overloaded{
            [](const sv::SphereShape&) { return json::object(); },
            [](const sv::RodShape& r) { return json{{"aspect_ratio", r.aspect_ratio}, {"sphere_count", r.sphere_count}}; },
            [](const sv::DiscShape& d) {
              return json{{"aspect_ratio", d.aspect_ratio}, {"spheres_across", d.spheres_across}};
            },
            [](const sv::CuboidShape& cube) {
              return json{{"spheres_x", cube.nx}, {"spheres_y", cube.ny}, {"spheres_z", cube.nz}, {"spacing_ratio", cube.spacing_ratio}};
            },
            [](const sv::TetrahedronShape& t) { return json{{"spacing_ratio", t.spacing_ratio}}; },
            [](const sv::DumbbellShape& d) { return json{{"spacing_ratio", d.spacing_ratio}}; },
            [](const sv::UserClumpShape& u) {
              json members = json::array();
              for (const sv::ClumpMember& m : u.members)
                members.push_back({{"offset_rel", json::array({m.x, m.y, m.z})}, {"radius_rel", m.radius}});
              return json{{"members", std::move(members)}};
            },
        },
        k.shape);
    shape["type"] = keyword_of(shape_table(), k.shape);
    c["shape"] = std::move(shape);
    classes.push_back(std::move(c));
  }
  json packing = std::visit(
      Overloaded{
          [](const sv::RandomPacking& r) {
            json j{{"z_min_m", r.z_min_m}, {"min_gap_m", r.min_gap_m},
                   {"max_attempts_per_particle", r.max_attempts_per_particle}};
            if (r.z_max_m) j["z_max_m"] = *r.z_max_m;
            return j;
          },
          [](const sv::ImportedPacking& imported) {
            // Orientation and velocity columns only when some particle has them (so the canonical
            // JSON and case key of a plain position packing stay as they were).
            bool full = false;
            for (const sv::PlacedParticle& q : imported.particles) {
              const sv::PlacedParticle plain{q.id, q.size_class, q.diameter_m, q.x_m, q.y_m, q.z_m};
              for (const auto field : kExtraFields) full = full || q.*field != plain.*field;
            }
            json rows = json::array();
            for (const sv::PlacedParticle& q : imported.particles) {
              json row = json::array({q.id, q.size_class + 1, q.diameter_m, q.x_m, q.y_m, q.z_m});
              if (full)
                for (const auto field : kExtraFields) row.push_back(q.*field);
              rows.push_back(std::move(row));
            }
            return json{{"source", imported.source},
                        {"columns", full ? kPackingColumnsFull : kPackingColumns},
                        {"particles", std::move(rows)}};
          },
          [](const sv::StatePacking& state) { return json{{"source", state.source}, {"text", state.text}}; },
      },
      p.packing);
  packing["type"] = keyword_of(packing_table(), p.packing);
  json j{{"density_kg_m3", p.density_kg_m3}, {"classes", std::move(classes)}, {"packing", std::move(packing)}};
  if (p.total_mass_kg) j["total_mass_kg"] = *p.total_mass_kg;
  return j;
}

json deck_to_json(const sv::Deck& d) {
  json surface = std::visit(Overloaded{
                                [](const sv::PunchedPlate& p) {
                                  json j{{"aperture_m", p.aperture_m},
                                         {"bar_width_m", p.bar_width_m},
                                         {"hole", hole_keyword(p.hole)}};
                                  if (p.hole == sv::HoleShape::slotted) j["slot_length_m"] = p.slot_length_m;
                                  return j;
                                },
                                [](const sv::WovenWire& w) {
                                  return json{{"aperture_m", w.aperture_m}, {"wire_diameter_m", w.wire_diameter_m}};
                                },
                            },
                            d.surface);
  surface["type"] = keyword_of(surface_table(), d.surface);
  return json{{"length_m", d.length_m},
              {"width_m", d.width_m},
              {"thickness_m", d.thickness_m},
              {"inclination_deg", rad_to_deg(d.inclination_rad)},
              {"side_wall_height_m", d.side_wall_height_m},
              {"surface", std::move(surface)}};
}

json motion_to_json(const sv::DeckMotion& motion) {
  json j = std::visit(Overloaded{
                          [](const sv::LinearMotion& m) {
                            return json{{"frequency_hz", m.frequency_hz},
                                        {"amplitude_m", m.amplitude_m},
                                        {"stroke_angle_deg", rad_to_deg(m.stroke_angle_rad)}};
                          },
                          [](const sv::CircularMotion& m) {
                            return json{{"frequency_hz", m.frequency_hz}, {"radius_m", m.radius_m}};
                          },
                          [](const sv::EllipticalMotion& m) {
                            return json{{"frequency_hz", m.frequency_hz},
                                        {"major_amplitude_m", m.major_amplitude_m},
                                        {"minor_amplitude_m", m.minor_amplitude_m},
                                        {"angle_deg", rad_to_deg(m.angle_rad)}};
                          },
                      },
                      motion);
  j["type"] = keyword_of(motion_table(), motion);
  return j;
}

json run_to_json(const sv::RunControl& r) {
  json time_step = std::visit(
      Overloaded{
          [](const sv::FixedTimeStep& t) { return json{{"dt_s", t.dt_s}}; },
          [](const sv::ContactTimeFraction& t) { return json{{"fraction_of_contact_time", t.fraction}}; },
      },
      r.time_step);
  json j{{"settle_time_s", r.settle_time_s},
         {"simulated_time_s", r.simulated_time_s},
         {"output_interval_s", r.output_interval_s},
         {"time_step", std::move(time_step)},
         {"allow_unsafe_time_step", r.allow_unsafe_time_step},
         {"seed", r.seed},
         {"deletion_depth_m", r.deletion_depth_m}};
  if (r.neighbor_skin_m) j["neighbor_skin_m"] = *r.neighbor_skin_m;
  // The default scheme is omitted so that the canonical JSON (and the case key, canonical.h) of a
  // scene that does not choose an integrator is the same as before the key existed.
  if (r.integrator != sv::IntegratorKind::velocity_verlet)
    j["integrator"] = std::string(sv::integrator_name(r.integrator));
  // Omitted when fixed (the default), for the same reason.
  if (const auto& a = r.resolution)
    j["resolution"] = {{"mode", "auto"},
                       {"tolerance_max_abs_delta_r", a->tolerance_max_abs_delta_r},
                       {"study", a->study},
                       {"pilot_seeds", a->pilot_seeds},
                       {"pilot_time_s", a->pilot_time_s}};
  if (r.threads != 1) j["threads"] = r.threads;  // omitted when 1 (the default), as the integrator
  return j;
}

// solver::validate names imported particles' fields (".../particles/7/x_m"); in this layout a
// particle is a row [id, type, d_m, x_m, y_m, z_m], or a line of the CSV file named by "path".
void relocate_packing_problem(Problem& problem, const json& document) {
  static const std::string kPrefix = "/particles/packing/particles/";
  static const std::map<std::string, std::size_t> kColumnOfField{
      {"id", 0}, {"size_class", 1}, {"diameter_m", 2}, {"x_m", 3}, {"y_m", 4}, {"z_m", 5}};
  if (problem.pointer.rfind(kPrefix, 0) != 0) return;
  const std::string rest = problem.pointer.substr(kPrefix.size());
  const std::size_t slash = rest.find('/');
  if (slash == std::string::npos) return;
  const std::string row = rest.substr(0, slash);
  const auto column = kColumnOfField.find(rest.substr(slash + 1));
  if (column == kColumnOfField.end()) return;
  const json* packing = nullptr;
  if (auto p = document.find("particles"); p != document.end() && p->is_object()) {
    if (auto q = p->find("packing"); q != p->end() && q->is_object()) packing = &*q;
  }
  if (packing != nullptr && packing->value("type", "") == "csv") {
    problem.message = "particle " + std::to_string(std::stoul(row) + 1) + " of the file (" + column->first +
                      "): " + problem.message;
    problem.pointer = "/particles/packing/path";
  } else {
    problem.pointer = kPrefix + row + "/" + std::to_string(column->second);
  }
}

}  // namespace

solver::Scene parse_scene(const nlohmann::json& document, const ParseOptions& options) {
  Reader reader;
  Ctx ctx{reader, options};
  solver::Scene scene = parse_structure(document, ctx);
  if (reader.problems.empty() && options.validate_physics) {
    reader.problems = solver::validate(scene);
    for (Problem& p : reader.problems) relocate_packing_problem(p, document);
  }
  if (!reader.problems.empty()) throw ProblemsError(std::move(reader.problems));
  return scene;
}

solver::Scene parse_scene_text(std::string_view text, const ParseOptions& options) {
  return parse_scene(parse_json_text(text), options);
}

nlohmann::json scene_to_json(const solver::Scene& scene) {
  json j{{"name", scene.name},
              {"particles", particles_to_json(scene.particles)},
              {"material",
               {{"particle_particle", contact_to_json(scene.material.particle_particle)},
                {"particle_wall", contact_to_json(scene.material.particle_wall)},
                {"clip_attractive_normal_force", scene.material.clip_attractive_normal_force}}},
              {"deck", deck_to_json(scene.deck)},
              {"motion", motion_to_json(scene.motion)},
              {"run", run_to_json(scene.run)},
              {"gravity_m_s2", scene.gravity_m_s2}};
  // Omitted when empty, so that the canonical JSON (and case key) of existing scenes is unchanged.
  if (!scene.output.sieve_intervals_m.empty()) j["output"] = {{"sieve_intervals_m", scene.output.sieve_intervals_m}};
  return j;
}

nlohmann::json canonical_scene(const nlohmann::json& document, const ParseOptions& options) {
  return scene_to_json(parse_scene(document, options));
}

bool is_unknown_key_problem(const Problem& problem) {
  return problem.message.rfind(kUnknownKeyMessage, 0) == 0;
}

}  // namespace sievebench::jobs
