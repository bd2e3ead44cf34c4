// ContactLaw: the three orthogonal law axes of one pair kind, and the force of one contact.
//
// A scene uses one alternative per axis for every pair kind (particle-particle of classes i, j;
// particle-wall of class i); only the parameters differ per kind. The engine therefore turns the
// per-kind ContactLaws into typed tables (LawTables) and visits them ONCE per step, so the contact
// loop is instantiated per (normal, tangential, rolling) combination.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "solver/contact/contact_geometry.h"
#include "solver/contact/normal_laws.h"
#include "solver/contact/rolling_laws.h"
#include "solver/contact/tangential_laws.h"
#include "solver/material.h"

namespace sievebench::solver {

struct ContactLaw {
  NormalLaw normal;
  TangentialLaw tangential;
  RollingLaw rolling;
};

// Law of one pair kind from its derived parameters (the pair's law builds its normal and tangential
// force laws). Friction laws: the law's spring when any pair kind of the scene has mu > 0
// (`use_friction`), else NoFriction; rolling: ConstantTorque when any kind has mu_r > 0
// (`use_rolling`), else NoRolling.
inline ContactLaw make_contact_law(const PairParams& p, bool clip_attractive, bool use_friction, bool use_rolling) {
  return std::visit(
      [&](const auto& k) {
        ContactLaw law{normal_law(k, clip_attractive), NoFriction{}, NoRolling{}};
        if (use_friction) law.tangential = tangential_law(k, p.mu);
        if (use_rolling) law.rolling = ConstantTorque{p.mu_r};
        return law;
      },
      p.law);
}

// Force and torques of one contact (on i; the partner gets -force and the rolling torque negated).
struct ContactForce {
  Vec3 force = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();   // about i's centre
  Vec3 torque_j = Vec3::Zero();   // about j's centre (particles only)
  double normal_total = 0.0;      // F_n incl. damping (> 0 repulsive) [N]
};

// Always inlined: it is the body of the engine's contact loops.
template <class N, class T, class R>
[[gnu::always_inline]] inline ContactForce contact_force(const N& normal, const T& tangential, const R& rolling, const ContactGeometry& g,
                           double dt, Vec3& history) {
  const NormalForce fn = normal_force(normal, g);
  const Vec3 ft = tangential_force(tangential, g, dt, std::abs(fn.total), history);
  const Vec3 mr = rolling_torque(rolling, g.normal, g.omega_rel, g.r_eff, fn.elastic);
  ContactForce out;
  out.normal_total = fn.total;
  out.force = fn.total * g.normal + ft;
  const Vec3 nxft = g.normal.cross(ft);
  out.torque_i = -g.lever_i * nxft + mr;
  out.torque_j = -g.lever_j * nxft - mr;
  return out;
}

// Run-time dispatch for tests and single contacts (the engine visits once per step instead).
inline ContactForce contact_force(const ContactLaw& law, const ContactGeometry& g, double dt, Vec3& history) {
  return std::visit([&](const auto& n, const auto& t, const auto& r) { return contact_force(n, t, r, g, dt, history); },
                    law.normal, law.tangential, law.rolling);
}

// Law table of one axis: per pair kind the parameters of ONE alternative, e.g.
// LawTable<RollingLaw> = variant<vector<NoRolling>, vector<ConstantTorque>>. The engine keeps one
// table per axis and visits the three tables once per step: the contact loop then sees concrete law
// types. MixedLawTable adds the alternative vector<V> for scenes whose pair kinds use different laws
// (e.g. Hertz between particles, linear against walls): those dispatch per contact.
template <class V, bool Mixed>
struct LawTableOf;
template <class... Ts>
struct LawTableOf<std::variant<Ts...>, false> {
  using type = std::variant<std::vector<Ts>...>;
};
template <class... Ts>
struct LawTableOf<std::variant<Ts...>, true> {
  using type = std::variant<std::vector<Ts>..., std::vector<std::variant<Ts...>>>;
};
template <class V>
using LawTable = typename LawTableOf<V, false>::type;
template <class V>
using MixedLawTable = typename LawTableOf<V, true>::type;

// Table from per-kind laws of one axis (`pick` selects the axis). Table = LawTable<V>: every kind
// must use the same alternative (throws std::logic_error otherwise); MixedLawTable<V>: mixed kinds
// give the vector<V> alternative.
template <class V, class Table = LawTable<V>, class Pick>
Table make_law_table(const std::vector<ContactLaw>& laws, Pick pick) {
  if (laws.empty()) throw std::logic_error("make_law_table: no pair kinds");
  const bool uniform = std::all_of(laws.begin(), laws.end(),
                                   [&](const ContactLaw& l) { return pick(l).index() == pick(laws.front()).index(); });
  if (!uniform) {
    if constexpr (std::is_same_v<Table, MixedLawTable<V>>) {
      std::vector<V> table;
      for (const auto& law : laws) table.push_back(pick(law));
      return table;
    } else {
      throw std::logic_error("make_law_table: pair kinds mix law alternatives");
    }
  }
  return std::visit(
      [&](const auto& first) -> Table {
        using Alt = std::decay_t<decltype(first)>;
        std::vector<Alt> table;
        table.reserve(laws.size());
        for (const auto& law : laws) table.push_back(std::get<Alt>(pick(law)));
        return table;
      },
      pick(laws.front()));
}

}  // namespace sievebench::solver
