// Multi-sphere clumps in contact: a one-sphere clump reproduces the sphere, a dumbbell rests, rods
// pass apertures end-first but not flat, random rods pass between the sphere values of their width
// and length, and the restitution artefact of sphere-approximating clumps shrinks with resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/verification/clump_rig.h"

namespace sievebench::solver {
namespace {

constexpr double kD = 3.0e-3;

// One-sphere clump vs sphere: an oblique frictional impact with spin on the plate. The body path
// computes the same forces (member at the centre of mass: lever 0 x F = 0 exactly, member torque =
// sphere torque), the same translation update, but omega = Q (Q^T L / I) instead of omega += dt/2 T/I
// and a mass that differs by an ulp: equal to round-off per step. Measured: the relative difference
// of omega is ~1e-16 in flight and is amplified ~30x per frictional impact (stick/slip switching);
// bitwise identity is not possible with a different (quaternion) update. Checked: round-off level
// (1e-15 relative) after 5 steps, and < 1e-10 relative after the first bounce (0.05 s; 0.054 s of
// flight ends it).
TEST(VerificationClump, OneSphereClumpBehavesLikeSphere) {
  auto make = [](bool clump) {
    Scene s = testing::base_scene();
    if (clump) testing::use_shape(s, UserClumpShape{{{0.0, 0.0, 0.0, 1.0}}}, kD);
    s.run.time_step = ContactTimeFraction{0.05};
    testing::use_packing(s, {testing::placed(1, 0, kD, Vec3(0.0, 0.0, 2.0e-3), Eigen::Quaterniond::Identity())});
    return s;
  };
  const Scene ss = make(false), sc = make(true);
  Engine a(ss, initial_particles(ss)), b(sc, initial_particles(sc));
  ASSERT_EQ(a.bodies().size(), 0);
  ASSERT_EQ(b.bodies().size(), 1);
  ASSERT_EQ(a.dt(), b.dt());
  EXPECT_NEAR(b.bodies().inertia[0][0], 0.4 * b.bodies().mass[0] * 0.25 * kD * kD, 1e-15 * b.bodies().inertia[0][0]);
  // Mass: rho pi d^3/6 (sphere) vs rho 4/3 pi r^3 (union integration): equal to an ulp.
  EXPECT_NEAR(a.state().mass[0], b.bodies().mass[0], 4e-16 * a.state().mass[0]);
  const Vec3 v0(0.3, 0.1, -0.5), w0(20.0, -40.0, 5.0);
  a.state().v[0] = v0;
  a.state().omega[0] = w0;
  b.bodies().v[0] = v0;
  b.bodies().set_omega(0, w0);
  a.prepare();
  b.prepare();
  auto rel = [&](const Vec3& p, const Vec3& q) { return (p - q).norm() / p.norm(); };
  int touching = 0;
  for (int k = 0; k < static_cast<int>(0.05 / a.dt()); ++k) {
    a.step();
    b.step();
    touching += a.state().on_deck[0];
    if (k == 5) {
      EXPECT_LT(rel(a.state().omega[0], b.bodies().omega[0]), 1e-15);
      EXPECT_LT(rel(a.state().v[0], b.bodies().v[0]), 1e-15);
    }
  }
  EXPECT_GT(touching, 10);
  EXPECT_LT(rel(a.state().x[0], b.bodies().x[0]), 1e-10);
  EXPECT_LT(rel(a.state().v[0], b.bodies().v[0]), 1e-10);
  EXPECT_LT(rel(a.state().omega[0], b.bodies().omega[0]), 1e-10);
  EXPECT_NEAR(a.kinetic_energy(), b.kinetic_energy(), 1e-10 * a.kinetic_energy());
}

// A dumbbell (two 3 mm spheres, centre distance 1.5 mm) lying on the plane under gravity settles
// and then stays at rest: over the last 0.1 s of 0.3 s the centre of mass moves < 1e-7 m and the
// kinetic energy is < 1e-12 J (m g d ~ 1e-6 J: a millionth of the energy scale of a 1-diameter move).
TEST(VerificationClump, RestingDumbbellStaysAtRest) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 9.81);
  testing::use_shape(s, DumbbellShape{0.5}, kD);
  testing::use_packing(s, {testing::placed(1, 0, kD, Vec3(0.0, 0.0, 0.5 * kD + 1e-5), Eigen::Quaterniond::Identity())});
  Engine e(s, initial_particles(s));
  e.prepare();
  const int n = static_cast<int>(0.1 / e.dt());
  for (int k = 0; k < 2 * n; ++k) e.step();
  const Vec3 x0 = e.bodies().x[0];
  double ke = 0.0;
  for (int k = 0; k < n; ++k) {
    e.step();
    ke = std::max(ke, e.kinetic_energy());
  }
  EXPECT_LT((e.bodies().x[0] - x0).norm(), 1e-7);
  EXPECT_LT(ke, 1e-12);
  EXPECT_NEAR(e.bodies().x[0].z(), 0.5 * kD - e.bodies().mass[0] * 9.81 / 2.0e4, 1e-6);
  EXPECT_FALSE(e.instability());
}

// Rod of diameter 3 mm, length 12 mm (5 spheres) over a 5 mm hole of the G1 plate (1 mm thick),
// centred on hole (5, 5) at (3, 3) mm. Axis vertical: the rod's cross-section (3 mm) clears the hole
// and it falls through untouched (removed, 0 deck contacts). Axis horizontal along x: its 12 mm
// length spans the hole and it comes to rest on the bars, above the deck top.
TEST(VerificationClump, RodPassesEndFirstAndRestsFlat) {
  for (const bool vertical : {true, false}) {
    Scene s = testing::base_scene();
    testing::use_shape(s, RodShape{4.0, 5}, kD);
    s.run.time_step = ContactTimeFraction{0.05};
    const Eigen::Quaterniond q = vertical ? Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()))
                                          : Eigen::Quaterniond::Identity();
    const double z = vertical ? 8.0e-3 : 2.0e-3;
    testing::use_packing(s, {testing::placed(1, 0, kD, Vec3(3.0e-3, 3.0e-3, z), q)});
    Engine e(s, initial_particles(s));
    e.prepare();
    bool passed = false;
    int contacts = -1;
    for (int k = 0; k < static_cast<int>(0.2 / e.dt()) && !passed; ++k) {
      e.step();
      for (const auto& r : e.removed_last_step()) {
        passed = true;
        contacts = r.deck_contacts;
      }
    }
    EXPECT_EQ(passed, vertical);
    if (vertical) {
      EXPECT_EQ(contacts, 0);
    } else {
      ASSERT_EQ(e.bodies().size(), 1);
      EXPECT_GT(e.bodies().x[0].z(), 0.0);
      EXPECT_LT(e.kinetic_energy(), 1e-9);
    }
  }
}

// First-trial passage (Gaudin, docs/screening-models.md §6.1.1): bodies dropped without spin at random
// positions over a 8 mm / 2 mm-bar square plate, e = 0.1, count those that pass with zero deck
// contacts. 25 bodies per run, each in its own 20 mm cell (uniform offset over one 10 mm pitch, so
// uniform relative to the hole lattice; neighbours never meet), 8 seeds = 200 bodies.
double first_trial_pass_fraction(const ShapeSpec& shape, double d, bool random_orientation) {
  int passed = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Scene s = testing::base_scene();
    s.deck.length_m = s.deck.width_m = 0.1;
    s.deck.surface = PunchedPlate{8.0e-3, 2.0e-3, HoleShape::square, 0.0};
    s.material.particle_wall.restitution = 0.1;
    testing::use_shape(s, shape, d);
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<PlacedParticle> ps;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        const double x = -0.05 + 20e-3 * i + 5e-3 + 10e-3 * u(g), y = -0.05 + 20e-3 * j + 5e-3 + 10e-3 * u(g);
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        if (random_orientation) {
          const double u1 = u(g), a = std::sqrt(1 - u1), b = std::sqrt(u1), t2 = 2 * M_PI * u(g), t3 = 2 * M_PI * u(g);
          q = Eigen::Quaterniond(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
        }
        ps.push_back(testing::placed(5 * i + j + 1, 0, d, Vec3(x, y, 12.0e-3), q));
      }
    testing::use_packing(s, ps);
    Engine e(s, initial_particles(s));
    e.prepare();
    for (int k = 0; k < static_cast<int>(0.08 / e.dt()); ++k) {
      e.step();
      for (const auto& r : e.removed_last_step()) passed += r.deck_contacts == 0;
    }
    total += 25;
  }
  return static_cast<double>(passed) / total;
}

// Rods 2 mm x 6 mm (3 spheres): the sphere values are ((a - d)/(a + w))^2 = 0.36 (d = 2 mm) and 0.04
// (d = 6 mm). A randomly oriented rod must pass less often than a sphere of its width and more often
// than a sphere of its length; both strictly, with a 3-sigma binomial margin (sigma <= 0.034 for
// 200 trials): rod fraction in [0.04 + 0.05, 0.36 - 0.1]. The rig itself is checked on 2 mm spheres
// (within 3 sigma of 0.36).
TEST(VerificationClump, RandomRodsPassBetweenWidthAndLengthSpheres) {
  const double sphere = first_trial_pass_fraction(SphereShape{}, 2.0e-3, false);
  EXPECT_NEAR(sphere, 0.36, 3.0 * std::sqrt(0.36 * 0.64 / 200.0));
  const double rod = first_trial_pass_fraction(RodShape{3.0, 3}, 2.0e-3, true);
  EXPECT_GT(rod, 0.04 + 0.05);
  EXPECT_LT(rod, 0.36 - 0.1);
  RecordProperty("rod_first_trial_pass_fraction", std::to_string(rod));
}

// Sphere approximated by a clump: a central sphere of radius R - r plus n members of radius r on a
// Fibonacci shell of radius R - r (outer envelope radius R = 3 mm). Normal impact on the plane at
// 0.5 m/s, gravity off, e = 0.5, mu = 0.5, k_n = 1e6 N/m (peak overlap v sqrt(m/k) = 8 um, 3 % of the
// finest member radius, so members stay in the small-overlap regime), 16 random orientations; e_clump = -v_z,after / v_z,before of the
// centre of mass. Known multi-sphere artefact: off-centre member contacts turn part of the impact
// into rotation and the bumpy envelope gives multiple contacts, so e deviates from the sphere's; the
// mean absolute deviation must shrink as the resolution grows (n = 12 -> 48 -> 192, r = R/3, R/6,
// R/12). Values are recorded as test properties.
UserClumpShape fibonacci_sphere(int n, double r) {
  UserClumpShape s;
  s.members.push_back({0.0, 0.0, 0.0, 1.0 - r});
  const double shell = 1.0 - r, golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n, rho = std::sqrt(1.0 - z * z);
    s.members.push_back({shell * rho * std::cos(golden * k), shell * rho * std::sin(golden * k), shell * z, r});
  }
  return s;
}

double restitution(const ShapeSpec& shape, const Eigen::Quaterniond& q) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 0.0);
  testing::use_shape(s, shape, 6.0e-3);
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m = 1.0e6;
  s.run.time_step = ContactTimeFraction{0.05};
  s.run.output_interval_s = 1.0;
  // Lowest point 0.05 mm above the plane.
  testing::use_packing(s, {testing::placed(1, 0, 6.0e-3, Vec3(0, 0, 0.01), q)});
  Engine e(s, initial_particles(s));
  double low = 1e300;
  for (int i = 0; i < e.state().size(); ++i) low = std::min(low, e.state().x[i].z() - e.state().radius[i]);
  if (e.bodies().size() > 0) e.bodies().x[0].z() -= low - 0.05e-3;
  else e.state().x[0].z() -= low - 0.05e-3;
  Vec3& v = e.bodies().size() > 0 ? e.bodies().v[0] : e.state().v[0];
  v = Vec3(0, 0, -0.5);
  e.prepare();
  // 0.6 ms: approach (0.1 ms) plus ~9 contact times of the body (t_c = 53 us); gravity is off, so
  // after the last contact v_z is final (a bumpy envelope may make and break contacts meanwhile).
  const int steps = static_cast<int>(0.6e-3 / e.dt());
  for (int k = 0; k < steps; ++k) e.step();
  for (int i = 0; i < e.state().size(); ++i) EXPECT_GT(e.state().x[i].z(), e.state().radius[i]);
  return (e.bodies().size() > 0 ? e.bodies().v[0] : e.state().v[0]).z() / 0.5;
}

TEST(VerificationClump, RestitutionArtefactShrinksWithResolution) {
  const double e_sphere = restitution(SphereShape{}, Eigen::Quaterniond::Identity());
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Quaterniond> orientations;
  for (int k = 0; k < 16; ++k) {
    const double u1 = u(g), a = std::sqrt(1 - u1), b = std::sqrt(u1), t2 = 2 * M_PI * u(g), t3 = 2 * M_PI * u(g);
    orientations.emplace_back(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  }
  std::vector<double> deviation;
  for (const auto& [n, r] : std::vector<std::pair<int, double>>{{12, 1.0 / 3.0}, {48, 1.0 / 6.0}, {192, 1.0 / 12.0}}) {
    const UserClumpShape shape = fibonacci_sphere(n, r);
    double dev = 0.0;
    for (const auto& q : orientations) dev += std::abs(restitution(shape, q) - e_sphere) / orientations.size();
    deviation.push_back(dev);
    RecordProperty("mean_abs_e_deviation_n" + std::to_string(n), std::to_string(dev));
  }
  EXPECT_GT(e_sphere, 0.45);
  EXPECT_LT(e_sphere, 0.51);
  EXPECT_GT(deviation[0], 0.0);
  EXPECT_LT(deviation[1], deviation[0]);
  EXPECT_LT(deviation[2], deviation[1]);
}

}  // namespace
}  // namespace sievebench::solver
