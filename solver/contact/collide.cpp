#include "solver/contact/collide.h"

#include <algorithm>

namespace sievebench::solver {

namespace {

// Contact of a sphere with the straight edge or wall of one hole side. `e` is the in-plane distance
// from the centre to the side's plane (> 0 inside the hole), `dir` the in-plane unit vector from the
// wall towards the hole interior, z the centre height, t the plate thickness.
inline bool side_contact(double e, const Vec3& dir, double z, double t, double r, ContactPoint& cp) {
  double dz = 0.0;
  if (z > 0.0) dz = z;
  else if (z < -t) dz = z + t;
  const double dist2 = e * e + dz * dz;
  if (!(dist2 < r * r)) return false;
  const double dist = std::sqrt(dist2);
  if (dist > 0.0) cp.normal = (e * dir + Vec3(0.0, 0.0, dz)) / dist;
  else cp.normal = dir;
  cp.overlap = r - dist;
  return true;
}

}  // namespace

int collide_sphere_plate(const PlateGeometry& g, const Vec3& c, double r, FeatureContact* out) {
  const double t = g.thickness;
  if (!(c.z() - r < 0.0 && c.z() + r > -t)) return 0;
  const int ix = static_cast<int>(std::floor((c.x() - g.x0) / g.pitch_x));
  const int iy = static_cast<int>(std::floor((c.y() - g.y0) / g.pitch_y));
  bool in_hole = false;
  double dx = 0.0, dy = 0.0;
  if (ix >= 0 && ix < g.nx && iy >= 0 && iy < g.ny) {
    dx = c.x() - (g.x0 + (ix + 0.5) * g.pitch_x);
    dy = c.y() - (g.y0 + (iy + 0.5) * g.pitch_y);
    if (g.hole == HoleShape::round) in_hole = dx * dx + dy * dy < g.radius * g.radius;
    else in_hole = std::abs(dx) < g.half_x && std::abs(dy) < g.half_y;
  }
  if (!in_hole) {
    if (c.z() >= -0.5 * t) {
      const double overlap = r - c.z();
      if (!(overlap > 0.0)) return 0;
      out[0] = {kTopFace, {Vec3::UnitZ(), overlap}};
    } else {
      const double overlap = r + (c.z() + t);
      if (!(overlap > 0.0)) return 0;
      out[0] = {kBottomFace, {-Vec3::UnitZ(), overlap}};
    }
    return 1;
  }
  const int base = kHoleFeatureBase + 16 * (iy * g.nx + ix);
  // Local ids: side s in {0: -x, 1: +x, 2: -y, 3: +y}; +4 for top rim, +8 for bottom rim.
  const int zpart = c.z() > 0.0 ? 4 : (c.z() < -t ? 8 : 0);
  int n = 0;
  ContactPoint cp;
  if (g.hole == HoleShape::round) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const Vec3 inward = rho > 0.0 ? Vec3(-dx / rho, -dy / rho, 0.0) : Vec3::UnitX();
    if (side_contact(g.radius - rho, inward, c.z(), t, r, cp)) out[n++] = {base + zpart, cp};
    return n;
  }
  if (side_contact(g.half_x + dx, Vec3::UnitX(), c.z(), t, r, cp)) out[n++] = {base + zpart + 0, cp};
  if (side_contact(g.half_x - dx, -Vec3::UnitX(), c.z(), t, r, cp)) out[n++] = {base + zpart + 1, cp};
  if (side_contact(g.half_y + dy, Vec3::UnitY(), c.z(), t, r, cp)) out[n++] = {base + zpart + 2, cp};
  if (side_contact(g.half_y - dy, -Vec3::UnitY(), c.z(), t, r, cp)) out[n++] = {base + zpart + 3, cp};
  return n;
}

int collide_sphere_wires(const WireGeometry& g, const Vec3& c, double r, FeatureContact* out) {
  const double reach = r + g.wire_radius;
  int n = 0;
  // Wires along x (axis parallel to x) at y_k = y0 + k p, axis height -w/2.
  const double zx = c.z() + g.wire_radius;
  if (std::abs(zx) < reach) {
    const int k0 = std::max(0, static_cast<int>(std::ceil((c.y() - reach - g.y0) / g.pitch)));
    const int k1 = std::min(g.ny, static_cast<int>(std::floor((c.y() + reach - g.y0) / g.pitch)));
    for (int k = k0; k <= k1 && n < kMaxDeckContacts; ++k) {
      const double dy = c.y() - (g.y0 + k * g.pitch);
      const double dist2 = dy * dy + zx * zx;
      if (!(dist2 < reach * reach)) continue;
      const double dist = std::sqrt(dist2);
      const Vec3 normal = dist > 0.0 ? Vec3(0.0, dy / dist, zx / dist) : Vec3::UnitZ();
      out[n++] = {kXWireBase + k, {normal, reach - dist}};
    }
  }
  // Wires along y at x_k = x0 + k p, axis height -3w/2 (directly beneath the x layer).
  const double zy = c.z() + 3.0 * g.wire_radius;
  if (std::abs(zy) < reach) {
    const int k0 = std::max(0, static_cast<int>(std::ceil((c.x() - reach - g.x0) / g.pitch)));
    const int k1 = std::min(g.nx, static_cast<int>(std::floor((c.x() + reach - g.x0) / g.pitch)));
    for (int k = k0; k <= k1 && n < kMaxDeckContacts; ++k) {
      const double dx = c.x() - (g.x0 + k * g.pitch);
      const double dist2 = dx * dx + zy * zy;
      if (!(dist2 < reach * reach)) continue;
      const double dist = std::sqrt(dist2);
      const Vec3 normal = dist > 0.0 ? Vec3(dx / dist, 0.0, zy / dist) : Vec3::UnitZ();
      out[n++] = {kYWireBase + k, {normal, reach - dist}};
    }
  }
  return n;
}

int collide_sphere_side_walls(double half_length, double half_width, double depth, const Vec3& c, double r,
                              FeatureContact* out) {
  if (c.z() < -depth) return 0;
  int n = 0;
  double o = r - (c.x() + half_length);
  if (o > 0.0) out[n++] = {kWallXMinus, {Vec3::UnitX(), o}};
  o = r - (half_length - c.x());
  if (o > 0.0) out[n++] = {kWallXPlus, {-Vec3::UnitX(), o}};
  o = r - (c.y() + half_width);
  if (o > 0.0) out[n++] = {kWallYMinus, {Vec3::UnitY(), o}};
  o = r - (half_width - c.y());
  if (o > 0.0) out[n++] = {kWallYPlus, {-Vec3::UnitY(), o}};
  return n;
}

}  // namespace sievebench::solver
