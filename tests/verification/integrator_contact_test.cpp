// Single linear spring-dashpot contacts for every integration scheme: restitution and contact time of
// a head-on sphere pair and of a sphere against the plane at dt = t_c/20, t_c/50, t_c/200 against
// the analytic values (e = 0.5 by construction of gamma_n, t_c = pi / sqrt(k/m - (gamma/2m)^2);
// docs/screening-models.md §4.1), with the observed convergence order; energy at e = 1.
//
// Why the orders are what they are: the contact force jumps by gamma v_n at the onset and at the end
// (no clipping), which caps every scheme at an O(dt) error unless the scheme's force evaluation sees
// an accurate velocity. Velocity Verlet (and symplectic Euler, which coincides with it here: both
// start from F = 0 in free flight) feeds the dashpot the half-step velocity: order 1. Forward Euler:
// order 1. verlet_corrected / verlet_extrapolated feed it a full-step estimate with an O(dt^2) /
// O(dt^3) error: order 2. Gear's higher derivatives restart at each force jump: order 1 (Tuley et al.
// 2010; Danby et al., Comput. Chem. Eng. 58 (2013) 211), with a small coefficient.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "solver/material.h"
#include "tests/verification/contact_rig.h"
#include "tests/verification/integrator_typed.h"

namespace sievebench::solver {
namespace {

constexpr double kR = 1.5e-3;     // 3 mm spheres
constexpr double kGap = 0.05e-3;  // initial surface gap at 1 m/s approach

enum class Rig { pair, wall };

struct Impact {
  double restitution_error = 0.0;   // e_realised / e - 1
  double contact_time_error = 0.0;  // t_c,realised / t_c - 1
  bool clean = false;               // separated, never flagged unstable
};

// One impact at e = 0.5, dt = fraction * t_c of that contact. Contact time from the onset to the end
// of the overlap, both interpolated linearly between the steps (resolves the time to O(dt^2)).
Impact impact(IntegratorKind kind, Rig rig, double fraction) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 0.0);
  s.run.integrator = kind;
  const PairParams pp = rig == Rig::pair ? derive_material(s).pp(0, 0) : derive_material(s).pw(0);
  s.run.time_step = FixedTimeStep{fraction * pp.contact_time};
  if (rig == Rig::pair)
    testing::use_packing(s, {{1, 0, 2 * kR, -kR - kGap / 2, 0.0, 0.02}, {2, 0, 2 * kR, kR + kGap / 2, 0.0, 0.02}});
  else
    testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + kGap}});
  Engine eng(s, initial_particles(s));
  auto& p = eng.state();
  if (rig == Rig::pair) {
    p.v[0] = Vec3(0.5, 0, 0);
    p.v[1] = Vec3(-0.5, 0, 0);
  } else {
    p.v[0] = Vec3(0, 0, -1.0);
  }
  auto overlap = [&] { return rig == Rig::pair ? 2 * kR - (p.x[1] - p.x[0]).norm() : kR - p.x[0].z(); };
  auto v_n = [&] { return rig == Rig::pair ? (p.v[1] - p.v[0]).x() : p.v[0].z(); };
  eng.prepare();
  const double v0 = v_n(), dt = eng.dt();
  double prev = overlap(), t_on = std::numeric_limits<double>::quiet_NaN();
  Impact out;
  for (int k = 1; k < 100000 && !eng.instability(); ++k) {
    eng.step();
    const double o = overlap();
    if (o > 0.0 && prev <= 0.0) t_on = (k - 1 + prev / (prev - o)) * dt;
    if (o <= 0.0 && prev > 0.0) {
      out.contact_time_error = ((k - 1 + prev / (prev - o)) * dt - t_on) / pp.contact_time - 1.0;
      out.restitution_error = -v_n() / v0 / 0.5 - 1.0;
      out.clean = !eng.instability();
      return out;
    }
    prev = o;
  }
  return out;
}

// Per scheme: |e error| <= e_coeff (dt/t_c)^e_order with the observed order between order - 0.35
// and order + 0.4 (pre-asymptotic curvature at t_c/20 is within that band for all schemes here),
// and |t_c error| <= tc_coeff (dt/t_c)^tc_order. The coefficients are the measured leading
// coefficients (max over pair/wall and the three steps) with a 25-40 % margin: a regression bound
// that fails if a scheme's error constant grows, its order drops, or its sign structure changes.
struct Expectation {
  double e_order, e_coeff, tc_order, tc_coeff;
  bool conserves_energy;  // e = 1: energy error bounded and small (else: grows, forward Euler)
};
template <class S>
constexpr Expectation kExpect{};
// Measured |e err|/(dt/t_c): 0.67-0.80; |t_c err|/(dt/t_c): 0.33-0.37.
template <>
constexpr Expectation kExpect<VelocityVerlet>{1.0, 1.0, 1.0, 0.5, true};
// Measured 4.3-6.9 (the e = 0.5 contact gains energy); t_c: 0.49-0.68.
template <>
constexpr Expectation kExpect<ForwardEuler>{1.0, 8.5, 1.0, 0.9, false};
template <>
constexpr Expectation kExpect<SymplecticEuler>{1.0, 1.0, 1.0, 0.5, true};
// Measured |e err|/(dt/t_c)^2: 3.9-4.1; t_c: 0.10-0.17.
template <>
constexpr Expectation kExpect<VerletCorrected>{2.0, 5.0, 2.0, 0.25, true};
// Measured 0.30-0.45; t_c: 0.35-0.51.
template <>
constexpr Expectation kExpect<VerletExtrapolated>{2.0, 0.6, 2.0, 0.7, true};
// Measured 0.21-0.24; t_c: <= 0.1 (dt/t_c)^2.
template <>
constexpr Expectation kExpect<Gear5>{1.0, 0.3, 2.0, 0.15, true};

template <class S>
class VerificationIntegratorContact : public ::testing::Test {};
TYPED_TEST_SUITE(VerificationIntegratorContact, testing::Schemes, testing::SchemeName);

TYPED_TEST(VerificationIntegratorContact, RestitutionAndContactTimeConvergeAtTheSchemesOrder) {
  constexpr Expectation x = kExpect<TypeParam>;
  static_assert(x.e_order > 0.0, "state the expected contact behaviour of every scheme in kExpect");
  const std::vector<double> fractions{1.0 / 20, 1.0 / 50, 1.0 / 200};
  for (const Rig rig : {Rig::pair, Rig::wall}) {
    const char* name = rig == Rig::pair ? "pair" : "wall";
    std::vector<double> errors;
    for (const double f : fractions) {
      const Impact r = impact(testing::kind_of<TypeParam>(), rig, f);
      ASSERT_TRUE(r.clean) << name << " at dt/t_c = " << f;
      EXPECT_NEAR(r.restitution_error, 0.0, x.e_coeff * std::pow(f, x.e_order)) << name << " at dt/t_c = " << f;
      EXPECT_NEAR(r.contact_time_error, 0.0, x.tc_coeff * std::pow(f, x.tc_order)) << name << " at dt/t_c = " << f;
      errors.push_back(std::abs(r.restitution_error));
    }
    for (size_t k = 0; k + 1 < errors.size(); ++k) {
      const double order = std::log(errors[k] / errors[k + 1]) / std::log(fractions[k] / fractions[k + 1]);
      EXPECT_GT(order, x.e_order - 0.35) << name << " between dt/t_c = " << fractions[k] << " and " << fractions[k + 1];
      EXPECT_LT(order, x.e_order + 0.4) << name << " between dt/t_c = " << fractions[k] << " and " << fractions[k + 1];
    }
  }
}

// Relative energy change after 10 bounces on the plane at e = 1 under gravity (dropped from 2 mm),
// measured at an apex (free flight: no energy stored in a contact).
double elastic_drift(IntegratorKind kind, double fraction) {
  const double g = 9.81, h0 = 2.0e-3;
  Scene s = testing::blank_deck_scene(1.0, 0.0, g);
  s.run.integrator = kind;
  const double tc = derive_material(s).pw(0).contact_time;
  s.run.time_step = FixedTimeStep{fraction * tc};
  testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + h0}});
  Engine eng(s, initial_particles(s));
  eng.prepare();
  auto& p = eng.state();
  const double m = p.mass[0];
  auto energy = [&] { return 0.5 * m * p.v[0].squaredNorm() + m * g * p.x[0].z(); };
  const double e0 = energy();
  const long budget = static_cast<long>(2.0 * 10 * (2.0 * std::sqrt(2.0 * (h0 + kR) / g) + tc) / eng.dt());
  int apexes = 0;
  bool was_up = false;
  for (long k = 0; k < budget && apexes < 10; ++k) {
    eng.step();
    if (eng.instability()) return std::numeric_limits<double>::quiet_NaN();
    const bool up = p.v[0].z() > 0.0;
    if (was_up && !up) ++apexes;
    was_up = up;
  }
  return apexes == 10 ? energy() / e0 - 1.0 : std::numeric_limits<double>::quiet_NaN();
}

// Conservative schemes: the e = 1 contact is a kinked (non-smooth) potential, so no scheme conserves
// energy exactly; the error must be a small discretisation error: |dE/E| <= 2e-4 after 10 bounces at
// t_c/20 (velocity Verlet: 1.2e-4, the bound of restitution_test's per-bounce check) and <= 2e-5 at
// t_c/50 (measured <= 3e-6 for every conservative scheme). Forward Euler gains energy in every
// contact (undamped amplification |1 + i w dt| > 1); it must gain (dE > 0) and the gain must shrink
// with dt between orders 0.8 and 2.5 from t_c/50 to t_c/200 (measured 3.55 -> 0.37, order 1.6).
TYPED_TEST(VerificationIntegratorContact, ElasticBouncesKeepOrGainEnergyAsTheSchemeDictates) {
  constexpr Expectation x = kExpect<TypeParam>;
  const IntegratorKind kind = testing::kind_of<TypeParam>();
  if constexpr (x.conserves_energy) {
    EXPECT_NEAR(elastic_drift(kind, 1.0 / 20), 0.0, 2e-4);
    EXPECT_NEAR(elastic_drift(kind, 1.0 / 50), 0.0, 2e-5);
  } else {
    const double d50 = elastic_drift(kind, 1.0 / 50), d200 = elastic_drift(kind, 1.0 / 200);
    ASSERT_TRUE(std::isfinite(d50) && std::isfinite(d200));
    EXPECT_GT(d200, 0.0);
    const double order = std::log(d50 / d200) / std::log(4.0);
    EXPECT_GT(order, 0.8);
    EXPECT_LT(order, 2.5);
  }
}

// The target at G1's step (t_c/20): the best scheme's pair restitution error <= 0.5 %.
TEST(VerificationIntegratorContactTarget, BestSchemeWithinHalfAPercentAtG1Step) {
  double best = 1.0;
  for (std::size_t i = 0; i < kIntegratorCount; ++i)
    best = std::min(best, std::abs(impact(static_cast<IntegratorKind>(i), Rig::pair, 1.0 / 20).restitution_error));
  EXPECT_LE(best, 0.005);
}

}  // namespace
}  // namespace sievebench::solver
