// Narrow phase: sphere against sphere, plane, punched-plate features, woven wires, side walls.
// Every function is pure and returns the normal (towards the sphere centre) and overlap of each
// contact; positions are relative to the body's frame (deck features: deck frame minus the deck's
// displacement).
//
// Punched plate: one contact per touched FEATURE, with disjoint feature regions so that no
// configuration counts the same piece of solid twice (a sphere resting on a junction of bars gets one
// contact, not one per overlapping box):
//   top face      z = 0,  only where the centre's projection lies outside every hole and z_c >= -t/2
//   bottom face   z = -t, projection outside every hole and z_c < -t/2
//   hole wall     (one per side; round holes: the cylinder), centre projection inside the hole and
//                 -t <= z_c <= 0; distance to the wall plane (cylinder)
//   rim edge      top (z_c > 0) or bottom (z_c < -t) edge of each hole side; distance to the edge line
//                 (round holes: to the rim circle)
// The reflex corner edges of square holes need no feature: from inside the hole the two adjacent
// walls are always at least as close. Only the hole whose cell contains the centre's projection is
// examined (O(1) per sphere). Known approximation: a sphere deep in a square-hole corner touching
// both rims switches from two edge contacts to one face contact when its centre crosses over the bar;
// round-hole rims give one contact at the nearest rim point (a sphere exactly on the hole axis,
// larger than the hole, really has a ring contact).
#pragma once

#include <cmath>
#include <optional>

#include "solver/contact/contact_geometry.h"
#include "solver/deck/deck_geometry.h"

namespace sievebench::solver {

struct FeatureContact {
  int feature = 0;
  ContactPoint contact;
};

// Upper bound of simultaneous contacts one sphere can have with the deck surface (plate: 4 hole sides;
// woven wire: up to 6 per direction, enough for spheres up to d < 5 pitches); further ones are dropped.
inline constexpr int kMaxDeckContacts = 12;

// Sphere i (centre x_i, radius r_i) against sphere j; normal from j to i.
inline std::optional<ContactPoint> collide_sphere_sphere(const Vec3& x_i, double r_i, const Vec3& x_j, double r_j) {
  const Vec3 d = x_i - x_j;
  const double rs = r_i + r_j;
  const double d2 = d.squaredNorm();
  if (!(d2 < rs * rs)) return std::nullopt;
  const double dist = std::sqrt(d2);
  if (dist == 0.0) return ContactPoint{Vec3::UnitZ(), rs};
  return ContactPoint{d / dist, rs - dist};
}

// Sphere against the half-space behind the plane through `point` with outward unit `normal`.
inline std::optional<ContactPoint> collide_sphere_plane(const Vec3& c, double r, const Vec3& point, const Vec3& normal) {
  const double overlap = r - (c - point).dot(normal);
  if (!(overlap > 0.0)) return std::nullopt;
  return ContactPoint{normal, overlap};
}

// Sphere (centre c relative to the deck, radius r) against the plate; writes up to kMaxDeckContacts
// contacts to `out`, returns their number.
int collide_sphere_plate(const PlateGeometry& plate, const Vec3& c, double r, FeatureContact* out);

// Sphere against the woven-wire mesh (stacked layers, see deck_geometry.h).
int collide_sphere_wires(const WireGeometry& mesh, const Vec3& c, double r, FeatureContact* out);

inline int collide_sphere_deck(const DeckGeometry& deck, const Vec3& c, double r, FeatureContact* out) {
  if (const auto* p = std::get_if<PlateGeometry>(&deck)) return collide_sphere_plate(*p, c, r, out);
  return collide_sphere_wires(std::get<WireGeometry>(deck), c, r, out);
}

// The four side walls x = +-half_length, y = +-half_width (inward normals), present for
// z >= -depth (below the underside there are none). At most 4 contacts.
int collide_sphere_side_walls(double half_length, double half_width, double depth, const Vec3& c, double r,
                              FeatureContact* out);

}  // namespace sievebench::solver
