#include "solver/contact/impact.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "solver/engine.h"
#include "solver/material.h"
#include "solver/time_step.h"

namespace sievebench::solver {

namespace {

int class_index(const Scene& scene, const std::string& name, const std::string& text) {
  const auto& classes = scene.particles.classes;
  for (size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].name != name) continue;
    if (!std::holds_alternative<SphereShape>(classes[k].shape))
      throw std::invalid_argument("pair \"" + text + "\": class \"" + name + "\" is not a sphere class (clump impacts are not supported)");
    return static_cast<int>(k);
  }
  std::string known;
  for (const auto& c : classes) known += (known.empty() ? "" : ", ") + c.name;
  throw std::invalid_argument("pair \"" + text + "\": no size class \"" + name + "\" in the scene (classes: " + known +
                              ")");
}

}  // namespace

ImpactPair parse_impact_pair(const Scene& scene, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos)
    throw std::invalid_argument("pair \"" + text + "\": expected CLASS:CLASS or CLASS:wall");
  ImpactPair p;
  p.class_i = class_index(scene, text.substr(0, colon), text);
  const std::string second = text.substr(colon + 1);
  if (second != "wall") p.class_j = class_index(scene, second, text);
  return p;
}

ImpactOutcome simulate_impact(const Scene& scene, const ImpactPair& pair, double speed_m_s, double angle_rad) {
  if (!(speed_m_s > 0.0 && std::isfinite(speed_m_s))) throw std::invalid_argument("impact speed must be > 0 m/s");
  if (!(angle_rad >= 0.0 && angle_rad < 0.5 * std::numbers::pi))
    throw std::invalid_argument("impact angle must be in [0, 90) deg");
  const MaterialTable mat = derive_material(scene);
  const double dt = resolve_time_step(scene.run, mat.min_contact_time_s);

  Scene s = scene;
  s.gravity_m_s2 = 0.0;
  s.run.time_step = FixedTimeStep{dt};
  s.run.settle_time_s = 0.0;
  s.motion = LinearMotion{25.0, 0.0, 0.0};
  s.deck.inclination_rad = 0.0;
  s.deck.length_m = s.deck.width_m = 1.0;
  s.deck.surface = PunchedPlate{1.0e-6, 2.0, HoleShape::square, 0.0};  // no hole cell: a flat top face
  const auto& classes = s.particles.classes;
  const double ri = 0.5 * classes[pair.class_i].diameter_m;
  const double rj = pair.class_j ? 0.5 * classes[*pair.class_j].diameter_m : 0.0;
  const double mi = mat.class_mass_kg[pair.class_i];
  const double mj = pair.class_j ? mat.class_mass_kg[*pair.class_j] : 0.0;
  const double v_t = speed_m_s * std::tan(angle_rad);
  // Start two steps of approach apart, so that the contact begins at once.
  const double gap = 2.0 * speed_m_s * dt;
  ImportedPacking packing;
  packing.source = "impact";
  if (pair.class_j) {
    const double z = 0.05 + std::max(ri, rj);
    packing.particles = {{1, pair.class_i, 2 * ri, -ri - 0.5 * gap, 0.0, z}, {2, *pair.class_j, 2 * rj, rj + 0.5 * gap, 0.0, z}};
  } else {
    packing.particles = {{1, pair.class_i, 2 * ri, 0.0, 0.0, ri + gap}};
  }
  for (auto& c : s.particles.classes) {
    c.count = 0;
    c.mass_fraction.reset();
  }
  for (const auto& p : packing.particles) ++*s.particles.classes[p.size_class].count;
  s.particles.packing = packing;

  Engine eng(s, packing.particles);
  auto& st = eng.state();
  // n: unit normal from the partner to sphere i; t: the tangential direction of the impact.
  Vec3 n, t;
  if (pair.class_j) {
    n = -Vec3::UnitX();
    t = Vec3::UnitZ();
    const double f = mj / (mi + mj);
    st.v[0] = speed_m_s * f * Vec3::UnitX() + v_t * f * t;
    st.v[1] = -speed_m_s * (1.0 - f) * Vec3::UnitX() - v_t * (1.0 - f) * t;
  } else {
    n = Vec3::UnitZ();
    t = Vec3::UnitX();
    st.v[0] = -speed_m_s * n + v_t * t;
  }
  auto overlap = [&] { return pair.class_j ? ri + rj - (st.x[0] - st.x[1]).norm() : ri - st.x[0].z(); };
  auto v_rel = [&] { return pair.class_j ? Vec3(st.v[0] - st.v[1]) : Vec3(st.v[0]); };
  // Tangential velocity of the contact point of i relative to j's: u_t = v_t + (w_i r_i + w_j r_j) x n.
  auto u_t = [&] {
    const Vec3 spin = pair.class_j ? Vec3(ri * st.omega[0] + rj * st.omega[1]) : Vec3(ri * st.omega[0]);
    return (v_rel() + n.cross(spin)).dot(t);
  };
  eng.prepare();
  const double vn0 = v_rel().dot(n), ut0 = u_t();
  double prev = overlap(), t_on = -1.0;
  ImpactOutcome out;
  out.dt_s = eng.dt();
  for (long k = 1; k <= 1000000; ++k) {
    eng.step();
    if (eng.instability()) throw std::runtime_error("impact: the engine flagged an instability: " + eng.instability()->cause);
    const double o = overlap();
    out.max_overlap_m = std::max(out.max_overlap_m, o);
    if (o > 0.0 && prev <= 0.0 && t_on < 0.0) t_on = (k - 1 + prev / (prev - o)) * dt;
    if (o <= 0.0 && prev > 0.0) {
      out.contact_time_s = (k - 1 + prev / (prev - o)) * dt - t_on;
      out.restitution = -v_rel().dot(n) / vn0;
      if (angle_rad > 0.0) out.tangential_restitution = -u_t() / ut0;
      return out;
    }
    prev = o;
  }
  throw std::runtime_error("impact: the contact did not end within 10^6 time steps");
}

}  // namespace sievebench::solver
