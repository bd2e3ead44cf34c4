// validate(): physical checks of a Scene, every problem with the JSON Pointer of its field.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

#include "solver/contact/hertz_law.h"
#include "solver/contact/linear_law.h"
#include "solver/deck/deck_geometry.h"
#include "solver/deck/deck_motion.h"
#include "solver/engine.h"
#include "solver/integrate/integrator.h"
#include "solver/material.h"
#include "solver/sanity.h"
#include "solver/shape/shape_library.h"
#include "solver/shape/shape_properties.h"
#include "solver/saved_state.h"
#include "solver/simulation.h"
#include "solver/size_distribution.h"
#include "solver/time_step.h"
#include "solver/message_number.h"

namespace sievebench::solver {

namespace {

// Hard bounds of physical sanity (clearly impossible beyond them; README "Scenes: limits").
// A deck path whose semi-axis reaches half the deck length is a unit error (screens move mm on m).
constexpr double kMaxAmplitudeOverLength = 0.5;
// Throw number: vibrating screens run at 1 to 6, high-frequency screens below 10.
constexpr double kMaxThrowNumber = 100.0;
// The time step must resolve the deck's vibration period with at least this many steps (the deck
// position and velocity enter every deck contact; with 20 steps per period the phase advances
// 2 pi / 20 = 0.31 rad per step).
constexpr double kMinStepsPerPeriod = 20.0;
// Residual samples of one run (rows per class in residual_samples); the default run has 300.
constexpr double kMaxOutputSamples = 1.0e6;
// Particle-steps of one run are counted in an int64.
constexpr double kMaxParticleSteps = 9.2e18;

std::string join_messages(const std::vector<Problem>& problems) {
  std::ostringstream os;
  os << "invalid scene:";
  for (const auto& p : problems) os << "\n  " << p.pointer << ": " << p.message;
  return os.str();
}

class Checker {
 public:
  explicit Checker(std::vector<Problem>& out) : out_(out) {}
  void add(std::string path, std::string message) { out_.push_back({std::move(path), std::move(message)}); }
  bool positive(const std::string& path, double v, const char* what = "must be > 0") {
    if (std::isfinite(v) && v > 0.0) return true;
    add(path, std::string(what) + ", got " + message_number(v));
    return false;
  }
  bool non_negative(const std::string& path, double v) {
    if (std::isfinite(v) && v >= 0.0) return true;
    add(path, "must be >= 0, got " + message_number(v));
    return false;
  }
  bool finite(const std::string& path, double v) {
    if (std::isfinite(v)) return true;
    add(path, "must be finite");
    return false;
  }

 private:
  std::vector<Problem>& out_;
};

std::string deg(double rad) { return message_number(rad * 180.0 / std::numbers::pi) + " deg"; }

// Parameters of each normal law (one overload per NormalLawParams alternative).
bool check_law(Checker& c, const std::string& prefix, const LinearSpringParams& p) {
  bool ok = c.positive(prefix + "/tangential_stiffness_ratio", p.tangential_stiffness_ratio);
  if (p.normal_stiffness_n_per_m.has_value() == p.collision_time_s.has_value()) {
    c.add(prefix + "/normal_stiffness_n_per_m", "give exactly one of normal_stiffness_n_per_m or collision_time_s");
    ok = false;
  } else if (p.normal_stiffness_n_per_m) {
    ok &= c.positive(prefix + "/normal_stiffness_n_per_m", *p.normal_stiffness_n_per_m);
  } else {
    ok &= c.positive(prefix + "/collision_time_s", *p.collision_time_s);
  }
  return ok;
}

bool check_law(Checker& c, const std::string& prefix, const HertzMindlinParams& p) {
  bool ok = c.positive(prefix + "/youngs_modulus_pa", p.youngs_modulus_pa);
  if (!(std::isfinite(p.poisson_ratio) && p.poisson_ratio > -1.0 && p.poisson_ratio <= 0.5)) {
    c.add(prefix + "/poisson_ratio", "must be in (-1, 0.5], got " + message_number(p.poisson_ratio));
    ok = false;
  }
  return ok;
}

// The field that sets a law's stiffness (where a contact time that cannot be resolved is reported).
std::string stiffness_field(const LinearSpringParams& p) {
  return p.normal_stiffness_n_per_m ? "/normal_stiffness_n_per_m" : "/collision_time_s";
}
std::string stiffness_field(const HertzMindlinParams&) { return "/youngs_modulus_pa"; }

bool check_contact(Checker& c, const std::string& prefix, const ContactParams& p) {
  bool ok = true;
  if (!(std::isfinite(p.restitution) && p.restitution > 0.0 && p.restitution <= 1.0)) {
    c.add(prefix + "/restitution", "must be in (0, 1], got " + message_number(p.restitution));
    ok = false;
  }
  c.non_negative(prefix + "/friction", p.friction);
  c.non_negative(prefix + "/rolling_friction", p.rolling_friction);
  ok &= std::visit([&](const auto& law) { return check_law(c, prefix, law); }, p.law);
  return ok;
}

bool check_classes(Checker& c, const Scene& s) {
  const auto& pc = s.particles;
  bool ok = true;
  if (pc.classes.empty()) {
    c.add("/particles/classes", "at least one size class is required");
    return false;
  }
  ok &= c.positive("/particles/density_kg_m3", pc.density_kg_m3);
  std::set<std::string> names;
  bool any_fraction = false;
  bool all_fraction = true;
  double fraction_sum = 0.0;
  for (size_t k = 0; k < pc.classes.size(); ++k) {
    const auto& sc = pc.classes[k];
    const std::string p = "/particles/classes/" + std::to_string(k);
    if (sc.name.empty()) c.add(p + "/name", "must not be empty");
    else if (!names.insert(sc.name).second) c.add(p + "/name", "duplicate class name '" + sc.name + "'");
    ok &= c.positive(p + "/diameter_m", sc.diameter_m);
    if (sc.distribution) {
      const auto problems = distribution_problems(*sc.distribution);
      for (const auto& [field, message] : problems) c.add(p + "/diameter" + field, message);
      if (!problems.empty()) {
        ok = false;
      } else if (!(sc.diameter_m >= sc.distribution->min_m && sc.diameter_m <= sc.distribution->max_m)) {
        c.add(p + "/diameter", "reference diameter " + message_number(sc.diameter_m) + " m lies outside [min_m, max_m]");
        ok = false;
      }
    }
    for (const auto& [field, message] : shape_problems(sc.shape)) {
      c.add(p + "/shape" + field, message);
      ok = false;
    }
    if (sc.count.has_value() == sc.mass_fraction.has_value()) {
      c.add(p + "/count", "give exactly one of count or mass_fraction");
      ok = false;
      all_fraction = false;
      continue;
    }
    if (sc.count) {
      all_fraction = false;
      if (*sc.count <= 0) {
        c.add(p + "/count", "must be > 0, got " + std::to_string(*sc.count));
        ok = false;
      }
    } else {
      any_fraction = true;
      const double f = *sc.mass_fraction;
      if (!(std::isfinite(f) && f > 0.0 && f <= 1.0)) {
        c.add(p + "/mass_fraction", "must be in (0, 1], got " + message_number(f));
        ok = false;
      } else {
        fraction_sum += f;
      }
    }
  }
  if (any_fraction) {
    if (!pc.total_mass_kg) {
      c.add("/particles/total_mass_kg", "required when a class uses mass_fraction");
      ok = false;
    } else if (!c.positive("/particles/total_mass_kg", *pc.total_mass_kg)) {
      ok = false;
    }
    if (all_fraction && std::abs(fraction_sum - 1.0) > 1e-6)
      c.add("/particles/classes", "mass fractions must sum to 1, got " + message_number(fraction_sum));
    if (!all_fraction && fraction_sum > 1.0 + 1e-9)
      c.add("/particles/classes", "mass fractions sum to " + message_number(fraction_sum) + " > 1");
  }
  if (ok && any_fraction && std::holds_alternative<RandomPacking>(pc.packing)) {
    for (size_t k = 0; k < pc.classes.size(); ++k) {
      const auto& sc = pc.classes[k];
      if (!sc.mass_fraction) continue;
      const double m = mean_particle_mass(sc, pc.density_kg_m3);
      if (std::llround(*sc.mass_fraction * *pc.total_mass_kg / m) < 1)
        c.add("/particles/classes/" + std::to_string(k) + "/mass_fraction",
              "gives zero particles of mass " + message_number(m) + " kg");
    }
  }
  return ok;
}

bool check_deck(Checker& c, const Deck& d) {
  bool ok = true;
  ok &= c.positive("/deck/length_m", d.length_m);
  ok &= c.positive("/deck/width_m", d.width_m);
  ok &= c.positive("/deck/side_wall_height_m", d.side_wall_height_m);
  if (!(std::isfinite(d.inclination_rad) && std::abs(d.inclination_rad) < 0.5 * std::numbers::pi)) {
    c.add("/deck/inclination_deg", "must be in (-90, 90) deg, got " + deg(d.inclination_rad));
    ok = false;
  }
  bool surface_ok = true;
  std::string along_x = "/deck/surface/aperture_m", bar = "bar_width_m";
  double pitch_x = 0.0, pitch_y = 0.0;
  if (const auto* p = std::get_if<PunchedPlate>(&d.surface)) {
    ok &= c.positive("/deck/thickness_m", d.thickness_m);
    surface_ok &= c.positive("/deck/surface/aperture_m", p->aperture_m);
    surface_ok &= c.positive("/deck/surface/bar_width_m", p->bar_width_m);
    if (p->hole == HoleShape::slotted && !(p->slot_length_m >= p->aperture_m && std::isfinite(p->slot_length_m))) {
      c.add("/deck/surface/slot_length_m", "must be >= aperture_m (" + message_number(p->aperture_m) + "), got " + message_number(p->slot_length_m));
      surface_ok = false;
    }
    if (p->hole == HoleShape::slotted) along_x = "/deck/surface/slot_length_m";
    pitch_x = (p->hole == HoleShape::slotted ? p->slot_length_m : p->aperture_m) + p->bar_width_m;
    pitch_y = p->aperture_m + p->bar_width_m;
  } else {
    const auto& w = std::get<WovenWire>(d.surface);
    surface_ok &= c.positive("/deck/surface/aperture_m", w.aperture_m);
    surface_ok &= c.positive("/deck/surface/wire_diameter_m", w.wire_diameter_m);
    bar = "wire_diameter_m";
    pitch_x = pitch_y = w.aperture_m + w.wire_diameter_m;
  }
  ok &= surface_ok;
  if (!ok) return false;
  // At least one whole hole cell in each direction: a pitch (aperture + bar) beyond the deck leaves
  // a solid plate that nothing passes. At most kMaxHoleCells cells (contact feature numbering).
  const CellCounts n = cell_counts(d);
  if (n.nx < 1.0) {
    c.add(along_x, "hole pitch " + message_number(pitch_x) + " m (" + along_x.substr(along_x.rfind('/') + 1) + " + " + bar +
                       ") exceeds the deck length " + message_number(d.length_m) + " m: the deck would have no hole (a solid plate)");
    ok = false;
  }
  if (n.ny < 1.0) {
    c.add("/deck/surface/aperture_m", "hole pitch " + message_number(pitch_y) + " m (aperture_m + " + bar + ") exceeds the deck width " +
                                          message_number(d.width_m) + " m: the deck would have no hole (a solid plate)");
    ok = false;
  }
  const double cells = std::holds_alternative<PunchedPlate>(d.surface) ? n.nx * n.ny : std::max(n.nx, n.ny);
  if (ok && cells > kMaxHoleCells) {
    c.add("/deck/surface/aperture_m", "gives " + message_number(cells) + " hole cells, more than the " + message_number(kMaxHoleCells) +
                                          " the contact detection can number (check the unit: metres)");
    ok = false;
  }
  return ok;
}

// Largest semi-axis of the deck's path [m] and the pointer of its key.
std::pair<double, std::string> motion_amplitude(const DeckMotion& motion) {
  return std::visit(
      [](const auto& m) -> std::pair<double, std::string> {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, LinearMotion>) {
          return {m.amplitude_m, "/motion/amplitude_m"};
        } else if constexpr (std::is_same_v<M, CircularMotion>) {
          return {m.radius_m, "/motion/radius_m"};
        } else {
          static_assert(std::is_same_v<M, EllipticalMotion>, "a motion kind without its amplitude");
          if (m.minor_amplitude_m > m.major_amplitude_m) return {m.minor_amplitude_m, "/motion/minor_amplitude_m"};
          return {m.major_amplitude_m, "/motion/major_amplitude_m"};
        }
      },
      motion);
}

bool check_motion(Checker& c, const Scene& s, bool deck_ok) {
  const DeckMotion& motion = s.motion;
  bool ok = c.positive("/motion/frequency_hz", frequency_hz(motion));
  if (const auto* m = std::get_if<LinearMotion>(&motion)) {
    ok &= c.non_negative("/motion/amplitude_m", m->amplitude_m);
    ok &= c.finite("/motion/stroke_angle_deg", m->stroke_angle_rad);
  } else if (const auto* cm = std::get_if<CircularMotion>(&motion)) {
    ok &= c.non_negative("/motion/radius_m", cm->radius_m);
  } else {
    const auto& e = std::get<EllipticalMotion>(motion);
    ok &= c.non_negative("/motion/major_amplitude_m", e.major_amplitude_m);
    ok &= c.non_negative("/motion/minor_amplitude_m", e.minor_amplitude_m);
    ok &= c.finite("/motion/angle_deg", e.angle_rad);
  }
  if (!ok) return false;
  const auto [amplitude_m, amplitude_path] = motion_amplitude(motion);
  if (deck_ok && amplitude_m >= kMaxAmplitudeOverLength * s.deck.length_m) {
    c.add(amplitude_path, "amplitude " + message_number(amplitude_m) + " m is at least half the deck length " + message_number(s.deck.length_m) +
                              " m (lengths are in metres: 2 mm is 0.002)");
    ok = false;
  }
  if (!(std::isfinite(peak_deck_speed(motion)) && std::isfinite(peak_deck_acceleration(motion)))) {
    c.add("/motion/frequency_hz", "peak deck speed " + message_number(peak_deck_speed(motion)) + " m/s and acceleration " +
                                      message_number(peak_deck_acceleration(motion)) + " m/s^2 must be finite");
    return false;
  }
  // Throw number Gamma = (peak normal deck acceleration) / (g cos alpha), the peak normal acceleration
  // being omega^2 times the normal amplitude. Screens run at Gamma ~ 1-6; beyond kMaxThrowNumber it
  // is a unit error (2 for 2 mm gives Gamma ~ 3560 at 25 Hz).
  const double g_normal = s.gravity_m_s2 * std::cos(s.deck.inclination_rad);
  if (g_normal > 0.0 && std::isfinite(g_normal)) {
    const double w = 2.0 * std::numbers::pi * frequency_hz(motion);
    const double gamma = w * w * normal_amplitude_m(motion) / g_normal;
    if (gamma > kMaxThrowNumber) {
      c.add("/motion", "throw number " + message_number(gamma) + " (peak normal deck acceleration / g cos(inclination)) is beyond any " +
                           "screening machine (vibrating screens run at 1 to 6; at most " + message_number(kMaxThrowNumber) +
                           " is accepted): check the units of frequency_hz and " + amplitude_path.substr(8));
      ok = false;
    }
  }
  return ok;
}

void check_packing(Checker& c, const Scene& s) {
  const auto& classes = s.particles.classes;
  const auto& d = s.deck;
  if (const auto* rp = std::get_if<RandomPacking>(&s.particles.packing)) {
    // Largest extent: sphere diameter, clumps twice their bounding radius (any orientation fits).
    double d_max = 0.0;
    for (const auto& sc : classes)
      d_max = std::max(d_max, std::holds_alternative<SphereShape>(sc.shape)
                                  ? max_diameter(sc)
                                  : 2.0 * shape_properties(sc.shape, max_diameter(sc), s.particles.density_kg_m3).bounding_radius_m);
    c.non_negative("/particles/packing/min_gap_m", rp->min_gap_m);
    if (rp->max_attempts_per_particle <= 0)
      c.add("/particles/packing/max_attempts_per_particle", "must be > 0");
    if (!c.non_negative("/particles/packing/z_min_m", rp->z_min_m)) return;
    const double z_max = rp->z_max_m.value_or(d.side_wall_height_m);
    if (!(std::isfinite(z_max) && z_max - rp->z_min_m >= d_max))
      c.add(rp->z_max_m ? "/particles/packing/z_max_m" : "/deck/side_wall_height_m",
            "fill box height " + message_number(z_max - rp->z_min_m) + " m is below the largest diameter " + message_number(d_max) + " m");
    const double gap = std::max(0.0, rp->min_gap_m);
    if (d.length_m < d_max + 2.0 * gap) c.add("/deck/length_m", "smaller than the largest particle");
    if (d.width_m < d_max + 2.0 * gap) c.add("/deck/width_m", "smaller than the largest particle");
    return;
  }
  if (const auto* sp = std::get_if<StatePacking>(&s.particles.packing)) {
    // A saved bed: positions are wherever the saved run left them; the classes must be the scene's
    // (names, sizes, clump member counts), so that the engine layout is the saved one.
    const SavedState& st = sp->state;
    const std::string path = "/particles/packing/path";
    if (st.class_names.size() != classes.size()) {
      c.add(path, "the state has " + std::to_string(st.class_names.size()) + " classes, the scene " +
                      std::to_string(classes.size()));
      return;
    }
    for (size_t k = 0; k < classes.size(); ++k)
      if (st.class_names[k] != classes[k].name)
        c.add(path, "class " + std::to_string(k + 1) + " of the state is not the scene's class '" + classes[k].name + "'");
    if (st.spheres.empty()) c.add(path, "the state has no particles");
    for (const SavedSphere& p : st.spheres) {
      const SizeClass& cls = classes[static_cast<size_t>(p.size_class)];
      if (p.body >= 0) continue;
      if (!std::holds_alternative<SphereShape>(cls.shape)) {
        c.add(path, "particle id " + std::to_string(p.id) + " is a sphere but class '" + cls.name + "' is a clump");
        return;
      }
      const double dp = 2.0 * p.radius_m;
      if (cls.distribution ? !(dp >= cls.distribution->min_m && dp <= cls.distribution->max_m) : dp != cls.diameter_m) {
        c.add(path, "particle id " + std::to_string(p.id) + ": diameter " + message_number(dp) + " m does not fit class '" + cls.name + "'");
        return;
      }
    }
    std::vector<int> members(st.bodies.size(), 0);
    for (const SavedSphere& p : st.spheres)
      if (p.body >= 0) ++members[static_cast<size_t>(p.body)];
    for (size_t k = 0; k < st.bodies.size(); ++k) {
      const SavedBody& b = st.bodies[k];
      const SizeClass& cls = classes[static_cast<size_t>(b.size_class)];
      const bool fits = !std::holds_alternative<SphereShape>(cls.shape) &&
                        static_cast<int>(shape_properties(cls.shape, cls.diameter_m, s.particles.density_kg_m3).offset_m.size()) ==
                            members[k] &&
                        (cls.distribution ? b.diameter_m >= cls.distribution->min_m && b.diameter_m <= cls.distribution->max_m
                                          : b.diameter_m == cls.diameter_m);
      if (!fits) {
        c.add(path, "clump id " + std::to_string(b.id) + " does not fit class '" + cls.name + "' (shape, size or members)");
        return;
      }
    }
    return;
  }
  const auto& ip = std::get<ImportedPacking>(s.particles.packing);
  if (ip.particles.empty()) {
    c.add("/particles/packing/particles", "imported packing has no particles");
    return;
  }
  std::vector<int> per_class(classes.size(), 0);
  std::set<int> ids;
  int reported = 0;
  for (size_t k = 0; k < ip.particles.size() && reported < 20; ++k) {
    const auto& p = ip.particles[k];
    const std::string path = "/particles/packing/particles/" + std::to_string(k);
    auto bad = [&](const std::string& field, const std::string& msg) {
      c.add(path + "/" + field, "particle id " + std::to_string(p.id) + ": " + msg);
      ++reported;
    };
    if (!ids.insert(p.id).second) bad("id", "duplicate id");
    if (p.size_class < 0 || p.size_class >= static_cast<int>(classes.size())) {
      bad("size_class", "class index " + std::to_string(p.size_class) + " out of range (type = index + 1)");
      continue;
    }
    ++per_class[p.size_class];
    const SizeClass& cls = classes[p.size_class];
    // Monodisperse: the class diameter (the file's value must agree); polydisperse: the particle's own.
    const double dc = cls.distribution ? p.diameter_m : cls.diameter_m;
    if (cls.distribution) {
      if (!(p.diameter_m >= cls.distribution->min_m && p.diameter_m <= cls.distribution->max_m)) {
        bad("diameter_m", message_number(p.diameter_m) + " m lies outside the class distribution's [min_m, max_m]");
        continue;
      }
    } else if (!(std::abs(p.diameter_m - dc) <= 1e-6 * dc)) {
      bad("diameter_m", message_number(p.diameter_m) + " m differs from the class diameter " + message_number(dc) + " m");
    }
    if (std::holds_alternative<SphereShape>(cls.shape)) {
      const double r = 0.5 * dc;
      if (!(std::abs(p.x_m) <= 0.5 * d.length_m - r)) bad("x_m", "sphere does not fit between the side walls");
      if (!(std::abs(p.y_m) <= 0.5 * d.width_m - r)) bad("y_m", "sphere does not fit between the side walls");
      if (!(p.z_m >= r && std::isfinite(p.z_m))) bad("z_m", "sphere must lie above the deck top (z_m >= radius)");
      continue;
    }
    // Clump: every member sphere of the oriented body inside the box, above the deck top.
    const double qn = std::sqrt(p.qw * p.qw + p.qx * p.qx + p.qy * p.qy + p.qz * p.qz);
    if (!(std::isfinite(qn) && qn > 0.0)) {
      bad("qw", "orientation quaternion must be finite and non-zero");
      continue;
    }
    const ShapeProperties sp = shape_properties(classes[p.size_class].shape, dc, s.particles.density_kg_m3);
    const Eigen::Matrix3d rot = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).normalized().toRotationMatrix();
    bool inside = true, above = true;
    for (size_t m = 0; m < sp.offset_m.size(); ++m) {
      const Vec3 x = Vec3(p.x_m, p.y_m, p.z_m) + rot * sp.offset_m[m];
      const double r = sp.radius_m[m];
      inside = inside && std::abs(x.x()) <= 0.5 * d.length_m - r && std::abs(x.y()) <= 0.5 * d.width_m - r;
      above = above && x.z() >= r;
    }
    if (!inside) bad("x_m", "clump does not fit between the side walls");
    if (!(above && std::isfinite(p.z_m))) bad("z_m", "clump must lie above the deck top (every member z >= radius)");
  }
  if (reported > 0) return;
  for (size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].count && *classes[k].count != per_class[k])
      c.add("/particles/classes/" + std::to_string(k) + "/count",
            "is " + std::to_string(*classes[k].count) + " but the imported packing has " +
                std::to_string(per_class[k]) + " particles of this class");
  }
}

// Particles of the run: class counts, counts from mass fractions, or the imported packing.
double expected_particle_count(const Scene& s, const MaterialTable& table) {
  struct Count {
    const Scene& s;
    const MaterialTable& table;
    double operator()(const RandomPacking&) const {
      double n = 0.0;
      for (size_t k = 0; k < s.particles.classes.size(); ++k) {
        const SizeClass& sc = s.particles.classes[k];
        if (sc.count) n += *sc.count;
        else if (sc.mass_fraction && s.particles.total_mass_kg)
          n += std::round(*sc.mass_fraction * *s.particles.total_mass_kg / table.class_mass_kg[k]);
      }
      return n;
    }
    double operator()(const ImportedPacking& ip) const { return static_cast<double>(ip.particles.size()); }
    // A saved bed: its free spheres and clumps (member spheres are not particles of their own).
    double operator()(const StatePacking& sp) const {
      return static_cast<double>(sp.state.free_spheres) + static_cast<double>(sp.state.bodies.size());
    }
  };
  return std::visit(Count{s, table}, s.particles.packing);
}

// One pair of a kind as a law's per-pair check sees it (cj = -1: against a wall).
struct PairText {
  const char* prefix;
  int ci = 0, cj = 0;
  double r_i_m = 0.0, r_j_m = 0.0, m_eff_kg = 0.0;
};

// Per-law checks of one derived pair. Linear: nothing beyond the kind's contact time.
bool check_pair(Checker&, const PairText&, const LinearCoefficients&) { return true; }

// Hertz: the overlap of an undamped impact at the reference speed must stay below the engine's
// instability limit (a very soft E lets spheres interpenetrate).
bool check_pair(Checker& c, const PairText& p, const HertzCoefficients& k) {
  const double r_eff = p.cj < 0 ? p.r_i_m : p.r_i_m * p.r_j_m / (p.r_i_m + p.r_j_m);
  const double r_min = p.cj < 0 ? p.r_i_m : std::min(p.r_i_m, p.r_j_m);
  const double ratio = hertz_max_overlap(p.m_eff_kg, r_eff, k.e_star_pa, kHertzReferenceSpeed_m_s) / r_min;
  if (ratio <= kUnstableOverlapRatio) return true;
  c.add(std::string(p.prefix) + "/youngs_modulus_pa",
        "is too soft: an impact at " + message_number(kHertzReferenceSpeed_m_s) + " m/s overlaps " + message_number(ratio) +
            " of the smaller radius (class " + std::to_string(p.ci) +
            (p.cj < 0 ? std::string(" against a wall") : " with class " + std::to_string(p.cj)) + "), more than " +
            message_number(kUnstableOverlapRatio));
  return false;
}

// Every pair kind must give a finite, positive contact time for every pair it can form (the pairs of
// the lightest member spheres included). Otherwise the law overflows (linear k_n = 1e308: k/m = inf,
// t_c = 0), and the time step would silently be judged on the other pair kind alone. Then each
// law's per-pair checks (check_pair). Also every class mass must be finite and positive.
bool check_material_table(Checker& c, const Scene& s, const MaterialTable& t) {
  bool ok = true;
  for (size_t k = 0; k < t.class_mass_kg.size(); ++k) {
    if (!(std::isfinite(t.class_mass_kg[k]) && t.class_mass_kg[k] > 0.0 && t.member_mass_kg[k] > 0.0)) {
      c.add("/particles/classes/" + std::to_string(k) + "/diameter_m",
            "gives a particle mass of " + message_number(t.class_mass_kg[k]) + " kg; it must be finite and > 0");
      ok = false;
    }
  }
  if (!ok || t.n_classes == 0) return false;
  struct Kind {
    const char* prefix;
    const ContactParams& params;
    double contact_time_s;  // smallest over the kind's pairs (lightest members included)
    const std::vector<PairParams>& pairs;
    bool wall;
  };
  const Kind kinds[] = {
      {"/material/particle_particle", s.material.particle_particle, t.min_contact_time_pp_s, t.particle_particle, false},
      {"/material/particle_wall", s.material.particle_wall, t.min_contact_time_pw_s, t.particle_wall, true}};
  for (const Kind& kind : kinds) {
    const std::string field =
        kind.prefix + std::visit([](const auto& law) { return stiffness_field(law); }, kind.params.law);
    if (!(std::isfinite(kind.contact_time_s) && kind.contact_time_s > 0.0)) {
      c.add(field, "gives a contact time of " + message_number(kind.contact_time_s) +
                       " s for the lightest pair: no finite contact time can be resolved");
      ok = false;
      continue;
    }
    for (size_t k = 0; k < kind.pairs.size(); ++k) {
      const bool wall = kind.wall;
      const int ci = wall ? static_cast<int>(k) : static_cast<int>(k) / t.n_classes;
      const int cj = wall ? ci : static_cast<int>(k) % t.n_classes;
      const PairText pair{kind.prefix, ci, wall ? -1 : cj, t.contact_radius_m[ci],
                          wall ? 0.0 : t.contact_radius_m[cj], kind.pairs[k].m_eff};
      if (!std::visit([&](const auto& law) { return check_pair(c, pair, law); }, kind.pairs[k].law)) {
        ok = false;
        break;
      }
    }
  }
  return ok;
}

// Sieve-interval edges: ascending, positive, covering every particle diameter of every class.
void check_output(Checker& c, const Scene& s, bool classes_ok) {
  const auto& e = s.output.sieve_intervals_m;
  if (e.empty()) return;
  const std::string p = "/output/sieve_intervals_m";
  if (e.size() < 2) {
    c.add(p, "needs at least two edges (one interval)");
    return;
  }
  for (size_t j = 0; j < e.size(); ++j) {
    if (!(std::isfinite(e[j]) && e[j] > 0.0)) {
      c.add(p + "/" + std::to_string(j), "must be > 0, got " + message_number(e[j]));
      return;
    }
    if (j > 0 && !(e[j] > e[j - 1])) {
      c.add(p + "/" + std::to_string(j), "edges must be strictly ascending (" + message_number(e[j]) + " after " + message_number(e[j - 1]) + ")");
      return;
    }
  }
  if (!classes_ok) return;
  // A run resumed in its vibrated phase takes each interval's load at t = 0 from the state, which
  // holds it only for the intervals of the run that saved it.
  if (const auto* sp = std::get_if<StatePacking>(&s.particles.packing); sp && sp->state.phase == SavedPhase::vibrate) {
    const std::vector<IntervalSummary>& saved = sp->state.interval_loads;
    bool same = saved.size() == s.particles.classes.size() * (e.size() - 1);
    for (size_t i = 0; same && i < saved.size(); ++i) {
      const size_t j = i % (e.size() - 1);
      same = saved[i].size_class == static_cast<int>(i / (e.size() - 1)) && saved[i].lower_m == e[j] && saved[i].upper_m == e[j + 1];
    }
    if (!same)
      c.add(p, "the saved state (vibrated phase) holds the t = 0 load of " +
                   (saved.empty() ? std::string("no sieve intervals") : "other sieve intervals") +
                   ": a resumed run can only report the intervals of the run that saved it");
  }
  for (size_t k = 0; k < s.particles.classes.size(); ++k) {
    const SizeClass& sc = s.particles.classes[k];
    if (min_diameter(sc) < e.front() || !(max_diameter(sc) < e.back()))
      c.add(p, "intervals [" + message_number(e.front()) + ", " + message_number(e.back()) + ") m do not cover class '" + sc.name +
                   "' (diameters " + message_number(min_diameter(sc)) + " .. " + message_number(max_diameter(sc)) + " m)");
  }
}

// Polydisperse classes share the pair coefficients of their reference size (material.h). Linear
// law: the damping gamma_n of a kind acts on its lightest pair with the ratio
// zeta = gamma_n / (2 sqrt(k_n m_eff)), which must stay below 1 (underdamped), or that contact never
// rebounds and has no contact time. (Hertz-Mindlin's damping ratio is the same for every mass and
// size, docs/hertz-mindlin.md: nothing to check.)
void check_polydisperse_damping(Checker& c, const Scene& s, const MaterialTable& t) {
  const auto zeta_of = [](const PairParams& p, double m_eff) {
    return std::visit(
        [&](const auto& k) {
          if constexpr (std::is_same_v<std::decay_t<decltype(k)>, LinearCoefficients>)
            return k.gamma_n / (2.0 * std::sqrt(k.k_n * m_eff));
          else
            return 0.0;
        },
        p.law);
  };
  for (int i = 0; i < t.n_classes; ++i) {
    const SizeClass& sc = s.particles.classes[static_cast<size_t>(i)];
    if (!sc.distribution) continue;
    const double s3 = std::pow(sc.distribution->min_m / sc.diameter_m, 3);
    const double m_small = t.class_mass_kg[static_cast<size_t>(i)] * s3;
    const double zeta = std::max(zeta_of(t.pp(i, i), 0.5 * m_small), zeta_of(t.pw(i), m_small));
    if (!(zeta < 1.0))
      c.add("/particles/classes/" + std::to_string(i) + "/diameter/min_m",
            "the smallest particles would be overdamped under the class damping (zeta = " + message_number(zeta) +
                " >= 1); narrow the distribution or split the class");
  }
}

void check_run(Checker& c, const Scene& s, bool material_ok, bool motion_ok) {
  const auto& r = s.run;
  c.non_negative("/run/settle_time_s", r.settle_time_s);
  c.positive("/run/simulated_time_s", r.simulated_time_s);
  const bool interval_ok = c.positive("/run/output_interval_s", r.output_interval_s);
  c.positive("/run/deletion_depth_m", r.deletion_depth_m);
  if (r.neighbor_skin_m) c.positive("/run/neighbor_skin_m", *r.neighbor_skin_m);
  if (const auto& a = r.resolution) {
    if (!(a->tolerance_max_abs_delta_r > 0.0 && a->tolerance_max_abs_delta_r < 1.0))
      c.add("/run/resolution/tolerance_max_abs_delta_r", "must be in (0, 1), got " + message_number(a->tolerance_max_abs_delta_r));
    if (a->pilot_seeds < 1 || a->pilot_seeds > 16)
      c.add("/run/resolution/pilot_seeds", "must be in 1..16, got " + std::to_string(a->pilot_seeds));
    if (!(a->pilot_time_s >= 0.0)) c.add("/run/resolution/pilot_time_s", "must be >= 0, got " + message_number(a->pilot_time_s));
  }
  if (!is_valid(r.integrator))
    c.add("/run/integrator", "unknown integrator (enum value " + std::to_string(static_cast<int>(r.integrator)) +
                                 "); expected one of: " + integrator_name_list());
  bool step_ok = true;
  if (const auto* f = std::get_if<FixedTimeStep>(&r.time_step)) {
    step_ok = c.positive("/run/time_step", f->dt_s, "time step dt_s must be > 0");
  } else {
    const double fr = std::get<ContactTimeFraction>(r.time_step).fraction;
    step_ok = c.positive("/run/time_step", fr, "contact-time fraction must be > 0");
  }
  if (!step_ok || !material_ok) return;
  const MaterialTable table = derive_material(s);
  if (!check_material_table(c, s, table)) return;
  check_polydisperse_damping(c, s, table);
  const double tc = table.min_contact_time_s;
  if (!(tc > 0.0 && std::isfinite(tc))) {
    c.add("/material", "contact parameters give no finite contact time");
    return;
  }
  const double dt = resolve_time_step(r, tc);
  if (!(dt > 0.0 && std::isfinite(dt))) {
    c.add("/run/time_step", "gives no finite time step (" + message_number(dt) + " s)");
    return;
  }
  if (dt > tc && !r.allow_unsafe_time_step)
    c.add("/run/time_step", "time step " + message_number(dt) + " s exceeds the smallest contact time " + message_number(tc) +
                                " s (use <= t_c/20 for accuracy, or set allow_unsafe_time_step)");
  if (interval_ok && r.output_interval_s < dt * (1.0 - 1e-9))
    c.add("/run/output_interval_s", "output interval " + message_number(r.output_interval_s) + " s is shorter than one time step " + message_number(dt) + " s");
  // allow_unsafe_time_step waives this time-step rule too (stability studies push dt on purpose; a run
  // that then goes unstable ends as `unstable`, not completed).
  if (motion_ok && !r.allow_unsafe_time_step) {
    const double steps_per_period = 1.0 / (frequency_hz(s.motion) * dt);
    if (!(steps_per_period >= kMinStepsPerPeriod))
      c.add("/motion/frequency_hz", "a vibration period 1/f = " + message_number(1.0 / frequency_hz(s.motion)) + " s spans only " +
                                        message_number(steps_per_period) + " time steps of " + message_number(dt) + " s; at least " +
                                        message_number(kMinStepsPerPeriod) + " are needed to resolve the deck motion (or set allow_unsafe_time_step)");
  }
  // Step counts and output samples must be finite and fit what the run counts and stores.
  const double settle_steps = r.settle_time_s / dt, vibrate_steps = r.simulated_time_s / dt;
  bool times_ok = true;
  for (const auto& [path, steps] : {std::pair<const char*, double>{"/run/settle_time_s", settle_steps},
                                    std::pair<const char*, double>{"/run/simulated_time_s", vibrate_steps}}) {
    if (!(steps <= kMaxSteps)) {
      c.add(path, "gives " + message_number(steps) + " time steps of " + message_number(dt) + " s, more than the 2^53 a run can count");
      times_ok = false;
    }
  }
  if (times_ok && interval_ok && !(r.simulated_time_s / r.output_interval_s <= kMaxOutputSamples))
    c.add("/run/output_interval_s", "gives " + message_number(r.simulated_time_s / r.output_interval_s) + " residual samples, more than " +
                                        message_number(kMaxOutputSamples) + " per run");
  if (times_ok) {
    const double particles = expected_particle_count(s, table);
    if (!(particles * vibrate_steps <= kMaxParticleSteps))
      c.add("/run/simulated_time_s", "gives " + message_number(particles * vibrate_steps) + " particle-steps (" + message_number(particles) +
                                         " particles x " + message_number(vibrate_steps) + " steps), more than a run can count (" +
                                         message_number(kMaxParticleSteps) + ")");
  }
}


// ---- Sanity warnings (sanity_warnings): unusual but possible values --------------------------------
// Errors (validate) are values no screen can have (throw number > kMaxThrowNumber, amplitude >= half
// the deck, particles larger than the box or the deck, a fill box that cannot hold the inventory);
// warnings are values a real study may choose but that usually mean a unit slip or a too soft
// contact. README "Scenes: limits" lists both.

// Throw numbers of screening machines: 1 to 6 for vibrating screens, high-frequency screens below 10.
constexpr double kWarnThrowNumber = 10.0;
// A path semi-axis beyond 10 % of the deck length (screens move mm on m: 0.2-1 %).
constexpr double kWarnAmplitudeOverLength = 0.1;
// Peak overlap at the expected impact speed, as a fraction of the smaller contact radius. Soft-sphere
// DEM keeps overlaps to ~0.1-1 % of the radius (Cundall & Strack 1979; the softened stiffness
// literature accepts up to a few %); beyond 5 % packing density and passage change.
constexpr double kWarnOverlapFraction = 0.05;

// Smallest contact radius of a class [m]: the sphere radius, or a clump's smallest member radius.
double min_contact_radius_m(const Scene& s, const SizeClass& sc) {
  if (std::holds_alternative<SphereShape>(sc.shape)) return 0.5 * sc.diameter_m;
  const ShapeProperties sp = shape_properties(sc.shape, sc.diameter_m, s.particles.density_kg_m3);
  return sp.radius_m.empty() ? 0.5 * sc.diameter_m : *std::min_element(sp.radius_m.begin(), sp.radius_m.end());
}

// Height [m] above the deck top from which the fill falls at most: the fill box's top face, or the
// highest imported or saved particle centre (a saved bed: where the saved run left it).
double fill_height_m(const Scene& s) {
  struct Height {
    double side_wall_m;
    double operator()(const RandomPacking& rp) const { return rp.z_max_m.value_or(side_wall_m); }
    double operator()(const ImportedPacking& ip) const {
      double h = 0.0;
      for (const auto& p : ip.particles) h = std::max(h, p.z_m);
      return h;
    }
    double operator()(const StatePacking& sp) const {
      double h = 0.0;
      for (const auto& p : saved_state_particles(sp.state)) h = std::max(h, p.z_m);
      return h;
    }
  };
  return std::visit(Height{s.deck.side_wall_height_m}, s.particles.packing);
}

void warn_motion(Checker& c, const Scene& s) {
  const auto [amplitude_m, amplitude_path] = motion_amplitude(s.motion);
  if (amplitude_m > kWarnAmplitudeOverLength * s.deck.length_m) {
    c.add(amplitude_path, "amplitude " + message_number(amplitude_m) + " m is " + message_number(100.0 * amplitude_m / s.deck.length_m) +
                              " % of the deck length " + message_number(s.deck.length_m) +
                              " m; screens move a few mm on a deck of metres (lengths are in metres: 2 mm is 0.002)");
  }
  const double g_normal = s.gravity_m_s2 * std::cos(s.deck.inclination_rad);
  if (!(g_normal > 0.0)) return;
  const double w = 2.0 * std::numbers::pi * frequency_hz(s.motion);
  const double gamma = w * w * normal_amplitude_m(s.motion) / g_normal;
  if (gamma > kWarnThrowNumber) {
    c.add("/motion", "throw number " + message_number(gamma) + " (peak normal deck acceleration / g cos(inclination)) is above " +
                         "the range of screening machines (1 to 6, high-frequency screens up to " +
                         message_number(kWarnThrowNumber) + "): check frequency_hz and " + amplitude_path.substr(8));
  }
}

// Peak overlap at the expected impact speed v, an upper bound (damping only lowers it), per law:
//   linear:        delta = v sqrt(m*/k_n)                       (undamped spring)
//   Hertz-Mindlin: delta = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)  (docs/hertz-mindlin.md)
// v ~ max(peak deck speed 2 pi f A, free fall from the fill height sqrt(2 g h_fill)). Checked for
// every class pair and class-wall pair against the smaller contact radius of the pair.
void warn_overlap(Checker& c, const Scene& s) {
  const MaterialTable t = derive_material(s);
  const double v = std::max(peak_deck_speed(s.motion), std::sqrt(2.0 * std::max(0.0, s.gravity_m_s2) * fill_height_m(s)));
  if (!(v > 0.0 && std::isfinite(v))) return;
  const auto& classes = s.particles.classes;
  struct Worst {
    double ratio = 0.0;
    std::string pair, field, law;
  } worst;
  // r_m: the smaller contact radius; r_eff_m: R* of the pair (wall: the sphere's radius).
  const auto consider = [&](const PairParams& p, double r_m, double r_eff_m, const std::string& pair,
                            const std::string& field) {
    if (!(p.m_eff > 0.0 && r_m > 0.0 && r_eff_m > 0.0)) return;
    std::string law;
    const double delta = std::visit(
        [&](const auto& k) {
          if constexpr (std::is_same_v<std::decay_t<decltype(k)>, LinearCoefficients>) {
            law = "linear law: v sqrt(m_eff/k_n), k_n = " + message_number(k.k_n) + " N/m";
            return k.k_n > 0.0 ? v * std::sqrt(p.m_eff / k.k_n) : 0.0;
          } else {
            law = "Hertz law: E* = " + message_number(k.e_star_pa) + " Pa";
            return k.e_star_pa > 0.0 ? hertz_max_overlap(p.m_eff, r_eff_m, k.e_star_pa, v) : 0.0;
          }
        },
        p.law);
    const double ratio = delta / r_m;
    if (ratio > worst.ratio) worst = {ratio, pair, field, law};
  };
  const auto field_of = [](const char* kind, const ContactParams& cp) {
    const std::string base = std::string("/material/") + kind;
    return std::visit(
        [&](const auto& l) -> std::string {
          if constexpr (std::is_same_v<std::decay_t<decltype(l)>, LinearSpringParams>)
            return base + (l.normal_stiffness_n_per_m ? "/normal_stiffness_n_per_m" : "/collision_time_s");
          else
            return base + "/youngs_modulus_pa";
        },
        cp.law);
  };
  for (int i = 0; i < t.n_classes; ++i) {
    const double ri = min_contact_radius_m(s, classes[static_cast<std::size_t>(i)]);
    for (int j = i; j < t.n_classes; ++j) {
      const double rj = min_contact_radius_m(s, classes[static_cast<std::size_t>(j)]);
      consider(t.pp(i, j), std::min(ri, rj), ri * rj / (ri + rj),
               "classes " + classes[static_cast<std::size_t>(i)].name + " and " + classes[static_cast<std::size_t>(j)].name,
               field_of("particle_particle", s.material.particle_particle));
    }
    consider(t.pw(i), ri, ri, "class " + classes[static_cast<std::size_t>(i)].name + " on the deck",
             field_of("particle_wall", s.material.particle_wall));
  }
  if (worst.ratio > kWarnOverlapFraction) {
    c.add(worst.field, "overlap up to " + message_number(100.0 * worst.ratio) + " % of the radius for " + worst.pair +
                           " at the expected impact speed " + message_number(v) + " m/s (" + worst.law + "); above " +
                           message_number(100.0 * kWarnOverlapFraction) +
                           " % the packing and the passage change: stiffen the contact");
  }
}

}  // namespace

SceneError::SceneError(std::vector<Problem> problems)
    : std::runtime_error(join_messages(problems)), problems_(std::move(problems)) {}

std::vector<Problem> validate(const Scene& scene) {
  std::vector<Problem> problems;
  Checker c(problems);
  const bool classes_ok = check_classes(c, scene);
  bool material_ok = check_contact(c, "/material/particle_particle", scene.material.particle_particle);
  material_ok &= check_contact(c, "/material/particle_wall", scene.material.particle_wall);
  const bool deck_ok = check_deck(c, scene.deck);
  const bool motion_ok = check_motion(c, scene, deck_ok);
  if (classes_ok && deck_ok) check_packing(c, scene);
  check_run(c, scene, material_ok && classes_ok, motion_ok);
  check_output(c, scene, classes_ok);
  if (!(std::isfinite(scene.gravity_m_s2) && scene.gravity_m_s2 >= 0.0))
    c.add("/gravity_m_s2", "must be >= 0, got " + message_number(scene.gravity_m_s2));
  return problems;
}

std::vector<Problem> sanity_warnings(const Scene& scene) {
  std::vector<Problem> warnings;
  if (!validate(scene).empty()) return warnings;
  Checker c(warnings);
  warn_motion(c, scene);
  warn_overlap(c, scene);
  return warnings;
}

}  // namespace sievebench::solver
