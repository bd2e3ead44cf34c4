// Normal restitution and contact duration of the linear spring-dashpot (docs/screening-models.md §4.1,
// §6.1.2) for sphere-sphere, sphere-plane and sphere-rim-edge contacts, e in {0.1 ... 0.9}; energy
// conservation at e = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <tuple>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

enum class Geometry { sphere_sphere, sphere_plane, sphere_edge };

std::string name_of(Geometry g) {
  switch (g) {
    case Geometry::sphere_sphere: return "SphereSphere";
    case Geometry::sphere_plane: return "SpherePlane";
    case Geometry::sphere_edge: return "SphereEdge";
  }
  return "";
}

constexpr double kR = 1.5e-3;     // 3 mm spheres
constexpr double kGap = 0.05e-3;  // initial surface gap

// Edge of hole (5, 5) of the G1 plate: the +x side at x = 5.5 mm, z = 0; approach along its bisector.
const Vec3 kEdgePoint(5.5e-3, 3.0e-3, 0.0);
const Vec3 kEdgeNormal = Vec3(-1.0, 0.0, 1.0).normalized();

struct Impact {
  double restitution = 0.0;      // -v_n after / v_n before
  double duration_s = 0.0;       // steps with overlap > 0, times dt
  double expected_tc_s = 0.0;
  double dt_s = 0.0;
  PairParams pair;       // the contact's pair parameters
  double r_eff_m = 0.0;  // R* of the contact
};

// `law` sets the normal law of both pair kinds (default: the base scene's linear law).
Impact impact(Geometry geom, double e, double fraction_of_tc, void (*law)(Scene&) = nullptr) {
  Scene s = geom == Geometry::sphere_edge ? testing::base_scene() : testing::blank_deck_scene(e, 0.5, 0.0);
  if (law) law(s);
  s.material.particle_particle.restitution = e;
  s.material.particle_wall.restitution = e;
  s.gravity_m_s2 = 0.0;
  testing::set_time_step(s, fraction_of_tc);
  Vec3 centre;
  switch (geom) {
    case Geometry::sphere_sphere:
      testing::use_packing(s, {{1, 0, 2 * kR, -kR - kGap, 0.0, 0.02}, {2, 0, 2 * kR, kR + kGap, 0.0, 0.02}});
      break;
    case Geometry::sphere_plane:
      testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + kGap}});
      break;
    case Geometry::sphere_edge:
      centre = kEdgePoint + (kR + kGap) * kEdgeNormal;
      testing::use_packing(s, {{1, 0, 2 * kR, centre.x(), centre.y(), centre.z()}});
      break;
  }
  Engine eng(s, initial_particles(s));
  auto& p = eng.state();
  Vec3 n;  // normal of the contact, from the partner to particle 0
  std::function<double()> overlap;
  std::function<double()> v_n;
  switch (geom) {
    case Geometry::sphere_sphere:
      p.v[0] = Vec3(0.5, 0, 0);
      p.v[1] = Vec3(-0.5, 0, 0);
      n = -Vec3::UnitX();
      overlap = [&] { return 2 * kR - (p.x[0] - p.x[1]).norm(); };
      v_n = [&] { return (p.v[0] - p.v[1]).dot(n); };
      break;
    case Geometry::sphere_plane:
      p.v[0] = Vec3(0, 0, -1.0);
      n = Vec3::UnitZ();
      overlap = [&] { return kR - p.x[0].z(); };
      v_n = [&] { return p.v[0].dot(n); };
      break;
    case Geometry::sphere_edge:
      p.v[0] = -kEdgeNormal;
      n = kEdgeNormal;
      overlap = [&] {
        const Vec3 d = p.x[0] - kEdgePoint;
        return kR - std::hypot(d.x(), d.z());
      };
      v_n = [&] { return p.v[0].dot(n); };
      break;
  }
  eng.prepare();
  const double v_before = v_n();
  int in_contact = 0;
  bool started = false;
  for (int k = 0; k < 200000; ++k) {
    eng.step();
    const bool touching = overlap() > 0.0;
    if (touching) {
      started = true;
      ++in_contact;
    } else if (started) {
      break;
    }
  }
  Impact out;
  out.restitution = -v_n() / v_before;
  out.dt_s = eng.dt();
  out.duration_s = in_contact * eng.dt();
  const auto& mat = eng.material();
  out.pair = geom == Geometry::sphere_sphere ? mat.pp(0, 0) : mat.pw(0);
  out.expected_tc_s = out.pair.contact_time;
  out.r_eff_m = geom == Geometry::sphere_sphere ? 0.5 * kR : kR;
  return out;
}

class VerificationRestitution : public ::testing::TestWithParam<std::tuple<Geometry, double>> {};

// At dt = t_c,min/200 the realised e matches the target: the scheme (velocity Verlet with the
// half-step velocity in the dashpot, contact detected at whole steps) has an O(dt/t_c) error: at
// t_c/20 the LIGGGHTS reference is 1-4 % low (docs/screening-models.md §6.2), so at t_c/200 the error
// is ~0.1-0.4 %. Tolerance: 1 % of e (two-sided), plus 0.002 absolute for the smallest e.
// Contact duration: the overlap is sampled at whole steps, so the count is within +-1 step of the
// exact t_c = pi / sqrt(k/m - (gamma/2m)^2) plus the same O(dt) scheme error: tolerance 3 dt.
TEST_P(VerificationRestitution, MatchesTargetAndContactTime) {
  const auto [geom, e] = GetParam();
  const Impact r = impact(geom, e, 1.0 / 200.0);
  EXPECT_NEAR(r.restitution, e, 0.01 * e + 0.002);
  EXPECT_NEAR(r.duration_s, r.expected_tc_s, 3.0 * r.dt_s);
}

INSTANTIATE_TEST_SUITE_P(
    Sweep, VerificationRestitution,
    ::testing::Combine(::testing::Values(Geometry::sphere_sphere, Geometry::sphere_plane, Geometry::sphere_edge),
                       ::testing::Values(0.1, 0.3, 0.5, 0.7, 0.9)),
    [](const auto& param_info) {
      return name_of(std::get<0>(param_info.param)) + "_e" +
             std::to_string(static_cast<int>(std::get<1>(param_info.param) * 10 + 0.5));
    });

// The same single contact at the G1 step (t_c,min/20): the scheme's known deficit, comparable with
// LIGGGHTS 3.8.0 (wall 0.494, pair 0.480 at e = 0.5; docs/screening-models.md §6.2). Two-sided band:
// realised e between 0.46 and 0.505 (deficit no larger than the peer's plus its +-0.5 % onset
// wobble, and no gain beyond 1 %).
TEST(VerificationRestitutionAtG1Step, DeficitLikePeerScheme) {
  for (const Geometry g : {Geometry::sphere_sphere, Geometry::sphere_plane}) {
    const Impact r = impact(g, 0.5, 1.0 / 20.0);
    EXPECT_GT(r.restitution, 0.46) << name_of(g);
    EXPECT_LT(r.restitution, 0.505) << name_of(g);
  }
}

// Apex energies (kinetic + potential, relative to the initial energy) of a sphere bouncing on the
// plane at e = 1 under gravity, dropped from 2 mm.
std::vector<double> elastic_apex_energies(double fraction_of_tc, int bounces, void (*law)(Scene&) = nullptr) {
  Scene s = testing::blank_deck_scene(1.0, 0.0, 9.81);
  if (law) law(s);
  testing::set_time_step(s, fraction_of_tc);
  const double h0 = 2.0e-3;  // drop height of the lowest point
  testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + h0}});
  Engine eng(s, initial_particles(s));
  eng.prepare();
  auto& p = eng.state();
  const double m = p.mass[0];
  const double e0 = m * 9.81 * (kR + h0);
  std::vector<double> apex;
  bool was_up = false;
  for (int k = 0; k < 5000000 && static_cast<int>(apex.size()) < bounces; ++k) {
    eng.step();
    const bool up = p.v[0].z() > 0.0;
    if (was_up && !up) apex.push_back((0.5 * m * p.v[0].squaredNorm() + m * 9.81 * p.x[0].z()) / e0);
    was_up = up;
  }
  return apex;
}

// e = 1: no energy gain over 30 bounces at a resolved step (t_c/200): every apex energy within
// 1e-4 of the initial one. At larger steps velocity Verlet (symplectic, but the contact force has a
// kink at delta = 0, so there is no global shadow Hamiltonian) gains a little energy per bounce;
// that gain must be a discretisation error: bounded (< 2e-4 per bounce at the G1 step t_c/20) and
// shrinking at least like dt^2 ((50/20)^2 = 6.25; required factor > 3).
TEST(VerificationRestitutionElastic, NoEnergyGainOverManyBounces) {
  const auto fine = elastic_apex_energies(1.0 / 200.0, 30);
  ASSERT_EQ(fine.size(), 30u);
  for (const double e : fine) EXPECT_NEAR(e, 1.0, 1e-4);
  const auto g20 = elastic_apex_energies(1.0 / 20.0, 30);
  const auto g50 = elastic_apex_energies(1.0 / 50.0, 30);
  ASSERT_EQ(g20.size(), 30u);
  ASSERT_EQ(g50.size(), 30u);
  const double gain20 = (g20.back() - 1.0) / 30.0, gain50 = (g50.back() - 1.0) / 30.0;
  EXPECT_LT(gain20, 2e-4);
  EXPECT_GT(gain20, -2e-4);
  EXPECT_LT(std::abs(gain50), std::abs(gain20) / 3.0);
}

// ---- every normal law (typed over NormalLawParams, contact_rig.h) -----------------------------

template <class Law>
class VerificationRestitutionLaw : public ::testing::Test {};
TYPED_TEST_SUITE(VerificationRestitutionLaw, testing::Laws, testing::LawName);

// Each law against its own reference at 1 m/s approach (linear: e and the exact t_c; Hertz: the
// damped Hertz ODE integrated by RK4, contact_rig.h), dt = t_c,min/200 of the law. Tolerances as
// MatchesTargetAndContactTime above: the scheme's O(dt/t_c) error is ~0.1-0.4 % at t_c/200 -> 1 %
// of e plus 0.002; the duration counts whole steps -> 3 dt.
TYPED_TEST(VerificationRestitutionLaw, MatchesTheLawsReference) {
  for (const Geometry g : {Geometry::sphere_sphere, Geometry::sphere_plane, Geometry::sphere_edge}) {
    for (const double e : {0.1, 0.5, 0.9}) {
      SCOPED_TRACE(name_of(g) + " e = " + std::to_string(e));
      const Impact r = impact(g, e, 1.0 / 200.0, testing::LawRig<TypeParam>::apply);
      const testing::ReferenceImpact ref = testing::LawRig<TypeParam>::reference(r.pair, e, r.r_eff_m, 1.0);
      EXPECT_NEAR(r.restitution, ref.restitution, 0.01 * ref.restitution + 0.002);
      EXPECT_NEAR(r.duration_s, ref.contact_time_s, 3.0 * r.dt_s);
    }
  }
}

// e = 1: every apex energy of 30 bounces within 1e-4 of the initial one at t_c/200 (as
// NoEnergyGainOverManyBounces above).
TYPED_TEST(VerificationRestitutionLaw, ElasticBouncesKeepTheEnergy) {
  const auto apex = elastic_apex_energies(1.0 / 200.0, 30, testing::LawRig<TypeParam>::apply);
  ASSERT_EQ(apex.size(), 30u);
  for (const double e : apex) EXPECT_NEAR(e, 1.0, 1e-4);
}

}  // namespace
}  // namespace sievebench::solver
