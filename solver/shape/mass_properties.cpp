#include "solver/shape/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

namespace sievebench::solver {

namespace {

// Zeroth, first and second moments of a solid: V, S_a = int x_a, S_ab = int x_a x_b.
struct Moments {
  double v = 0.0;
  Vec3 s = Vec3::Zero();
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
};

Moments analytic_sum(const MemberList& m) {
  Moments out;
  for (const auto& s : m) {
    const double r = s.radius;
    const double v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    out.v += v;
    out.s += v * s.centre;
    out.ss += v * (s.centre * s.centre.transpose() + (r * r / 5.0) * Eigen::Matrix3d::Identity());
  }
  return out;
}

bool overlap(const MemberSphere& a, const MemberSphere& b) {
  const double rs = a.radius + b.radius;
  return (a.centre - b.centre).squaredNorm() < rs * rs;
}

// Multiply covered moments on an n x n midpoint grid of z-lines over [lo, hi] (x, y).
Moments excess(const MemberList& m, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int n) {
  const double hx = (hi.x() - lo.x()) / n, hy = (hi.y() - lo.y()) / n;
  const double da = hx * hy;
  double e0 = 0, ex = 0, ey = 0, ez = 0, exx = 0, eyy = 0, ezz = 0, exy = 0, exz = 0, eyz = 0;
  std::vector<int> row;
  std::vector<std::pair<double, double>> chords;
  for (int ix = 0; ix < n; ++ix) {
    const double x = lo.x() + (ix + 0.5) * hx;
    row.clear();
    for (int k = 0; k < static_cast<int>(m.size()); ++k)
      if (std::abs(x - m[k].centre.x()) < m[k].radius) row.push_back(k);
    if (row.size() < 2) continue;
    for (int iy = 0; iy < n; ++iy) {
      const double y = lo.y() + (iy + 0.5) * hy;
      chords.clear();
      double sum_l = 0, sum_m1 = 0, sum_m2 = 0;
      for (const int k : row) {
        const double dx = x - m[k].centre.x(), dy = y - m[k].centre.y();
        const double s2 = m[k].radius * m[k].radius - dx * dx - dy * dy;
        if (!(s2 > 0.0)) continue;
        const double s = std::sqrt(s2), cz = m[k].centre.z();
        chords.emplace_back(cz - s, cz + s);
        sum_l += 2.0 * s;
        sum_m1 += 2.0 * s * cz;
        sum_m2 += 2.0 * s * (cz * cz + s2 / 3.0);
      }
      if (chords.size() < 2) continue;
      std::sort(chords.begin(), chords.end());
      double ul = 0, um1 = 0, um2 = 0;
      double a = chords[0].first, b = chords[0].second;
      auto close = [&] {
        const double l = b - a;
        ul += l;
        um1 += 0.5 * l * (a + b);
        um2 += l * (a * a + a * b + b * b) / 3.0;
      };
      for (size_t c = 1; c < chords.size(); ++c) {
        if (chords[c].first <= b) {
          b = std::max(b, chords[c].second);
        } else {
          close();
          a = chords[c].first;
          b = chords[c].second;
        }
      }
      close();
      const double l = sum_l - ul, m1 = sum_m1 - um1, m2 = sum_m2 - um2;
      if (l == 0.0 && m1 == 0.0 && m2 == 0.0) continue;
      e0 += l;
      ex += x * l;
      ey += y * l;
      ez += m1;
      exx += x * x * l;
      eyy += y * y * l;
      ezz += m2;
      exy += x * y * l;
      exz += x * m1;
      eyz += y * m1;
    }
  }
  Moments out;
  out.v = e0 * da;
  out.s = Vec3(ex, ey, ez) * da;
  out.ss << exx, exy, exz, exy, eyy, eyz, exz, eyz, ezz;
  out.ss *= da;
  return out;
}

struct Inertia {
  double v = 0.0;
  Vec3 c = Vec3::Zero();
  Eigen::Matrix3d i = Eigen::Matrix3d::Zero();
};

Inertia inertia_of(const Moments& m) {
  Inertia out;
  out.v = m.v;
  out.c = m.s / m.v;
  const Eigen::Matrix3d cov = m.ss - m.v * out.c * out.c.transpose();
  out.i = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  return out;
}

}  // namespace

MassProperties union_mass_properties(const MemberList& input, double tolerance) {
  MassProperties out;
  if (input.empty()) return out;
  // Work about the mean centre (limits cancellation in the excess moments), shift back at the end.
  Vec3 origin = Vec3::Zero();
  for (const auto& s : input) origin += s.centre;
  origin /= static_cast<double>(input.size());
  MemberList m = input;
  for (auto& s : m) s.centre -= origin;

  const Moments total = analytic_sum(m);
  std::vector<char> involved(m.size(), 0);
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (size_t a = 0; a < m.size(); ++a)
    for (size_t b = a + 1; b < m.size(); ++b) {
      if (!overlap(m[a], m[b])) continue;
      involved[a] = involved[b] = 1;
      for (int d = 0; d < 2; ++d) {
        lo[d] = std::min(lo[d], std::max(m[a].centre[d] - m[a].radius, m[b].centre[d] - m[b].radius));
        hi[d] = std::max(hi[d], std::min(m[a].centre[d] + m[a].radius, m[b].centre[d] + m[b].radius));
      }
    }
  MemberList sub;
  for (size_t a = 0; a < m.size(); ++a)
    if (involved[a]) sub.push_back(m[a]);

  Inertia best = inertia_of(total);
  if (!sub.empty()) {
    Inertia previous;
    double last_estimate = 1.0;
    const double richardson = std::pow(2.0, 1.5) - 1.0;
    for (int n = kMassGridStart; n <= kMassGridMax; n *= 2) {
      Moments u = total;
      const Moments e = excess(sub, lo, hi, n);
      u.v -= e.v;
      u.s -= e.s;
      u.ss -= e.ss;
      const Inertia cur = inertia_of(u);
      out.grid = n;
      if (n > kMassGridStart) {
        const double dv = std::abs(cur.v - previous.v) / cur.v;
        const double di = (cur.i - previous.i).cwiseAbs().maxCoeff() / cur.i.trace();
        const double dc = (cur.c - previous.c).norm() / std::cbrt(cur.v);
        const double estimate = std::max({dv, di, dc}) / richardson;
        // The midpoint rule's error on a lattice is irregular (it can drop by chance on one grid):
        // the stated error is the larger of the last two estimates.
        out.relative_error = std::max(estimate, last_estimate);
        last_estimate = estimate;
        best = cur;
        if (out.relative_error < tolerance) break;
      }
      previous = cur;
      best = cur;
    }
  }
  out.volume = best.v;
  out.centroid = best.c + origin;
  out.inertia = best.i;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(best.i);
  out.principal_moments = eig.eigenvalues();
  out.principal_axes = eig.eigenvectors();
  if (out.principal_axes.determinant() < 0.0) out.principal_axes.col(2) *= -1.0;
  return out;
}

}  // namespace sievebench::solver
