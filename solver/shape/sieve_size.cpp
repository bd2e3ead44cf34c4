#include "solver/shape/sieve_size.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace sievebench::solver {

namespace {

constexpr int kRandomStarts = 4096;
constexpr int kRefined = 12;
constexpr double kStep0 = 0.2, kStepMin = 1e-10;
constexpr int kMovesPerStep = 64;

double side(const MemberList& m, const Eigen::Matrix3d& r) {
  return std::max(width_along(m, r.col(0)), width_along(m, r.col(1)));
}

double uniform(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// Uniform random rotation (Shoemake 1992, unit quaternion from three uniforms).
Eigen::Matrix3d random_rotation(std::mt19937_64& g) {
  const double u1 = uniform(g), u2 = uniform(g), u3 = uniform(g);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * M_PI * u2, t3 = 2.0 * M_PI * u3;
  return Eigen::Quaterniond(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3))
      .normalized()
      .toRotationMatrix();
}

}  // namespace

double width_along(const MemberList& members, const Vec3& e) {
  double hi = -1e300, lo = 1e300;
  for (const auto& s : members) {
    const double p = s.centre.dot(e);
    hi = std::max(hi, p + s.radius);
    lo = std::min(lo, p - s.radius);
  }
  return hi - lo;
}

SieveSize sieve_size(const MemberList& m) {
  SieveSize out;
  if (m.empty()) return out;
  std::vector<std::pair<double, Eigen::Matrix3d>> starts;
  // Principal axes of the centre cloud, each axis in turn as the passage direction.
  Vec3 mean = Vec3::Zero();
  for (const auto& s : m) mean += s.centre;
  mean /= static_cast<double>(m.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& s : m) cov += (s.centre - mean) * (s.centre - mean).transpose();
  Eigen::Matrix3d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
  const int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0}};
  for (const auto& p : perm) {
    Eigen::Matrix3d r;
    r << axes.col(p[0]), axes.col(p[1]), axes.col(p[2]);
    if (r.determinant() < 0.0) r.col(2) *= -1.0;
    starts.emplace_back(side(m, r), r);
  }
  std::mt19937_64 rng(0x5eedc1u);
  for (int k = 0; k < kRandomStarts; ++k) {
    const Eigen::Matrix3d r = random_rotation(rng);
    starts.emplace_back(side(m, r), r);
  }
  std::stable_sort(starts.begin(), starts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  out.diameter = starts.front().first;
  out.orientation = starts.front().second;
  const int n_refine = std::min<int>(kRefined, static_cast<int>(starts.size()));
  for (int k = 0; k < n_refine; ++k) {
    double best = starts[k].first;
    Eigen::Matrix3d r = starts[k].second;
    int moves = 0;
    for (double step = kStep0; step > kStepMin;) {
      bool improved = false;
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            if (a == 0 && b == 0 && c == 0) continue;
            const Vec3 axis = Vec3(a, b, c).normalized();
            const Eigen::Matrix3d trial = r * Eigen::AngleAxisd(step, axis).toRotationMatrix();
            const double f = side(m, trial);
            if (f < best * (1.0 - 1e-15)) {
              best = f;
              r = trial;
              improved = true;
            }
          }
      // At most kMovesPerStep accepted moves per step size (zig-zagging along a kink of the max).
      if (!improved || ++moves >= kMovesPerStep) {
        step *= 0.5;
        moves = 0;
      }
    }
    if (best < out.diameter) {
      out.diameter = best;
      out.orientation = r;
    }
  }
  return out;
}

}  // namespace sievebench::solver
