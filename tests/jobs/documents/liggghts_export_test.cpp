#include "jobs/documents/liggghts_export.h"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "jobs/documents/gauge_scene.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"
#include "solver/insertion.h"
#include "solver/material.h"

namespace sievebench::jobs {
namespace {

constexpr double kPi = std::numbers::pi;
using Tri = std::array<int, 3>;

std::array<double, 3> normal_of(const TriangleMesh& m, const Tri& t) {
  const auto& p = m.vertices[t[0]];
  const auto& q = m.vertices[t[1]];
  const auto& r = m.vertices[t[2]];
  const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
  return {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};  // 2 x area
}

// Closed, 2-manifold and consistently oriented: every directed edge occurs once and its reverse
// exactly once (so every undirected edge is shared by exactly two triangles).
void expect_closed_oriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const Tri& t : m.triangles) {
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, n] : directed)
    if (n != 1 || directed.count({edge.second, edge.first}) == 0 || directed.at({edge.second, edge.first}) != 1) ++bad;
  EXPECT_EQ(bad, 0) << "edges not shared by exactly two oppositely oriented triangles";
}

// Euler characteristic V - E + F of the surface; for a closed orientable surface = 2 - 2 genus.
int euler_characteristic(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> edges;
  for (const Tri& t : m.triangles)
    for (int e = 0; e < 3; ++e) ++edges[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}];
  return static_cast<int>(m.vertices.size()) - static_cast<int>(edges.size()) + static_cast<int>(m.triangles.size());
}

// Enclosed volume by the divergence theorem, sum of p . (q x r) / 6 (positive for outward normals).
double volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const Tri& t : m.triangles) {
    const auto& p = m.vertices[t[0]];
    const auto& q = m.vertices[t[1]];
    const auto& r = m.vertices[t[2]];
    v += p[0] * (q[1] * r[2] - q[2] * r[1]) + p[1] * (q[2] * r[0] - q[0] * r[2]) + p[2] * (q[0] * r[1] - q[1] * r[0]);
  }
  return v / 6.0;
}

struct TopFace {
  double signed_area = 0.0, unsigned_area = 0.0;
  int triangles = 0;
};

// Triangles of the top face z = 0 (all three vertices at z = 0).
TopFace top_face(const TriangleMesh& m) {
  TopFace f;
  for (const Tri& t : m.triangles) {
    if (m.vertices[t[0]][2] != 0.0 || m.vertices[t[1]][2] != 0.0 || m.vertices[t[2]][2] != 0.0) continue;
    const double a = 0.5 * normal_of(m, t)[2];
    f.signed_area += a;
    f.unsigned_area += std::abs(a);
    ++f.triangles;
  }
  return f;
}

solver::Deck g1_deck() { return gauge_scene("g1").deck; }

TEST(LiggghtsExport, G1DeckIsClosedManifoldWithHundredHoles) {
  const TriangleMesh m = deck_mesh(g1_deck());
  expect_closed_oriented(m);
  // 100 through-holes = genus 100: chi = 2 - 2 * 100.
  EXPECT_EQ(euler_characteristic(m), 2 - 2 * 100);
  // Grid of 22 x 22 lines (plate edges coincide with the cell block): 21 x 21 cells - 100 holes =
  // 341 quads per face; 100 x 4 hole-wall quads; rim 4 x 21 quads; two triangles per quad.
  EXPECT_EQ(m.triangles.size(), static_cast<size_t>(2 * (2 * 341 + 400 + 84)));
}

TEST(LiggghtsExport, G1DeckOpenAreaAndVolumeEqualAnalytic) {
  const solver::Deck d = g1_deck();
  const TriangleMesh m = deck_mesh(d);
  const TopFace top = top_face(m);
  // Every top triangle faces +z (no folds): signed and unsigned areas agree to round-off.
  EXPECT_NEAR(top.signed_area, top.unsigned_area, 1e-15);
  // Open area = deck area - top-face area = 100 a^2 (G1: 69.4 % of 60 x 60 mm); round-off of
  // summing ~700 triangle areas of 1e-6 m^2 is < 1e-16 m^2.
  const double open = d.length_m * d.width_m - top.signed_area;
  EXPECT_NEAR(open, 100 * 0.005 * 0.005, 1e-15);
  EXPECT_NEAR(open / (d.length_m * d.width_m), 0.69444444444, 1e-10);
  // Solid volume = (L W - open area) t.
  EXPECT_NEAR(volume(m), (d.length_m * d.width_m - 100 * 0.005 * 0.005) * d.thickness_m, 1e-17);
}

TEST(LiggghtsExport, PlateWithRimRemainderAndSlotsIsClosedWithExactOpenArea) {
  solver::Deck d;
  d.length_m = 0.063;  // 4 slot cells of 13 mm along x (52 mm) + 5.5 mm rim each side
  d.width_m = 0.05;    // 8 cells of 6 mm (48 mm) + 1 mm rim each side
  d.thickness_m = 2e-3;
  d.surface = solver::PunchedPlate{0.005, 0.001, solver::HoleShape::slotted, 0.012};
  const TriangleMesh m = deck_mesh(d);
  expect_closed_oriented(m);
  EXPECT_EQ(euler_characteristic(m), 2 - 2 * 32);
  const TopFace top = top_face(m);
  EXPECT_NEAR(top.signed_area, top.unsigned_area, 1e-15);
  EXPECT_NEAR(d.length_m * d.width_m - top.signed_area, 32 * 0.005 * 0.012, 1e-15);
  EXPECT_NEAR(volume(m), (d.length_m * d.width_m - 32 * 0.005 * 0.012) * d.thickness_m, 1e-17);
}

TEST(LiggghtsExport, RoundHolesArePolygonsWithExactPolygonArea) {
  solver::Deck d;
  d.length_m = 0.05;
  d.width_m = 0.045;
  d.surface = solver::PunchedPlate{0.004, 0.002, solver::HoleShape::round, 0.0};  // 8 x 7 cells, rims
  for (int n : {8, 48}) {
    LiggghtsExportOptions o;
    o.round_hole_segments = n;
    const TriangleMesh m = deck_mesh(d, o);
    expect_closed_oriented(m);
    EXPECT_EQ(euler_characteristic(m), 2 - 2 * 56);
    const TopFace top = top_face(m);
    EXPECT_NEAR(top.signed_area, top.unsigned_area, 1e-15) << n << " segments: folded triangles";
    // Regular N-gon of apothem r: area N r^2 tan(pi / N).
    const double r = 0.002, polygon = n * r * r * std::tan(kPi / n);
    const double open = d.length_m * d.width_m - top.signed_area;
    EXPECT_NEAR(open, 56 * polygon, 1e-15);
    if (n == 48) {
      EXPECT_NEAR(open / (56 * kPi * r * r), 1.0014, 1e-4);  // N tan(pi/N)/pi - 1 = 0.143 %
    }
    // The hole walls stay at distance >= r from the hole axis (largest passing sphere = aperture):
    // no top-face vertex lies inside the apothem circle of any hole.
    double min_dist = 1.0;
    for (const auto& v : m.vertices) {
      const double px = 0.006;
      const double cx = -0.024 + px * std::floor((v[0] + 0.024) / px) + 0.5 * px;
      const double cy = -0.021 + px * std::floor((v[1] + 0.021) / px) + 0.5 * px;
      if (std::abs(v[0]) < 0.024 && std::abs(v[1]) < 0.021) min_dist = std::min(min_dist, std::hypot(v[0] - cx, v[1] - cy));
    }
    EXPECT_GE(min_dist, r * (1.0 - 1e-12));
  }
}

TEST(LiggghtsExport, WovenWireIsOneClosedPrismPerWire) {
  solver::Deck d;
  d.length_m = 0.03;
  d.width_m = 0.03;
  d.surface = solver::WovenWire{0.004, 0.001};  // pitch 5 mm, 6 cells, 7 wires per direction
  const TriangleMesh m = deck_mesh(d);
  expect_closed_oriented(m);
  EXPECT_EQ(euler_characteristic(m), 2 * 14);  // 14 separate spheres (genus 0 each)
  const double r = 0.0005, n = 16;
  const double area = n * r * r * std::tan(kPi / n);
  EXPECT_NEAR(volume(m), 7 * area * d.length_m + 7 * area * d.width_m, 1e-15);
  double zmax = -1.0, zmin = 1.0;
  for (const auto& v : m.vertices) {
    zmax = std::max(zmax, v[2]);
    zmin = std::min(zmin, v[2]);
  }
  // Flat wire tops at z = 0 (solver/deck/deck_geometry.h), y-wires beneath: depth 2 w.
  EXPECT_NEAR(zmax, 0.0, 1e-18);
  EXPECT_NEAR(zmin, -0.002, 1e-18);
}

TEST(LiggghtsExport, SideWallsSpanUndersideToWallHeightFacingInwards) {
  const solver::Deck d = g1_deck();
  const TriangleMesh m = side_wall_mesh(d);
  ASSERT_EQ(m.triangles.size(), 8u);
  for (const Tri& t : m.triangles) {
    const auto nrm = normal_of(m, t);
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) c[a] += m.vertices[t[k]][a] / 3.0;
    EXPECT_LT(nrm[0] * c[0] + nrm[1] * c[1], 0.0);  // normal points towards the box axis
    EXPECT_NEAR(nrm[2], 0.0, 1e-18);
  }
  for (const auto& v : m.vertices) {
    EXPECT_TRUE(v[2] == -0.001 || v[2] == 0.04);
    EXPECT_NEAR(std::abs(v[0]), 0.03, 1e-18);
    EXPECT_NEAR(std::abs(v[1]), 0.03, 1e-18);
  }
}

std::string file_of(const LiggghtsExport& e, const std::string& name) {
  for (const auto& f : e.files)
    if (f.name == name) return f.content;
  ADD_FAILURE() << "no file " << name;
  return {};
}

// Values of "fix <id> all property/global <key> peratomtypepair <n> v..." (line continuations &).
std::vector<double> pair_values(const std::string& script, const std::string& key, int& n) {
  const std::string tag = "property/global " + key + " peratomtypepair ";
  const size_t at = script.find(tag);
  if (at == std::string::npos) return {};
  std::string rest = script.substr(at + tag.size());
  std::string flat;
  for (size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '&') {
      while (i + 1 < rest.size() && rest[i + 1] != '\n') ++i;
      ++i;
      flat += ' ';
      continue;
    }
    if (rest[i] == '\n') break;
    flat += rest[i];
  }
  std::istringstream is(flat);
  is >> n;
  std::vector<double> v(static_cast<size_t>(n * n));
  for (double& x : v) is >> x;
  return is ? v : std::vector<double>{};
}

TEST(LiggghtsExport, G1ScriptCarriesPerPairCoefficientsOfDeriveMaterial) {
  const solver::Scene s = gauge_scene("g1");
  const LiggghtsExport e = export_liggghts(s);
  const std::string in = file_of(e, "in.sievebench");
  const solver::MaterialTable mat = solver::derive_material(s);
  int n = 0;
  const auto kn = pair_values(in, "kn", n);
  ASSERT_EQ(n, 4);
  const auto kt = pair_values(in, "kt", n);
  const auto gn = pair_values(in, "gamman_abs", n);
  const auto gt = pair_values(in, "gammat_abs", n);
  const auto mu = pair_values(in, "coefficientFriction", n);
  ASSERT_EQ(gn.size(), 16u);
  ASSERT_EQ(gt.size(), 16u);
  // 12 significant digits in the script: relative 1e-11.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const auto& p = (i < 3 && j < 3) ? mat.pp(i, j) : mat.pw(std::min(i, j) < 3 ? std::min(i, j) : 0);
      EXPECT_NEAR(kn[i * 4 + j], 1.0e4, 1e-7);
      EXPECT_NEAR(kt[i * 4 + j], 2.0 / 7.0 * 1.0e4, 1e-7);
      const double gamma_n = std::get<solver::LinearCoefficients>(p.law).gamma_n;
      EXPECT_NEAR(gn[i * 4 + j], gamma_n, 1e-11 * gamma_n);
      EXPECT_EQ(gt[i * 4 + j], 0.0);
      EXPECT_NEAR(mu[i * 4 + j], 0.5, 1e-15);
    }
  // Worked example of docs/screening-models.md §4.1: two 3 mm spheres, rho 2500, k_n = 1e4, e = 0.5:
  // gamma_n = 0.18114 N s/m (5 digits given); fines-wall: m_eff = m, so sqrt(2) larger.
  EXPECT_NEAR(gn[0], 0.18114, 5e-6);
  EXPECT_NEAR(gn[3], 0.18114 * std::sqrt(2.0), 1e-5);
  EXPECT_NE(in.find("pair_style gran model hooke/stiffness tangential history absolute_damping on "
                    "tangential_damping off limitForce off\n"),
            std::string::npos);
  EXPECT_NE(in.find("mesh n_meshes 2 meshes deck sidewalls absolute_damping on tangential_damping off limitForce off\n"),
            std::string::npos);
  EXPECT_EQ(in.find("rolling_friction"), std::string::npos);
  // G1 protocol: dt 6.76133e-6 s; 0.3 s / dt = 44370 settle steps, 3 s = 443700, 0.01 s = 1479.
  EXPECT_NE(in.find("timestep 6.76133e-06\n"), std::string::npos);
  EXPECT_NE(in.find("run 44370\n"), std::string::npos);
  EXPECT_NE(in.find("run 443700\n"), std::string::npos);
  EXPECT_NE(in.find("fix out all print 1479 "), std::string::npos);
  // A sin 45 deg = 1.41421356237e-3 on x and z, period 0.04 s; z_pass = -1 mm - A sin 45 deg.
  EXPECT_NE(in.find("wiggle amplitude 0.00141421356237 0 0.00141421356237 period 0.04\n"), std::string::npos);
  EXPECT_NE(in.find("region onscreen block INF INF INF INF -0.00241421356237 INF units box"), std::string::npos);
  EXPECT_NE(in.find("primitive type 4 zplane -0.001 absolute_damping on"), std::string::npos);
  EXPECT_NE(in.find("print \"t_s,fines_mass_kg,fines_count,near_mass_kg,near_count,over_mass_kg,over_count\" file "
                    "residual_liggghts.csv\n"),
            std::string::npos);
}

TEST(LiggghtsExport, RollingFrictionAndClippingSwitchTheModelOptions) {
  solver::Scene s = gauge_scene("g1");
  s.material.particle_particle.rolling_friction = 0.1;
  s.material.clip_attractive_normal_force = true;
  const std::string in = file_of(export_liggghts(s), "in.sievebench");
  EXPECT_NE(in.find("tangential history rolling_friction cdt absolute_damping on tangential_damping off limitForce on\n"),
            std::string::npos);
  int n = 0;
  const auto mur = pair_values(in, "coefficientRollingFriction", n);
  ASSERT_EQ(mur.size(), 16u);
  EXPECT_NEAR(mur[0], 0.1, 1e-15);  // particle-particle
  EXPECT_EQ(mur[3], 0.0);           // particle-wall keeps its own (zero) coefficient
}

// Atoms of particles.data as (id, type, d, x, y, z).
std::vector<std::array<double, 6>> atoms_of(const std::string& data) {
  std::vector<std::array<double, 6>> out;
  const size_t at = data.find("\nAtoms\n\n");
  if (at == std::string::npos) return out;
  std::istringstream is(data.substr(at + 8));
  std::array<double, 6> a{};
  double rho = 0.0;
  while (is >> a[0] >> a[1] >> a[2] >> rho >> a[3] >> a[4] >> a[5]) out.push_back(a);
  return out;
}

TEST(LiggghtsExport, ImportedPackingIsExportedExactly) {
  const solver::Scene s = gauge_scene("g1");
  const auto atoms = atoms_of(file_of(export_liggghts(s), "particles.data"));
  const auto& placed = std::get<solver::ImportedPacking>(s.particles.packing).particles;
  ASSERT_EQ(atoms.size(), placed.size());
  ASSERT_EQ(atoms.size(), 1310u);
  for (size_t i = 0; i < atoms.size(); ++i) {
    EXPECT_EQ(atoms[i][0], placed[i].id);
    EXPECT_EQ(atoms[i][1], placed[i].size_class + 1);
    // 17 significant digits round-trip a double exactly.
    EXPECT_EQ(atoms[i][3], placed[i].x_m);
    EXPECT_EQ(atoms[i][5], placed[i].z_m);
  }
}

TEST(LiggghtsExport, RandomPackingExportsTheSolversOwnRealisation) {
  solver::Scene s = gauge_scene("g1");
  s.particles.packing = solver::RandomPacking{};
  s.run.seed = 7;
  const LiggghtsExport e = export_liggghts(s);
  const auto atoms = atoms_of(file_of(e, "particles.data"));
  const auto placed = solver::initial_particles(s);
  ASSERT_EQ(atoms.size(), placed.size());
  for (size_t i = 0; i < atoms.size(); ++i) {
    EXPECT_EQ(atoms[i][4], placed[i].y_m);
    EXPECT_EQ(atoms[i][2], placed[i].diameter_m);
  }
  ASSERT_FALSE(e.notes.empty());
  EXPECT_NE(e.notes.front().find("seed 7"), std::string::npos);
}

Problem single_problem(const solver::Scene& s, const LiggghtsExportOptions& o = {}) {
  try {
    export_liggghts(s, o);
  } catch (const ProblemsError& e) {
    EXPECT_EQ(e.problems().size(), 1u);
    return e.problems().front();
  }
  ADD_FAILURE() << "no ProblemsError";
  return {};
}

// Hertz scenes: LIGGGHTS `model hertz tangential history` with per-type E, nu (the wall type's E
// solves E*_pw = E_pw / (2 (1 - nu^2)) exactly) and per type-pair e, mu; the same model on the walls.
TEST(LiggghtsExport, HertzSceneWritesTheHertzDeck) {
  solver::Scene s = gauge_scene("g1");
  s.material.particle_particle.law = solver::HertzMindlinParams{5.0e6, 0.25};
  s.material.particle_wall.law = solver::HertzMindlinParams{8.0e6, 0.25};
  s.material.particle_wall.restitution = 0.6;
  const LiggghtsExport e = export_liggghts(s);
  const std::string& in = e.files.front().content;
  EXPECT_NE(in.find("pair_style gran model hertz tangential history tangential_damping on limitForce off\n"),
            std::string::npos) << in;
  EXPECT_NE(in.find("meshes deck sidewalls tangential_damping on limitForce off\n"), std::string::npos);
  EXPECT_EQ(in.find("hooke"), std::string::npos);
  // E_w = 1 / (2/8e6 - 1/5e6) = 2e7 Pa.
  EXPECT_NE(in.find("fix m_E all property/global youngsModulus peratomtype 5000000 5000000 5000000 20000000\n"),
            std::string::npos);
  EXPECT_NE(in.find("fix m_nu all property/global poissonsRatio peratomtype 0.25 0.25 0.25 0.25\n"), std::string::npos);
  int n = 0;
  const auto rest = pair_values(in, "coefficientRestitution", n);
  EXPECT_EQ(n, 4);
  ASSERT_EQ(rest.size(), 16u);
  EXPECT_EQ(rest[0], 0.5);
  EXPECT_EQ(rest[3], 0.6);
  EXPECT_EQ(rest[15], 0.6);
  EXPECT_NE(in.find("coefficientFriction"), std::string::npos);
}

TEST(LiggghtsExport, HertzExportLimitsNameTheirField) {
  solver::Scene mixed = gauge_scene("g1");
  mixed.material.particle_particle.law = solver::HertzMindlinParams{5.0e6, 0.25};
  EXPECT_EQ(single_problem(mixed).pointer, "/material/particle_wall/normal_law");
  solver::Scene nu = mixed;
  nu.material.particle_wall.law = solver::HertzMindlinParams{5.0e6, 0.3};
  EXPECT_EQ(single_problem(nu).pointer, "/material/particle_wall/poisson_ratio");
  solver::Scene stiff = mixed;
  stiff.material.particle_wall.law = solver::HertzMindlinParams{1.0e7, 0.25};
  EXPECT_EQ(single_problem(stiff).pointer, "/material/particle_wall/youngs_modulus_pa");
}

TEST(LiggghtsExport, UnsupportedFeaturesNameTheirField) {
  solver::Scene clump = gauge_scene("g1");
  clump.particles.classes[1].shape = solver::RodShape{};
  clump.particles.packing = solver::RandomPacking{};
  EXPECT_EQ(single_problem(clump).pointer, "/particles/classes/1/shape");

  solver::Scene circ = gauge_scene("g1");
  circ.motion = solver::CircularMotion{};
  const Problem p = single_problem(circ);
  EXPECT_EQ(p.pointer, "/motion/type");
  EXPECT_NE(p.message.find("linear motion only"), std::string::npos);

  solver::Scene round = gauge_scene("g1");
  round.deck.surface = solver::PunchedPlate{0.005, 0.001, solver::HoleShape::round, 0.0};
  LiggghtsExportOptions o;
  o.round_hole_segments = 30;
  EXPECT_EQ(single_problem(round, o).pointer, "/deck/surface/hole");
}

TEST(LiggghtsExport, InvalidSceneIsRefusedWithSolverProblems) {
  solver::Scene s = gauge_scene("g1");
  s.material.particle_wall.restitution = 1.5;
  const Problem p = single_problem(s);
  EXPECT_EQ(p.pointer, "/material/particle_wall/restitution");
}

// The gauge-scene file in the source tree (CSV packing beside it, read from disk) is the embedded
// scene the benchmarks run (CSV written inline at load).
TEST(LiggghtsExport, GaugeSceneFileIsTheEmbeddedG1Scene) {
  const std::string dir = std::string(SIEVEBENCH_SOURCE_DIR) + "/jobs/documents/gauge_scenes";
  std::ifstream f(dir + "/g1.json");
  ASSERT_TRUE(f) << "jobs/documents/gauge_scenes/g1.json missing";
  std::stringstream text;
  text << f.rdbuf();
  ParseOptions o;
  o.base_dir = dir;
  const solver::Scene parsed = parse_scene_text(text.str(), o);
  const solver::Scene expected = gauge_scene("g1");
  EXPECT_TRUE(parsed == expected);
  EXPECT_EQ(std::get<solver::ImportedPacking>(expected.particles.packing).particles.size(), 1310u);
}

}  // namespace
}  // namespace sievebench::jobs
