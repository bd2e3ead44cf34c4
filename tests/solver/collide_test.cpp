// Narrow phase: sphere-sphere, plane, punched-plate features, woven wires, side walls.
#include "solver/contact/collide.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sievebench::solver {
namespace {

// G1 plate: 60 mm deck, 5 mm square holes, 1 mm bars, 1 mm thick; cells of 6 mm from -30 mm, so
// hole (0, 0) spans [-29.5, -24.5] mm and the bar between holes 4 and 5 is [-0.5, 0.5] mm.
PlateGeometry g1_plate(HoleShape hole = HoleShape::square) {
  Deck d;
  d.length_m = 0.06;
  d.width_m = 0.06;
  d.thickness_m = 1.0e-3;
  d.surface = PunchedPlate{5.0e-3, 1.0e-3, hole, hole == HoleShape::slotted ? 9.0e-3 : 0.0};
  return std::get<PlateGeometry>(make_deck_geometry(d));
}

struct Hits {
  int n = 0;
  FeatureContact c[kMaxDeckContacts];
};

Hits plate_hits(const PlateGeometry& g, const Vec3& c, double r) {
  Hits h;
  h.n = collide_sphere_plate(g, c, r, h.c);
  return h;
}

TEST(SolverCollide, SphereSphere) {
  const auto c = collide_sphere_sphere(Vec3(1e-3, 0, 0), 1e-3, Vec3(-0.9e-3, 0, 0), 1e-3);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->overlap, 0.1e-3, 1e-15);
  EXPECT_NEAR((c->normal - Vec3::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_FALSE(collide_sphere_sphere(Vec3(1e-3, 0, 0), 1e-3, Vec3(-1.1e-3, 0, 0), 1e-3));
}

TEST(SolverCollide, SpherePlane) {
  const auto c = collide_sphere_plane(Vec3(0, 0, 0.9e-3), 1e-3, Vec3::Zero(), Vec3::UnitZ());
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->overlap, 0.1e-3, 1e-15);
  EXPECT_FALSE(collide_sphere_plane(Vec3(0, 0, 1.1e-3), 1e-3, Vec3::Zero(), Vec3::UnitZ()));
}

TEST(SolverCollide, PlateLayoutTilesFromCentre) {
  const PlateGeometry g = g1_plate();
  EXPECT_EQ(g.nx, 10);
  EXPECT_EQ(g.ny, 10);
  EXPECT_NEAR(g.x0, -0.03, 1e-15);
  EXPECT_NEAR(g.pitch_x, 6e-3, 1e-15);
}

// A sphere resting on the junction of two bars (centre over the bar crossing at x = y = 0 between
// four holes) gets ONE top-face contact, not one per bar: no doubled stiffness.
TEST(SolverCollide, JunctionGivesSingleTopFaceContact) {
  const auto h = plate_hits(g1_plate(), Vec3(0.0, 0.0, 1.4e-3), 1.5e-3);
  ASSERT_EQ(h.n, 1);
  EXPECT_EQ(h.c[0].feature, kTopFace);
  EXPECT_NEAR(h.c[0].contact.overlap, 0.1e-3, 1e-15);
  EXPECT_NEAR(h.c[0].contact.normal.z(), 1.0, 1e-15);
}

// Centre above a hole near its +x side (hole 5 in x spans [0.5, 5.5] mm): one top rim-edge contact
// with the normal from the edge line (x = 5.5 mm, z = 0) to the centre.
TEST(SolverCollide, RimEdge) {
  const Vec3 c(5.0e-3, 3.0e-3, 1.0e-3);
  const auto h = plate_hits(g1_plate(), c, 1.5e-3);
  ASSERT_EQ(h.n, 1);
  const double dist = std::hypot(0.5e-3, 1.0e-3);
  EXPECT_NEAR(h.c[0].contact.overlap, 1.5e-3 - dist, 1e-15);
  EXPECT_NEAR(h.c[0].contact.normal.x(), -0.5e-3 / dist, 1e-12);
  EXPECT_NEAR(h.c[0].contact.normal.z(), 1.0e-3 / dist, 1e-12);
  // Continuity with the top face when the centre crosses the rim line: overlap -> r - z.
  const auto inside = plate_hits(g1_plate(), Vec3(5.5e-3 - 1e-12, 3.0e-3, 1.0e-3), 1.5e-3);
  const auto outside = plate_hits(g1_plate(), Vec3(5.5e-3 + 1e-12, 3.0e-3, 1.0e-3), 1.5e-3);
  ASSERT_EQ(inside.n, 1);
  ASSERT_EQ(outside.n, 1);
  EXPECT_EQ(outside.c[0].feature, kTopFace);
  EXPECT_NEAR(inside.c[0].contact.overlap, outside.c[0].contact.overlap, 1e-11);
}

// A sphere slightly larger than the hole wedged inside it touches two opposite walls: two contacts
// with opposite normals (a real two-point contact, no Voronoi double count).
TEST(SolverCollide, WedgedInHoleTouchesBothWalls) {
  const Vec3 c(3.0e-3, 3.0e-3, -0.5e-3);  // centre of hole (5, 5), mid-thickness
  const auto h = plate_hits(g1_plate(), c, 2.6e-3);
  ASSERT_EQ(h.n, 4);  // all four walls at 2.5 mm
  Vec3 sum = Vec3::Zero();
  for (int k = 0; k < h.n; ++k) {
    EXPECT_NEAR(h.c[k].contact.overlap, 0.1e-3, 1e-15);
    sum += h.c[k].contact.normal;
  }
  EXPECT_LT(sum.norm(), 1e-12);
}

// Square-hole corner: from inside, the two adjacent walls are the contacts (no corner feature).
TEST(SolverCollide, HoleCornerUsesBothWalls) {
  const Vec3 c(5.0e-3, 5.0e-3, -0.5e-3);  // 0.5 mm from the +x and +y walls of hole (5, 5)
  const auto h = plate_hits(g1_plate(), c, 1.0e-3);
  ASSERT_EQ(h.n, 2);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(h.c[k].contact.overlap, 0.5e-3, 1e-15);
}

TEST(SolverCollide, BottomFaceAndBottomRim) {
  const auto face = plate_hits(g1_plate(), Vec3(0.0, 0.0, -2.0e-3), 1.5e-3);
  ASSERT_EQ(face.n, 1);
  EXPECT_EQ(face.c[0].feature, kBottomFace);
  EXPECT_NEAR(face.c[0].contact.overlap, 0.5e-3, 1e-15);
  EXPECT_NEAR(face.c[0].contact.normal.z(), -1.0, 1e-15);
  const auto rim = plate_hits(g1_plate(), Vec3(5.0e-3, 3.0e-3, -2.0e-3), 1.5e-3);
  ASSERT_EQ(rim.n, 1);
  EXPECT_NEAR(rim.c[0].contact.overlap, 1.5e-3 - std::hypot(0.5e-3, 1.0e-3), 1e-15);
  EXPECT_LT(rim.c[0].contact.normal.z(), 0.0);
}

TEST(SolverCollide, FarFromDeckNoContact) {
  EXPECT_EQ(plate_hits(g1_plate(), Vec3(0, 0, 2e-3), 1.5e-3).n, 0);
  EXPECT_EQ(plate_hits(g1_plate(), Vec3(3e-3, 3e-3, 0.5e-3), 1.5e-3).n, 0);  // centred above a hole
}

// Rim of the deck: outside the cell block (x > 30 mm - ...) the plate is solid.
TEST(SolverCollide, RimBarIsSolid) {
  Deck d;
  d.length_m = 0.061;  // 10 cells of 6 mm + 0.5 mm extra rim each side
  d.width_m = 0.06;
  d.surface = PunchedPlate{5.0e-3, 1.0e-3, HoleShape::square, 0.0};
  const auto g = std::get<PlateGeometry>(make_deck_geometry(d));
  EXPECT_EQ(g.nx, 10);
  const auto h = plate_hits(g, Vec3(0.0302, 3.0e-3, 1.0e-3), 1.5e-3);
  ASSERT_EQ(h.n, 1);
  EXPECT_EQ(h.c[0].feature, kTopFace);
}

TEST(SolverCollide, RoundHole) {
  const PlateGeometry g = g1_plate(HoleShape::round);
  // Inside hole (5, 5) at 2 mm from the axis, mid-thickness: wall at R = 2.5 mm.
  const auto h = plate_hits(g, Vec3(3.0e-3 + 2.0e-3, 3.0e-3, -0.5e-3), 0.7e-3);
  ASSERT_EQ(h.n, 1);
  EXPECT_NEAR(h.c[0].contact.overlap, 0.2e-3, 1e-15);
  EXPECT_NEAR(h.c[0].contact.normal.x(), -1.0, 1e-12);
  // Over the hole's square-cell corner region (outside the circle): top face.
  const auto f = plate_hits(g, Vec3(3.0e-3 + 2.2e-3, 3.0e-3 + 2.2e-3, 1.0e-3), 1.5e-3);
  ASSERT_EQ(f.n, 1);
  EXPECT_EQ(f.c[0].feature, kTopFace);
}

TEST(SolverCollide, SlottedHole) {
  const PlateGeometry g = g1_plate(HoleShape::slotted);
  EXPECT_NEAR(g.pitch_x, 10e-3, 1e-15);
  EXPECT_NEAR(g.pitch_y, 6e-3, 1e-15);
  EXPECT_EQ(g.nx, 6);
  // Centre of slot (3, 5) at x = 5 mm, y = 3 mm: 4.5 mm from the x ends, 2.5 mm from the long sides.
  const auto h = plate_hits(g, Vec3(5.0e-3 + 4.0e-3, 3.0e-3, -0.5e-3), 0.6e-3);
  ASSERT_EQ(h.n, 1);  // only the +x end wall at 0.5 mm
  EXPECT_NEAR(h.c[0].contact.overlap, 0.1e-3, 1e-15);
}

WireGeometry mesh() {
  Deck d;
  d.length_m = 0.06;
  d.width_m = 0.06;
  d.surface = WovenWire{5.0e-3, 1.0e-3};
  return std::get<WireGeometry>(make_deck_geometry(d));
}

// Stacked layers: x-wires (along x, at y = -30, -24, ... mm) have tops at z = 0; y-wires lie beneath.
TEST(SolverCollide, WovenWireStackedLayers) {
  const WireGeometry g = mesh();
  EXPECT_EQ(g.nx, 10);
  FeatureContact out[kMaxDeckContacts];
  // Sphere resting straight above an x-wire at y = 0.
  int n = collide_sphere_wires(g, Vec3(1.0e-3, 0.0, 1.4e-3), 1.5e-3, out);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(out[0].feature, kXWireBase + 5);
  EXPECT_NEAR(out[0].contact.overlap, 0.1e-3, 1e-15);
  EXPECT_NEAR(out[0].contact.normal.z(), 1.0, 1e-15);
  // Above a y-wire (x = 0), between x-wires: the wire top is at z = -1 mm.
  n = collide_sphere_wires(g, Vec3(0.0, 3.0e-3, -1.0e-3 + 1.4e-3), 1.5e-3, out);
  ASSERT_EQ(n, 1);
  EXPECT_EQ(out[0].feature, kYWireBase + 5);
  EXPECT_NEAR(out[0].contact.overlap, 0.1e-3, 1e-15);
  // Sphere centred in an opening larger than the aperture: touches both neighbouring x-wires and
  // both y-wires.
  n = collide_sphere_wires(g, Vec3(3.0e-3, 3.0e-3, -1.0e-3), 2.8e-3, out);
  EXPECT_EQ(n, 4);
}

TEST(SolverCollide, SideWalls) {
  FeatureContact out[4];
  int n = collide_sphere_side_walls(0.03, 0.03, 1e-3, Vec3(0.0295, -0.0295, 0.01), 1e-3, out);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(out[0].feature, kWallXPlus);
  EXPECT_NEAR(out[0].contact.overlap, 0.5e-3, 1e-15);
  EXPECT_NEAR(out[0].contact.normal.x(), -1.0, 1e-15);
  EXPECT_EQ(out[1].feature, kWallYMinus);
  // Below the deck underside there are no walls.
  EXPECT_EQ(collide_sphere_side_walls(0.03, 0.03, 1e-3, Vec3(0.0295, 0.0, -1.5e-3), 1e-3, out), 0);
}

}  // namespace
}  // namespace sievebench::solver
