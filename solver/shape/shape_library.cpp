#include "solver/shape/shape_library.h"
#include "solver/message_number.h"

#include <cmath>
#include <sstream>

namespace sievebench::solver {

namespace {

using ProblemList = std::vector<std::pair<std::string, std::string>>;

void spacing(ProblemList& out, double s) {
  if (!(std::isfinite(s) && s > 0.0 && s <= 1.0))
    out.emplace_back("/spacing_ratio", "must be in (0, 1] (centre distance / member diameter), got " + message_number(s));
}

// Square-lattice disc: points (i, j) s with |p| <= (D - t)/2 (+ 1e-9 relative slack for round-off).
MemberList disc_members(const DiscShape& d) {
  const double t = 1.0, rim = 0.5 * (d.aspect_ratio - 1.0);
  const int n = d.spheres_across;
  const double step = n > 1 ? 2.0 * rim / (n - 1) : 0.0;
  MemberList out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = -rim + i * step, y = -rim + j * step;
      if (x * x + y * y <= rim * rim * (1.0 + 1e-9)) out.push_back({Vec3(x, y, 0.0), 0.5 * t});
    }
  return out;
}

}  // namespace

bool is_sphere(const ShapeSpec& shape) { return std::holds_alternative<SphereShape>(shape); }

ProblemList shape_problems(const ShapeSpec& shape) {
  ProblemList out;
  if (const auto* r = std::get_if<RodShape>(&shape)) {
    if (!(std::isfinite(r->aspect_ratio) && r->aspect_ratio >= 1.0))
      out.emplace_back("/aspect_ratio", "must be >= 1 (length / diameter), got " + message_number(r->aspect_ratio));
    if (r->sphere_count < 2 || r->sphere_count > kMaxClumpMembers)
      out.emplace_back("/sphere_count", "must be in [2, " + std::to_string(kMaxClumpMembers) + "], got " +
                                            std::to_string(r->sphere_count));
    else if (out.empty() && (r->aspect_ratio - 1.0) / (r->sphere_count - 1) > 1.0 + 1e-12)
      out.emplace_back("/sphere_count", "too few spheres: centre spacing " +
                                            message_number((r->aspect_ratio - 1.0) / (r->sphere_count - 1)) +
                                            " diameters leaves gaps; need >= " +
                                            std::to_string(static_cast<int>(std::ceil(r->aspect_ratio - 1.0)) + 1));
  } else if (const auto* d = std::get_if<DiscShape>(&shape)) {
    if (!(std::isfinite(d->aspect_ratio) && d->aspect_ratio >= 1.0))
      out.emplace_back("/aspect_ratio", "must be >= 1 (diameter / thickness), got " + message_number(d->aspect_ratio));
    if (d->spheres_across < 2 || d->spheres_across > 22)
      out.emplace_back("/spheres_across", "must be in [2, 22], got " + std::to_string(d->spheres_across));
    else if (out.empty() && (d->aspect_ratio - 1.0) / (d->spheres_across - 1) > 1.0 + 1e-12)
      out.emplace_back("/spheres_across", "too few spheres: lattice spacing " +
                                              message_number((d->aspect_ratio - 1.0) / (d->spheres_across - 1)) +
                                              " thicknesses leaves gaps");
  } else if (const auto* c = std::get_if<CuboidShape>(&shape)) {
    const char* keys[3] = {"/spheres_x", "/spheres_y", "/spheres_z"};  // the JSON keys (jobs/documents/scene_json.cpp)
    const int n[3] = {c->nx, c->ny, c->nz};
    for (int k = 0; k < 3; ++k)
      if (n[k] < 1 || n[k] > 8) out.emplace_back(keys[k], "must be in [1, 8], got " + std::to_string(n[k]));
    spacing(out, c->spacing_ratio);
  } else if (const auto* t = std::get_if<TetrahedronShape>(&shape)) {
    spacing(out, t->spacing_ratio);
  } else if (const auto* b = std::get_if<DumbbellShape>(&shape)) {
    spacing(out, b->spacing_ratio);
  } else if (const auto* u = std::get_if<UserClumpShape>(&shape)) {
    const int n = static_cast<int>(u->members.size());
    if (n < 1 || n > kMaxClumpMembers)
      out.emplace_back("/members", "needs 1 to " + std::to_string(kMaxClumpMembers) + " members, got " +
                                       std::to_string(n));
    for (int k = 0; k < n && out.size() < 20; ++k) {
      const auto& m = u->members[k];
      const std::string p = "/members/" + std::to_string(k);
      if (!(std::isfinite(m.radius) && m.radius > 0.0)) out.emplace_back(p + "/radius_rel", "must be > 0, got " + message_number(m.radius));
      if (!(std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.z)))
        out.emplace_back(p + "/offset_rel", "must be finite");
    }
  }
  return out;
}

MemberList raw_members(const ShapeSpec& shape) {
  MemberList out;
  if (std::holds_alternative<SphereShape>(shape)) {
    out.push_back({Vec3::Zero(), 0.5});
  } else if (const auto* r = std::get_if<RodShape>(&shape)) {
    const double span = r->aspect_ratio - 1.0;
    for (int k = 0; k < r->sphere_count; ++k)
      out.push_back({Vec3(-0.5 * span + span * k / (r->sphere_count - 1), 0.0, 0.0), 0.5});
  } else if (const auto* d = std::get_if<DiscShape>(&shape)) {
    out = disc_members(*d);
  } else if (const auto* c = std::get_if<CuboidShape>(&shape)) {
    const double s = c->spacing_ratio;
    for (int i = 0; i < c->nx; ++i)
      for (int j = 0; j < c->ny; ++j)
        for (int k = 0; k < c->nz; ++k)
          out.push_back({Vec3((i - 0.5 * (c->nx - 1)) * s, (j - 0.5 * (c->ny - 1)) * s, (k - 0.5 * (c->nz - 1)) * s), 0.5});
  } else if (const auto* t = std::get_if<TetrahedronShape>(&shape)) {
    // Alternate corners of a cube of side a/sqrt(2): edge a = spacing_ratio.
    const double h = 0.5 * t->spacing_ratio / std::sqrt(2.0);
    for (const Vec3& v : {Vec3(h, h, h), Vec3(h, -h, -h), Vec3(-h, h, -h), Vec3(-h, -h, h)}) out.push_back({v, 0.5});
  } else if (const auto* b = std::get_if<DumbbellShape>(&shape)) {
    out.push_back({Vec3(-0.5 * b->spacing_ratio, 0.0, 0.0), 0.5});
    out.push_back({Vec3(0.5 * b->spacing_ratio, 0.0, 0.0), 0.5});
  } else {
    for (const auto& m : std::get<UserClumpShape>(shape).members) out.push_back({Vec3(m.x, m.y, m.z), m.radius});
  }
  return out;
}

}  // namespace sievebench::solver
