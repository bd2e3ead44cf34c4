// Export of a Scene as a LIGGGHTS-PUBLIC 3.8 case (the Debian package `liggghts`), for cross-checks in
// an established code. Pure: Scene -> file contents; write_liggghts_export puts them into a directory.
//
// Files (deck frame, SI units, `units si`):
//   in.sievebench         input script. Hertz scenes ("normal_law": "hertz"): model hertz tangential
//                         history, tangential_damping on, per-type youngsModulus / poissonsRatio
//                         (walls: E_w = 1/(2/E_pw - 1/E_pp), exact for a shared nu), per type-pair
//                         coefficientRestitution / coefficientFriction (docs/hertz-mindlin.md §5).
//                         Linear scenes: hooke/stiffness, absolute_damping on, tangential history,
//                         tangential_damping off, limitForce = clip_attractive_normal_force, optional
//                         rolling_friction cdt; per type-pair kn, kt, gamman_abs, gammat_abs (= 0),
//                         coefficientFriction (solver/material.h derive_material, so LIGGGHTS uses
//                         exactly our gamma_n = 2 zeta sqrt(k_n m_eff) of every pair); nve/sphere;
//                         settle on a primitive blanking plane at the deck underside, unfix it, then
//                         one `run` of the vibrated time with fix move/mesh wiggle on deck + side walls;
//                         `fix print` of remaining mass and count per class every output interval.
//   deck.stl              the deck as closed triangle meshes (see deck_mesh).
//   walls.stl             the four side walls (open rectangles, two triangles each).
//   particles.data        read_data file: the exact pre-settle packing of solver::initial_particles
//                         (imported packings as given, random packings realised with the run seed),
//                         so both codes start from the same state.
//   residual_liggghts.csv written by LIGGGHTS: header t_s, then <class>_mass_kg and <class>_count per
//                         class; one row at t = 0 and every output interval; lines starting with '#'
//                         are comments (fix print writes one).
// Atom types: class k -> type k + 1, all walls -> type n_classes + 1.
// Passed = centre below z_pass = -(deck depth) + lowest underside offset (as solver/engine.cpp);
// the counted region is z >= z_pass; the box floor at deletion_depth_m below the underside is a fixed
// boundary (atoms leaving it are deleted, `thermo_modify lost ignore`).
//
// Supported: sphere classes; punched plates with square, slotted (rectangular) or round holes
// (regular polygons circumscribing the circle: the apothem is the hole radius, so the largest sphere
// that fits through is exactly the aperture; polygon area N r^2 tan(pi/N), +0.14 % for N = 48);
// woven wire as stacked polygonal prisms (flats at top, bottom and sides, so wire tops at z = 0 and
// the clear aperture are exact); linear motion (exact: wiggle); inclination (tilted gravity in the
// deck frame); fixed time step or contact-time fraction; rolling friction (LIGGGHTS CDT).
// Not supported (ProblemsError naming the field): clump shapes (would need fix multisphere templates;
// not implemented), circular and elliptical motion (wiggle only gives A sin(wt); the cosine part would
// need superposed `viblin` movers, whose 3.8 semantics were not verified).
// Checked against LIGGGHTS 3.8.0 by hand (BENCHMARKS.md): the exported mesh moves as A sin(2 pi f n dt)
// (dump mesh/stl), and the exported coefficients reproduce the reference single-contact values
// (3 mm sphere on deck.stl at 1 m/s: e = 0.4942; pair head-on: 0.4809).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "solver/scene.h"

namespace sievebench::jobs {

struct LiggghtsExportOptions {
  // Verlet skin; default: scene.run.neighbor_skin_m, else 0.25 x the smallest diameter (as our solver).
  std::optional<double> neighbor_skin_m;
  int round_hole_segments = 48;  // polygon sides per round hole; multiple of 4, >= 8
  int wire_segments = 16;        // polygon sides per wire cross-section; multiple of 4, >= 8
};

// Indexed triangle mesh; every triangle counter-clockwise seen from outside the solid.
struct TriangleMesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// The deck surface at rest. Punched plate: one closed, oriented, 2-manifold solid (top face z = 0
// with the holes, bottom face z = -thickness, hole walls, rim), built on the grid of all hole edges
// (rectangular holes) or cell lines (round holes) so that no T-junctions occur. Woven wire: one closed
// prism per wire (n + 1 along x, tops at z = 0; n + 1 along y beneath, solver/deck/deck_geometry.h).
// Throws ProblemsError for segment counts that are not a multiple of 4 or below 8.
TriangleMesh deck_mesh(const solver::Deck& deck, const LiggghtsExportOptions& options = {});

// Side walls x = +-L/2, y = +-W/2 from the deck underside to side_wall_height_m above the top.
TriangleMesh side_wall_mesh(const solver::Deck& deck);

// ASCII STL of `mesh` (normals from the vertex order).
std::string stl_text(const TriangleMesh& mesh, const std::string& solid_name);

struct ExportedFile {
  std::string name;     // file name inside the export directory
  std::string content;
};

struct LiggghtsExport {
  std::vector<ExportedFile> files;
  std::vector<std::string> notes;  // where the LIGGGHTS case is an approximation of the scene
};

// Validates the scene (solver::validate, as ProblemsError) and rejects unsupported features
// (ProblemsError with the JSON Pointer of the field) before producing anything.
LiggghtsExport export_liggghts(const solver::Scene& scene, const LiggghtsExportOptions& options = {});

// Creates `dir` if needed and writes every file with write_file_atomic (jobs/io/atomic_file.h):
// files of the same name are replaced, links planted under those names never followed.
void write_liggghts_export(const LiggghtsExport& exported, const std::filesystem::path& dir);

}  // namespace sievebench::jobs
