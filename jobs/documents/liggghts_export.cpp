#include "jobs/documents/liggghts_export.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "jobs/io/atomic_file.h"
#include "jobs/io/problem.h"
#include "solver/deck/deck_geometry.h"
#include "solver/deck/deck_motion.h"
#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/material.h"
#include "solver/simulation.h"
#include "solver/time_step.h"
#include "sievebench/version.h"

namespace sievebench::jobs {

namespace {

using Vertex = std::array<double, 3>;
using Tri = std::array<int, 3>;

constexpr double kPi = std::numbers::pi;

void check_segments(int n, const char* pointer, std::vector<Problem>& problems) {
  if (n < 8 || n % 4 != 0)
    problems.push_back({pointer, "polygon segments must be a multiple of 4 and >= 8, got " + std::to_string(n), {}});
}

// Sorted coordinates with values closer than `tol` merged (the first one kept).
std::vector<double> grid_lines(std::vector<double> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v)
    if (out.empty() || x - out.back() > tol) out.push_back(x);
  return out;
}

// Top face (z = 0) of a punched plate as a planar triangulation, every triangle counter-clockwise
// seen from +z; vertices carry z = 0.
void plate_top_face(const solver::Deck& deck, const solver::PlateGeometry& g, int segments, TriangleMesh& m) {
  const double hl = 0.5 * deck.length_m, hw = 0.5 * deck.width_m;
  const double tol = 1e-9 * std::max(deck.length_m, deck.width_m);
  const bool round = g.hole == solver::HoleShape::round;
  std::vector<double> xs = {-hl, hl}, ys = {-hw, hw};
  for (int i = 0; i <= g.nx; ++i) {
    const double x = g.x0 + i * g.pitch_x;
    if (round) {
      xs.push_back(x);
    } else if (i < g.nx) {
      xs.push_back(x + 0.5 * g.pitch_x - g.half_x);
      xs.push_back(x + 0.5 * g.pitch_x + g.half_x);
    }
  }
  for (int j = 0; j <= g.ny; ++j) {
    const double y = g.y0 + j * g.pitch_y;
    if (round) {
      ys.push_back(y);
    } else if (j < g.ny) {
      ys.push_back(y + 0.5 * g.pitch_y - g.half_y);
      ys.push_back(y + 0.5 * g.pitch_y + g.half_y);
    }
  }
  xs = grid_lines(xs, tol);
  ys = grid_lines(ys, tol);
  const int nxl = static_cast<int>(xs.size()), nyl = static_cast<int>(ys.size());
  auto grid_vertex = [nyl](int i, int j) { return i * nyl + j; };
  for (int i = 0; i < nxl; ++i)
    for (int j = 0; j < nyl; ++j) m.vertices.push_back({xs[i], ys[j], 0.0});

  // Hole-cell index containing a point, or -1.
  auto cell_of = [](double x, double x0, double pitch, int n) {
    const int i = static_cast<int>(std::floor((x - x0) / pitch));
    return (i >= 0 && i < n) ? i : -1;
  };
  const double apothem = g.radius;
  const double circum = apothem / std::cos(kPi / segments);
  for (int i = 0; i + 1 < nxl; ++i) {
    for (int j = 0; j + 1 < nyl; ++j) {
      const int v00 = grid_vertex(i, j), v10 = grid_vertex(i + 1, j), v11 = grid_vertex(i + 1, j + 1),
                v01 = grid_vertex(i, j + 1);
      const double xc = 0.5 * (xs[i] + xs[i + 1]), yc = 0.5 * (ys[j] + ys[j + 1]);
      const int ci = cell_of(xc, g.x0, g.pitch_x, g.nx), cj = cell_of(yc, g.y0, g.pitch_y, g.ny);
      const bool in_block = ci >= 0 && cj >= 0;
      if (!round) {
        const double hx = g.x0 + (ci + 0.5) * g.pitch_x, hy = g.y0 + (cj + 0.5) * g.pitch_y;
        if (in_block && std::abs(xc - hx) < g.half_x && std::abs(yc - hy) < g.half_y) continue;  // the hole
        m.triangles.push_back({v00, v10, v11});
        m.triangles.push_back({v00, v11, v01});
        continue;
      }
      if (!in_block) {
        m.triangles.push_back({v00, v10, v11});
        m.triangles.push_back({v00, v11, v01});
        continue;
      }
      // Annulus between the cell square and a regular N-gon (vertices at angles (k + 1/2) 2 pi / N,
      // so flats face +-x and +-y). Corner q sits at 45 + 90 q degrees; polygon edge k (midpoint
      // angle (k + 1) 2 pi / N) is fanned from the corner of its quadrant [90 q, 90 (q + 1)), and a
      // triangle (C_q, C_q+1, v) closes the gap at each quadrant change.
      const int corner[4] = {v11, v01, v00, v10};
      const int base = static_cast<int>(m.vertices.size());
      for (int k = 0; k < segments; ++k) {
        const double a = (k + 0.5) * 2.0 * kPi / segments;
        m.vertices.push_back({xc + circum * std::cos(a), yc + circum * std::sin(a), 0.0});
      }
      auto quadrant = [segments](int k) { return ((4 * (k + 1)) / segments) % 4; };
      for (int k = 0; k < segments; ++k) {
        const int a = base + k, b = base + (k + 1) % segments;
        m.triangles.push_back({corner[quadrant(k)], b, a});
        const int k_next = (k + 1) % segments;
        if (quadrant(k_next) != quadrant(k))
          m.triangles.push_back({corner[quadrant(k)], corner[quadrant(k_next)], b});
      }
    }
  }
}

// Closed solid from a planar top face at z = 0: the bottom face at z = -depth (mirror order) and
// one wall quad per boundary edge of the top face (rim and hole walls alike).
void extrude_top_face(TriangleMesh& m, double depth) {
  const int n = static_cast<int>(m.vertices.size());
  for (int v = 0; v < n; ++v) m.vertices.push_back({m.vertices[v][0], m.vertices[v][1], -depth});
  const std::vector<Tri> top = m.triangles;
  std::map<std::pair<int, int>, int> directed;
  for (const Tri& t : top)
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  for (const Tri& t : top) m.triangles.push_back({t[0] + n, t[2] + n, t[1] + n});
  for (const auto& [edge, count] : directed) {
    const auto [a, b] = edge;
    if (directed.count({b, a})) continue;  // interior edge
    m.triangles.push_back({b, a, a + n});
    m.triangles.push_back({b, a + n, b + n});
  }
}

// Closed convex prism between two parallel regular N-gons; triangles oriented outwards from the
// centroid (valid because the solid is convex).
void add_prism(TriangleMesh& m, const std::vector<Vertex>& ring0, const std::vector<Vertex>& ring1) {
  const int n = static_cast<int>(ring0.size());
  const int base = static_cast<int>(m.vertices.size());
  Vertex c{0.0, 0.0, 0.0};
  for (const auto* ring : {&ring0, &ring1})
    for (const Vertex& v : *ring) {
      m.vertices.push_back(v);
      for (int d = 0; d < 3; ++d) c[d] += v[d] / (2.0 * n);
    }
  std::vector<Tri> tris;
  for (int k = 0; k < n; ++k) {
    const int a0 = base + k, b0 = base + (k + 1) % n, a1 = a0 + n, b1 = b0 + n;
    tris.push_back({a0, b0, b1});
    tris.push_back({a0, b1, a1});
  }
  for (int k = 1; k + 1 < n; ++k) {
    tris.push_back({base, base + k, base + k + 1});
    tris.push_back({base + n, base + n + k, base + n + k + 1});
  }
  for (Tri t : tris) {
    const Vertex& p = m.vertices[t[0]];
    const Vertex& q = m.vertices[t[1]];
    const Vertex& r = m.vertices[t[2]];
    const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    const double nrm[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double out = nrm[0] * (p[0] - c[0]) + nrm[1] * (p[1] - c[1]) + nrm[2] * (p[2] - c[2]);
    if (out < 0.0) std::swap(t[1], t[2]);
    m.triangles.push_back(t);
  }
}

void wire_mesh(const solver::Deck& deck, const solver::WireGeometry& g, int segments, TriangleMesh& m) {
  const double r = g.wire_radius, circum = r / std::cos(kPi / segments);
  const double hl = 0.5 * deck.length_m, hw = 0.5 * deck.width_m;
  // Cross-section vertex k at angle (k + 1/2) 2 pi / N from the first in-plane axis: flats at the
  // top, bottom and sides, so the extent is exactly +-r along both in-plane axes.
  auto ring = [&](int along, double pos, double c_other, double c_z) {
    std::vector<Vertex> v;
    for (int k = 0; k < segments; ++k) {
      const double a = (k + 0.5) * 2.0 * kPi / segments;
      Vertex p{};
      p[along] = pos;
      p[1 - along] = c_other + circum * std::cos(a);
      p[2] = c_z + circum * std::sin(a);
      v.push_back(p);
    }
    return v;
  };
  for (int k = 0; k <= g.ny; ++k) {
    const double y = g.y0 + k * g.pitch;
    add_prism(m, ring(0, -hl, y, -r), ring(0, hl, y, -r));
  }
  for (int k = 0; k <= g.nx; ++k) {
    const double x = g.x0 + k * g.pitch;
    add_prism(m, ring(1, -hw, x, -3.0 * r), ring(1, hw, x, -3.0 * r));
  }
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

std::string sanitize(const std::string& name) {
  std::string out;
  for (char ch : name) out += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') ? ch : '_';
  return out.empty() ? std::string("class") : out;
}

// "fix id all property/global key peratomtypepair n v11 v12 ... vnn" (row-major, symmetric).
std::string pair_matrix(const std::string& id, const std::string& key, const std::vector<double>& v, int n) {
  std::ostringstream os;
  os << "fix " << id << " all property/global " << key << " peratomtypepair " << n;
  for (int i = 0; i < n; ++i) {
    os << " &\n   ";
    for (int j = 0; j < n; ++j) os << ' ' << num(v[i * n + j]);
  }
  os << '\n';
  return os.str();
}

// Per-law limits of the export (both pair kinds use the law of `pp`).
void law_problems(const solver::LinearSpringParams&, const solver::NormalLawParams&, std::vector<Problem>&) {}

// LIGGGHTS combines per-type E, nu: the wall type reproduces our particle-wall E*, G* exactly when
// both kinds share nu and E_pw < 2 E_pp (wall_youngs_modulus).
void law_problems(const solver::HertzMindlinParams& pp, const solver::NormalLawParams& pw_law,
                  std::vector<Problem>& problems) {
  const auto& pw = std::get<solver::HertzMindlinParams>(pw_law);
  if (pw.poisson_ratio != pp.poisson_ratio)
    problems.push_back({"/material/particle_wall/poisson_ratio",
                        "export-liggghts needs the same poisson_ratio for both pair kinds (LIGGGHTS mixes per-type "
                        "E and nu)",
                        {}});
  else if (!(pw.youngs_modulus_pa < 2.0 * pp.youngs_modulus_pa))
    problems.push_back({"/material/particle_wall/youngs_modulus_pa",
                        "export-liggghts needs youngs_modulus_pa < 2 x the particle_particle value (no wall "
                        "material gives that particle-wall E*)",
                        {}});
}

std::vector<Problem> unsupported(const solver::Scene& scene, const LiggghtsExportOptions& options) {
  std::vector<Problem> problems;
  const auto& classes = scene.particles.classes;
  for (size_t k = 0; k < classes.size(); ++k)
    if (!std::holds_alternative<solver::SphereShape>(classes[k].shape))
      problems.push_back({"/particles/classes/" + std::to_string(k) + "/shape",
                          "export-liggghts supports sphere classes only (clumps would need LIGGGHTS fix "
                          "multisphere templates, not implemented)",
                          {}});
  if (std::holds_alternative<solver::CircularMotion>(scene.motion) ||
      std::holds_alternative<solver::EllipticalMotion>(scene.motion))
    problems.push_back({"/motion/type",
                        "export-liggghts supports linear motion only (circular/elliptical would need superposed "
                        "fix move/mesh viblin movers, not verified against LIGGGHTS 3.8)",
                        {}});
  if (const auto* p = std::get_if<solver::PunchedPlate>(&scene.deck.surface); p && p->hole == solver::HoleShape::round)
    check_segments(options.round_hole_segments, "/deck/surface/hole", problems);
  if (std::holds_alternative<solver::WovenWire>(scene.deck.surface))
    check_segments(options.wire_segments, "/deck/surface/type", problems);
  if (options.neighbor_skin_m && !(*options.neighbor_skin_m > 0.0))
    problems.push_back({"/run/neighbor_skin_m", "neighbour skin must be > 0", {}});
  const auto& pp = scene.material.particle_particle.law;
  const auto& pw = scene.material.particle_wall.law;
  if (pp.index() != pw.index()) {
    problems.push_back({"/material/particle_wall/normal_law",
                        "export-liggghts needs one normal law for both pair kinds (pair_style gran and fix "
                        "wall/gran would need two property sets)",
                        {}});
  } else {
    std::visit([&](const auto& law) { law_problems(law, pw, problems); }, pp);
  }
  return problems;
}

// LIGGGHTS gives the walls their own type whose E, nu mix with the particles' as
//   1/E*_pw = (1 - nu^2)/E_p + (1 - nu^2)/E_w;
// our particle-wall kind means E*_pw = E_pw / (2 (1 - nu^2)), so E_w = 1 / (2/E_pw - 1/E_p) (then G*
// matches too, with the same nu). E_pw = E_p gives E_w = E_p.
double wall_youngs_modulus(double e_pp, double e_pw) { return 1.0 / (2.0 / e_pw - 1.0 / e_pp); }

// "fix id all property/global key peratomtype v1 ... vn".
std::string type_vector(const std::string& id, const std::string& key, const std::vector<double>& v) {
  std::ostringstream os;
  os << "fix " << id << " all property/global " << key << " peratomtype";
  for (double x : v) os << ' ' << num(x);
  os << '\n';
  return os.str();
}

// The contact model of the deck: pair_style / wall model, its settings and the property/global fixes.
struct ModelDeck {
  std::string model;       // "model ... tangential history [rolling_friction cdt]"
  std::string settings;    // after the models
  std::string properties;  // property/global fixes (with a comment)
};

// Per type-pair values from the material table: types 1..nc classes, nt = nc + 1 the walls.
std::vector<double> pair_values(const solver::MaterialTable& mat, int nt, const std::function<double(const solver::PairParams&)>& f) {
  const int nc = mat.n_classes;
  std::vector<double> v(static_cast<size_t>(nt * nt));
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < nt; ++j) {
      const solver::PairParams& p = (i < nc && j < nc) ? mat.pp(i, j) : mat.pw(i < nc ? i : (j < nc ? j : 0));
      v[i * nt + j] = f(p);
    }
  return v;
}

std::string limit_force(const solver::Scene& scene) {
  return std::string("limitForce ") + (scene.material.clip_attractive_normal_force ? "on" : "off");
}

// Linear law: hooke/stiffness with our own per-pair k_n, k_t, gamma_n (absolute damping), no
// tangential damping.
ModelDeck model_deck(const solver::Scene& scene, const solver::MaterialTable& mat, int nt, const solver::LinearSpringParams&) {
  auto lin = [](const solver::PairParams& p) { return std::get<solver::LinearCoefficients>(p.law); };
  const std::vector<double> kn = pair_values(mat, nt, [&](const auto& p) { return lin(p).k_n; });
  const std::vector<double> kt = pair_values(mat, nt, [&](const auto& p) { return lin(p).k_t; });
  const std::vector<double> gn = pair_values(mat, nt, [&](const auto& p) { return lin(p).gamma_n; });
  const std::vector<double> gt(static_cast<size_t>(nt * nt), 0.0);
  const std::vector<double> mu = pair_values(mat, nt, [](const auto& p) { return p.mu; });
  ModelDeck d;
  d.model = "model hooke/stiffness tangential history";
  d.settings = "absolute_damping on tangential_damping off " + limit_force(scene);
  d.properties = std::string("# Per type-pair parameters (sievebench derive_material): k_n [N/m], k_t [N/m], gamma_n [N s/m]\n") +
                 "# = 2 zeta sqrt(k_n m_eff) with zeta = -ln e / sqrt(pi^2 + ln^2 e), m_eff of the pair (wall: m_i).\n" +
                 pair_matrix("m_kn", "kn", kn, nt) + pair_matrix("m_kt", "kt", kt, nt) +
                 pair_matrix("m_gn", "gamman_abs", gn, nt) + pair_matrix("m_gt", "gammat_abs", gt, nt) +
                 pair_matrix("m_mu", "coefficientFriction", mu, nt);
  return d;
}

// Hertz-Mindlin: LIGGGHTS `model hertz tangential history` (Tsuji damping from the restitution,
// tangential damping on) with per-type E, nu and per-pair e, mu.
ModelDeck model_deck(const solver::Scene& scene, const solver::MaterialTable& mat, int nt,
                     const solver::HertzMindlinParams& pp) {
  const auto& pw = std::get<solver::HertzMindlinParams>(scene.material.particle_wall.law);
  std::vector<double> youngs(static_cast<size_t>(nt), pp.youngs_modulus_pa);
  youngs.back() = wall_youngs_modulus(pp.youngs_modulus_pa, pw.youngs_modulus_pa);
  const std::vector<double> poisson(static_cast<size_t>(nt), pp.poisson_ratio);
  const int nc = mat.n_classes;
  std::vector<double> e(static_cast<size_t>(nt * nt));
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < nt; ++j)
      e[i * nt + j] = (i < nc && j < nc) ? scene.material.particle_particle.restitution : scene.material.particle_wall.restitution;
  const std::vector<double> mu = pair_values(mat, nt, [](const auto& p) { return p.mu; });
  ModelDeck d;
  d.model = "model hertz tangential history";
  d.settings = "tangential_damping on " + limit_force(scene);
  d.properties = std::string("# Hertz-Mindlin: per-type E [Pa], nu (walls: E_w = 1/(2/E_pw - 1/E_pp), so that E* of the\n") +
                 "# particle-wall kind is E_pw/(2(1 - nu^2)) as in sievebench); per type-pair e and mu.\n" +
                 type_vector("m_E", "youngsModulus", youngs) + type_vector("m_nu", "poissonsRatio", poisson) +
                 pair_matrix("m_e", "coefficientRestitution", e, nt) + pair_matrix("m_mu", "coefficientFriction", mu, nt);
  return d;
}

std::string data_file(const solver::Scene& scene, const std::vector<solver::PlacedParticle>& particles, int n_types,
                      const std::array<double, 6>& box) {
  std::ostringstream os;
  os.precision(17);
  os << "LIGGGHTS data file: pre-settle packing of sievebench scene " << scene.name << " (deck frame, SI)\n\n"
     << particles.size() << " atoms\n"
     << n_types << " atom types\n\n"
     << box[0] << ' ' << box[1] << " xlo xhi\n"
     << box[2] << ' ' << box[3] << " ylo yhi\n"
     << box[4] << ' ' << box[5] << " zlo zhi\n\nAtoms\n\n";
  for (const auto& p : particles)
    os << p.id << ' ' << p.size_class + 1 << ' ' << p.diameter_m << ' ' << scene.particles.density_kg_m3 << ' '
       << p.x_m << ' ' << p.y_m << ' ' << p.z_m << '\n';
  return os.str();
}

}  // namespace

TriangleMesh deck_mesh(const solver::Deck& deck, const LiggghtsExportOptions& options) {
  TriangleMesh m;
  const solver::DeckGeometry g = solver::make_deck_geometry(deck);
  if (const auto* plate = std::get_if<solver::PlateGeometry>(&g)) {
    std::vector<Problem> problems;
    if (plate->hole == solver::HoleShape::round) check_segments(options.round_hole_segments, "/deck/surface/hole", problems);
    if (!problems.empty()) throw ProblemsError(std::move(problems));
    plate_top_face(deck, *plate, options.round_hole_segments, m);
    extrude_top_face(m, plate->thickness);
    return m;
  }
  std::vector<Problem> problems;
  check_segments(options.wire_segments, "/deck/surface/type", problems);
  if (!problems.empty()) throw ProblemsError(std::move(problems));
  wire_mesh(deck, std::get<solver::WireGeometry>(g), options.wire_segments, m);
  return m;
}

TriangleMesh side_wall_mesh(const solver::Deck& deck) {
  const double hl = 0.5 * deck.length_m, hw = 0.5 * deck.width_m;
  const double z0 = -solver::deck_depth(deck), z1 = deck.side_wall_height_m;
  TriangleMesh m;
  m.vertices = {{-hl, -hw, z0}, {hl, -hw, z0}, {hl, hw, z0}, {-hl, hw, z0},
                {-hl, -hw, z1}, {hl, -hw, z1}, {hl, hw, z1}, {-hl, hw, z1}};
  // Normals point into the box (towards the particles).
  for (int s = 0; s < 4; ++s) {
    const int a = s, b = (s + 1) % 4;
    m.triangles.push_back({a, b + 4, b});
    m.triangles.push_back({a, a + 4, b + 4});
  }
  return m;
}

std::string stl_text(const TriangleMesh& mesh, const std::string& solid_name) {
  std::ostringstream os;
  os.precision(12);
  os << "solid " << solid_name << '\n';
  for (const Tri& t : mesh.triangles) {
    const Vertex& p = mesh.vertices[t[0]];
    const Vertex& q = mesh.vertices[t[1]];
    const Vertex& r = mesh.vertices[t[2]];
    const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c = len > 0.0 ? c / len : 0.0;
    os << "  facet normal " << n[0] << ' ' << n[1] << ' ' << n[2] << "\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = mesh.vertices[t[k]];
      os << "      vertex " << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
    }
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid " << solid_name << '\n';
  return os.str();
}

LiggghtsExport export_liggghts(const solver::Scene& scene, const LiggghtsExportOptions& options) {
  if (auto problems = solver::validate(scene); !problems.empty()) throw ProblemsError(std::move(problems));
  if (auto problems = unsupported(scene, options); !problems.empty()) throw ProblemsError(std::move(problems));

  const solver::MaterialTable mat = solver::derive_material(scene);
  const int nc = mat.n_classes, nt = nc + 1, wall_type = nc + 1;
  const double dt = solver::resolve_time_step(scene.run, mat.min_contact_time_s);
  const std::int64_t n_settle = solver::steps_for(scene.run.settle_time_s, dt);
  const std::int64_t n_vibrate = solver::steps_for(scene.run.simulated_time_s, dt, 1);
  const std::int64_t n_out = solver::steps_for(scene.run.output_interval_s, dt, 1);
  const double depth = solver::deck_depth(scene.deck);
  const double z_pass = -depth + solver::lowest_underside_offset(scene.motion);
  const double skin = options.neighbor_skin_m.value_or(scene.run.neighbor_skin_m.value_or(solver::default_skin(scene)));
  const auto& lin = std::get<solver::LinearMotion>(scene.motion);

  const std::vector<solver::PlacedParticle> particles = solver::initial_particles(scene);

  // Box: the moving walls stay inside; the floor is the deletion depth below the underside (fixed
  // boundary: atoms leaving are deleted), headroom of one wall height above the walls.
  const double travel = std::abs(lin.amplitude_m) + 2.0e-3;
  const double hl = 0.5 * scene.deck.length_m + travel, hw = 0.5 * scene.deck.width_m + travel;
  const double floor_depth = std::max(scene.run.deletion_depth_m, travel + 1.0e-3);
  const std::array<double, 6> box = {-hl, hl, -hw, hw, -depth - floor_depth,
                                     2.0 * scene.deck.side_wall_height_m + travel};

  const std::vector<double> mur = pair_values(mat, nt, [](const auto& p) { return p.mu_r; });
  const bool rolling = std::any_of(mur.begin(), mur.end(), [](double v) { return v > 0.0; });
  ModelDeck deck = std::visit([&](const auto& law) { return model_deck(scene, mat, nt, law); },
                              scene.material.particle_particle.law);
  // pair_style takes the settings after the models; fix wall/gran after the mesh/primitive spec.
  const std::string model = deck.model + (rolling ? " rolling_friction cdt" : "");
  const std::string& settings = deck.settings;

  LiggghtsExport out;
  std::ostringstream in;
  in << "# LIGGGHTS-PUBLIC 3.8 case exported by sievebench " << kVersion << " (" << kGitHash << ") from scene \""
     << scene.name << "\", seed " << scene.run.seed << ".\n"
     << "# Deck frame, SI units. Types 1.." << nc << " = size classes, " << wall_type << " = walls.\n"
     << "# Run: liggghts -in in.sievebench   (writes residual_liggghts.csv)\n"
     << "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\n"
     << "communicate single vel yes\nunits si\n\n"
     << "read_data particles.data\n\n"
     << "neighbor " << num(skin) << " bin\nneigh_modify delay 0\n"
     << "timestep " << num(dt) << "\n\n"
     << deck.properties;
  if (rolling) in << pair_matrix("m_mur", "coefficientRollingFriction", mur, nt);
  in << "\npair_style gran " << model << ' ' << settings << "\npair_coeff * *\n\n"
     << "fix deck all mesh/surface file deck.stl type " << wall_type << "\n"
     << "fix sidewalls all mesh/surface file walls.stl type " << wall_type << "\n"
     << "fix meshwalls all wall/gran " << model << " mesh n_meshes 2 meshes deck sidewalls " << settings << "\n"
     << "# Blanking plate at the deck underside during settling.\n"
     << "fix blank all wall/gran " << model << " primitive type " << wall_type << " zplane " << num(-depth) << ' '
     << settings << "\n\n";
  const double g = scene.gravity_m_s2, alpha = scene.deck.inclination_rad;
  in << "fix grav all gravity " << num(g) << " vector " << num(std::sin(alpha)) << " 0 " << num(-std::cos(alpha))
     << "\nfix integr all nve/sphere\n\n"
     << "# Passed = centre below z_pass = " << num(z_pass) << " m; remaining = in region 'onscreen'.\n"
     << "region onscreen block INF INF INF INF " << num(z_pass) << " INF units box\n";
  std::string title = "t_s", line = "${t_s}";
  for (int k = 0; k < nc; ++k) {
    std::string c = "c";
    c += std::to_string(k + 1);
    const std::string name = sanitize(scene.particles.classes[k].name);
    in << "group " << c << " type " << k + 1 << "\n"
       << "variable m_" << c << " equal mass(" << c << ",onscreen)\n"
       << "variable n_" << c << " equal count(" << c << ",onscreen)\n";
    title += "," + name + "_mass_kg," + name + "_count";
    line += ",${m_" + c + "},${n_" + c + "}";
  }
  in << "\nthermo_style custom step atoms ke cpu\nthermo " << std::max<std::int64_t>(n_out * 10, 1)
     << "\nthermo_modify lost ignore norm no\ncompute_modify thermo_temp dynamic yes\n\n"
     << "# Settle " << num(scene.run.settle_time_s) << " s with the deck at rest.\n"
     << "run " << n_settle << "\n\n"
     << "# t = 0: blanking plate removed, vibration X = A sin(2 pi f t) along (cos b, 0, sin b).\n"
     << "unfix blank\nreset_timestep 0\nvariable t_s equal step*dt\n";
  const double ax = lin.amplitude_m * std::cos(lin.stroke_angle_rad), az = lin.amplitude_m * std::sin(lin.stroke_angle_rad);
  for (const char* mesh : {"deck", "sidewalls"})
    in << "fix move_" << mesh << " all move/mesh mesh " << mesh << " wiggle amplitude " << num(ax) << " 0 " << num(az)
       << " period " << num(1.0 / lin.frequency_hz) << "\n";
  in << "print \"" << title << "\" file residual_liggghts.csv\n"
     << "print \"" << line << "\" append residual_liggghts.csv\n"
     << "fix out all print " << n_out << " \"" << line << "\" append residual_liggghts.csv screen no\n"
     << "run " << n_vibrate << "\n";

  out.files.push_back({"in.sievebench", in.str()});
  out.files.push_back({"deck.stl", stl_text(deck_mesh(scene.deck, options), "deck")});
  out.files.push_back({"walls.stl", stl_text(side_wall_mesh(scene.deck), "sidewalls")});
  out.files.push_back({"particles.data", data_file(scene, particles, nt, box)});

  if (std::holds_alternative<solver::RandomPacking>(scene.particles.packing))
    out.notes.push_back("random packing exported as sievebench's own realisation (seed " +
                        std::to_string(scene.run.seed) + "), so both codes start from the same state");
  if (const auto* p = std::get_if<solver::PunchedPlate>(&scene.deck.surface); p && p->hole == solver::HoleShape::round)
    out.notes.push_back("round holes as regular " + std::to_string(options.round_hole_segments) +
                        "-gons circumscribing the circle (open area +" +
                        num(100.0 * (options.round_hole_segments / kPi * std::tan(kPi / options.round_hole_segments) - 1.0)) +
                        " %)");
  if (std::holds_alternative<solver::WovenWire>(scene.deck.surface))
    out.notes.push_back("wires as " + std::to_string(options.wire_segments) + "-gon prisms (flats at top and sides)");
  out.notes.push_back("side walls end " + num(scene.deck.side_wall_height_m) +
                      " m above the deck (sievebench treats them as unbounded above)");
  if (floor_depth != scene.run.deletion_depth_m)
    out.notes.push_back("deletion floor lowered to " + num(floor_depth) + " m below the underside (deck travel)");
  return out;
}

void write_liggghts_export(const LiggghtsExport& exported, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& f : exported.files) {
    write_file_atomic(dir / f.name, f.content);
  }
}

}  // namespace sievebench::jobs
