#include "cli/vtk_output.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>
#include <type_traits>
#include <variant>

#include "jobs/io/atomic_file.h"
#include "jobs/io/csv.h"
#include "solver/deck/deck_geometry.h"
#include "solver/deck/deck_motion.h"

namespace sievebench::cli {
namespace {

static_assert(std::endian::native == std::endian::little, "the .vtp writer declares LittleEndian");

// One DataArray of the appended block: its XML attributes and its raw bytes.
struct Array {
  std::string name, type;  // type: Float32, Int32
  int components = 1;
  std::string bytes;
};

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

Array floats(std::string name, int components, const std::vector<const std::vector<double>*>& columns) {
  Array a{std::move(name), "Float32", components, {}};
  const std::size_t n = columns.empty() ? 0 : columns.front()->size();
  a.bytes.reserve(n * columns.size() * 4);
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto* c : columns) put(a.bytes, static_cast<float>((*c)[i]));
  }
  return a;
}

Array ints(std::string name, const std::vector<int>& v) {
  Array a{std::move(name), "Int32", 1, {}};
  for (int x : v) put(a.bytes, static_cast<std::int32_t>(x));
  return a;
}

// Polydata pieces: points, then vertex / line / polygon cells as (connectivity, offsets).
struct Cells {
  std::vector<int> connectivity, offsets;
  void add(std::initializer_list<int> ids) {
    connectivity.insert(connectivity.end(), ids);
    offsets.push_back(static_cast<int>(connectivity.size()));
  }
  void add(const std::vector<int>& ids) {
    connectivity.insert(connectivity.end(), ids.begin(), ids.end());
    offsets.push_back(static_cast<int>(connectivity.size()));
  }
  std::size_t size() const { return offsets.size(); }
};

struct Polydata {
  std::vector<double> x, y, z;
  Cells verts, lines, polys;
  std::vector<Array> point_data;
  std::vector<int> line_part, poly_part;  // cell field "part" (lines, then polygons: VTK cell order)
  double time_s = std::nan("");
  int point(double px, double py, double pz) {
    x.push_back(px), y.push_back(py), z.push_back(pz);
    return static_cast<int>(x.size()) - 1;
  }
};

std::string to_vtp(const Polydata& pd) {
  std::ostringstream xml;
  std::string data;  // the appended block: per array a UInt64 byte count, then the bytes
  const auto array = [&](const Array& a, const char* indent) {
    xml << indent << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\""
        << a.components << "\" format=\"appended\" offset=\"" << data.size() << "\"/>\n";
    put(data, static_cast<std::uint64_t>(a.bytes.size()));
    data += a.bytes;
  };
  const auto cells = [&](const char* tag, const Cells& c) {
    xml << "      <" << tag << ">\n";
    array(ints("connectivity", c.connectivity), "        ");
    array(ints("offsets", c.offsets), "        ");
    xml << "      </" << tag << ">\n";
  };
  xml << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <PolyData>\n";
  if (std::isfinite(pd.time_s)) {
    // Field data inline (ASCII, one value): readers show it as the time of the piece.
    xml << "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
        << jobs::round_trip_text(pd.time_s) << "</DataArray>\n    </FieldData>\n";
  }
  xml << "    <Piece NumberOfPoints=\"" << pd.x.size() << "\" NumberOfVerts=\"" << pd.verts.size()
      << "\" NumberOfLines=\"" << pd.lines.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << pd.polys.size()
      << "\">\n";
  xml << "      <PointData>\n";
  for (const Array& a : pd.point_data) array(a, "        ");
  xml << "      </PointData>\n";
  xml << "      <CellData>\n";
  if (!pd.line_part.empty() || !pd.poly_part.empty()) {
    std::vector<int> part(pd.verts.size(), -1);
    part.insert(part.end(), pd.line_part.begin(), pd.line_part.end());
    part.insert(part.end(), pd.poly_part.begin(), pd.poly_part.end());
    array(ints("part", part), "        ");
  }
  xml << "      </CellData>\n";
  xml << "      <Points>\n";
  array(floats("Points", 3, {&pd.x, &pd.y, &pd.z}), "        ");
  xml << "      </Points>\n";
  cells("Verts", pd.verts);
  cells("Lines", pd.lines);
  cells("Strips", Cells{});
  cells("Polys", pd.polys);
  xml << "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::string out = xml.str();
  out += data;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

// Axis-aligned rectangle outline / polygon helpers on the deck (z fixed).
std::vector<int> rectangle(Polydata& pd, double x0, double y0, double x1, double y1, double z) {
  return {pd.point(x0, y0, z), pd.point(x1, y0, z), pd.point(x1, y1, z), pd.point(x0, y1, z)};
}

// Aperture outlines are drawn only up to this many cells (a 1 m deck of 1 mm holes would add 10^6
// polygons per frame); above it the deck face alone is drawn.
constexpr double kMaxDrawnCells = 40000;

}  // namespace

std::string vtp_particles(const solver::Frame& f) {
  Polydata pd;
  pd.time_s = f.t_s;
  pd.x = f.x_m, pd.y = f.y_m, pd.z = f.z_m;
  for (std::size_t i = 0; i < f.x_m.size(); ++i) pd.verts.add({static_cast<int>(i)});
  pd.point_data.push_back(floats("radius_m", 1, {&f.radius_m}));
  pd.point_data.push_back(ints("size_class", f.size_class));
  pd.point_data.push_back(ints("id", f.id));
  pd.point_data.push_back(floats("velocity_m_s", 3, {&f.vx_m_s, &f.vy_m_s, &f.vz_m_s}));
  pd.point_data.push_back(floats("angular_velocity_rad_s", 3, {&f.wx_rad_s, &f.wy_rad_s, &f.wz_rad_s}));
  pd.point_data.push_back(floats("orientation", 4, {&f.qw, &f.qx, &f.qy, &f.qz}));
  return to_vtp(pd);
}

std::string vtp_deck(const solver::Deck& deck, const solver::DeckMotion& motion, const solver::Frame& f) {
  Polydata pd;
  pd.time_s = f.t_s;
  const double hx = deck.length_m / 2, hy = deck.width_m / 2;
  const double bottom = -solver::deck_depth(deck), top = deck.side_wall_height_m;
  pd.polys.add(rectangle(pd, -hx, -hy, hx, hy, 0.0));
  pd.poly_part.push_back(0);
  // Side walls x = -+L/2, y = -+W/2 from the underside up to the side-wall height.
  pd.polys.add({pd.point(-hx, -hy, bottom), pd.point(-hx, hy, bottom), pd.point(-hx, hy, top), pd.point(-hx, -hy, top)});
  pd.polys.add({pd.point(hx, -hy, bottom), pd.point(hx, hy, bottom), pd.point(hx, hy, top), pd.point(hx, -hy, top)});
  pd.polys.add({pd.point(-hx, -hy, bottom), pd.point(hx, -hy, bottom), pd.point(hx, -hy, top), pd.point(-hx, -hy, top)});
  pd.polys.add({pd.point(-hx, hy, bottom), pd.point(hx, hy, bottom), pd.point(hx, hy, top), pd.point(-hx, hy, top)});
  pd.poly_part.insert(pd.poly_part.end(), 4, 1);
  const solver::DeckGeometry g = solver::make_deck_geometry(deck);
  std::visit(
      [&](const auto& geo) {
        using G = std::decay_t<decltype(geo)>;
        if constexpr (std::is_same_v<G, solver::PlateGeometry>) {
          if (static_cast<double>(geo.nx) * geo.ny > kMaxDrawnCells) return;
          for (int i = 0; i < geo.nx; ++i) {
            for (int j = 0; j < geo.ny; ++j) {
              const double cx = geo.x0 + (i + 0.5) * geo.pitch_x, cy = geo.y0 + (j + 0.5) * geo.pitch_y;
              std::vector<int> loop;
              if (geo.hole == solver::HoleShape::round) {
                for (int k = 0; k < 16; ++k) {
                  const double a = 2.0 * std::numbers::pi * k / 16.0;
                  loop.push_back(pd.point(cx + geo.radius * std::cos(a), cy + geo.radius * std::sin(a), 0.0));
                }
              } else {
                loop = rectangle(pd, cx - geo.half_x, cy - geo.half_y, cx + geo.half_x, cy + geo.half_y, 0.0);
              }
              loop.push_back(loop.front());
              pd.lines.add(loop);
              pd.line_part.push_back(2);
            }
          }
        } else {
          if (static_cast<double>(geo.nx) * geo.ny > kMaxDrawnCells) return;
          const double y_end = geo.y0 + geo.ny * geo.pitch, x_end = geo.x0 + geo.nx * geo.pitch;
          const double z_along_x = -geo.wire_radius, z_along_y = -3.0 * geo.wire_radius;  // axes (deck_geometry.h)
          for (int k = 0; k <= geo.ny; ++k) {
            const double y = geo.y0 + k * geo.pitch;
            pd.lines.add({pd.point(geo.x0, y, z_along_x), pd.point(x_end, y, z_along_x)});
            pd.line_part.push_back(3);
          }
          for (int k = 0; k <= geo.nx; ++k) {
            const double x = geo.x0 + k * geo.pitch;
            pd.lines.add({pd.point(x, geo.y0, z_along_y), pd.point(x, y_end, z_along_y)});
            pd.line_part.push_back(3);
          }
        }
      },
      g);
  // The deck moves rigidly by X(t) from t = 0, the start of vibration (frames are vibration time).
  const solver::Vec3 X = solver::kinematics(motion, f.t_s).displacement;
  for (std::size_t i = 0; i < pd.x.size(); ++i) {
    pd.x[i] += X.x(), pd.y[i] += X.y(), pd.z[i] += X.z();
  }
  return to_vtp(pd);
}

void PassageTracker::observe(const solver::Frame& f) {
  // Mean of the spheres of each particle id (a clump's members share its id): its centre, the
  // centroid of the members for a clump.
  std::map<int, std::array<double, 4>> sum;  // x, y, z, count
  for (std::size_t i = 0; i < f.id.size(); ++i) {
    auto& a = sum[f.id[i]];
    a[0] += f.x_m[i], a[1] += f.y_m[i], a[2] += f.z_m[i], a[3] += 1.0;
  }
  for (const auto& [id, a] : sum) last_seen_[id] = {a[0] / a[3], a[1] / a[3], a[2] / a[3], f.t_s};
}

std::string PassageTracker::vtp(const std::vector<solver::PassageEvent>& passages) const {
  Polydata pd;
  std::vector<double> t, seen;
  std::vector<int> id, cls, contacts;
  for (const auto& p : passages) {
    const auto it = last_seen_.find(p.particle_id);
    if (it == last_seen_.end()) continue;  // passed before the first frame
    const auto& [x, y, z, ts] = it->second;
    pd.verts.add({pd.point(x, y, z)});
    t.push_back(p.t_s);
    seen.push_back(ts);
    id.push_back(p.particle_id);
    cls.push_back(p.size_class);
    contacts.push_back(p.deck_contacts);
  }
  pd.point_data.push_back(floats("t_s", 1, {&t}));
  pd.point_data.push_back(floats("seen_t_s", 1, {&seen}));
  pd.point_data.push_back(ints("id", id));
  pd.point_data.push_back(ints("size_class", cls));
  pd.point_data.push_back(ints("deck_contacts", contacts));
  return to_vtp(pd);
}

VtpFrameFiles write_vtp_frame(const std::filesystem::path& dir, int index, const solver::Deck& deck,
                              const solver::DeckMotion& motion, const solver::Frame& frame) {
  std::ostringstream n;
  n << std::setw(6) << std::setfill('0') << index;
  VtpFrameFiles f{frame.t_s, "frame_" + n.str() + ".vtp", "deck_" + n.str() + ".vtp"};
  jobs::write_file_atomic(dir / f.particles, vtp_particles(frame));
  jobs::write_file_atomic(dir / f.deck, vtp_deck(deck, motion, frame));
  return f;
}

void write_pvd(const std::filesystem::path& dir, const std::vector<VtpFrameFiles>& frames) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
    << "  <Collection>\n";
  // File names are ours (frame_/deck_ + digits): nothing to escape.
  for (const auto& f : frames) {
    x << "    <DataSet timestep=\"" << jobs::round_trip_text(f.t_s) << "\" part=\"0\" file=\"" << f.particles << "\"/>\n"
      << "    <DataSet timestep=\"" << jobs::round_trip_text(f.t_s) << "\" part=\"1\" file=\"" << f.deck << "\"/>\n";
  }
  x << "  </Collection>\n</VTKFile>\n";
  jobs::write_file_atomic(dir / "frames.pvd", x.str());
}

}  // namespace sievebench::cli
