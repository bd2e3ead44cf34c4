#include "solver/saved_state.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace sievebench::solver {

namespace {

constexpr std::string_view kMagic = "sievebench-state";
// More particles than any scene may have (jobs/documents kMaxParticles is 2e6) is a broken file.
constexpr long long kMaxRecords = 50'000'000;

std::string exact(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string encode_name(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char ch : name) {
    if (ch <= 0x20 || ch == '%' || ch >= 0x7f) {
      out += '%';
      out += hex[ch >> 4];
      out += hex[ch & 15];
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out.empty() ? "%" : out;  // "%" alone: the empty name (never valid, but round-trips)
}

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  Writer& operator<<(double v) {
    out_ << ' ' << exact(v);
    return *this;
  }
  Writer& operator<<(long long v) {
    out_ << ' ' << v;
    return *this;
  }
  Writer& operator<<(int v) { return *this << static_cast<long long>(v); }
  Writer& operator<<(const Triple& t) { return *this << t[0] << t[1] << t[2]; }
  void begin(std::string_view tag) { out_ << tag; }
  void end() { out_ << '\n'; }

 private:
  std::ostream& out_;
};

// Line reader with positions for error messages.
class Lines {
 public:
  Lines(std::istream& in, const std::string& source) : in_(in), source_(source) {}
  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream os;
    os << source_ << ":" << line_ << ": " << what;
    throw std::runtime_error(os.str());
  }
  // Next line split at single spaces; `tag` must be its first token.
  void next(std::string_view tag) {
    if (!std::getline(in_, raw_)) {
      ++line_;
      fail("unexpected end of file, expected a '" + std::string(tag) + "' record");
    }
    ++line_;
    if (!raw_.empty() && raw_.back() == '\r') raw_.pop_back();
    tokens_.clear();
    std::string_view s(raw_);
    while (true) {
      const size_t sp = s.find(' ');
      tokens_.push_back(s.substr(0, sp));
      if (sp == std::string_view::npos) break;
      s.remove_prefix(sp + 1);
    }
    at_ = 1;
    if (tokens_[0] != tag) fail("expected a '" + std::string(tag) + "' record");
  }
  std::string_view token(const char* what) {
    if (at_ >= tokens_.size()) fail(std::string("missing field ") + what);
    return tokens_[at_++];
  }
  double number(const char* what) {
    const std::string_view t = token(what);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || p != t.data() + t.size()) fail(std::string("field ") + what + ": expected a number");
    if (!std::isfinite(v)) fail(std::string("field ") + what + ": not finite");
    return v;
  }
  long long integer(const char* what, long long lo, long long hi) {
    const std::string_view t = token(what);
    long long v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || p != t.data() + t.size()) fail(std::string("field ") + what + ": expected an integer");
    if (v < lo || v > hi)
      fail(std::string("field ") + what + ": " + std::to_string(v) + " outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }
  Triple triple(const char* what) { return {number(what), number(what), number(what)}; }
  void done() {
    if (at_ != tokens_.size()) fail("unexpected extra fields (" + std::to_string(tokens_.size() - at_) + ")");
  }
  std::string name(const char* what) {
    const std::string_view t = token(what);
    std::string out;
    for (size_t k = 0; k < t.size(); ++k) {
      if (t[k] != '%') {
        out += t[k];
        continue;
      }
      if (t.size() == 1) return out;  // "%": the empty name
      if (k + 3 > t.size()) fail(std::string("field ") + what + ": bad %-escape");
      unsigned v = 0;
      const auto [p, ec] = std::from_chars(t.data() + k + 1, t.data() + k + 3, v, 16);
      if (ec != std::errc() || p != t.data() + k + 3) fail(std::string("field ") + what + ": bad %-escape");
      out += static_cast<char>(v);
      k += 2;
    }
    return out;
  }

 private:
  std::istream& in_;
  const std::string& source_;
  std::string raw_;
  std::vector<std::string_view> tokens_;
  size_t at_ = 0;
  int line_ = 0;
};

}  // namespace

void write_saved_state(const SavedState& s, std::ostream& out) {
  Writer w(out);
  out << kMagic << ' ' << kSavedStateVersion << '\n';
  out << "phase " << (s.phase == SavedPhase::settle ? "settle" : "vibrate") << '\n';
  w.begin("step"), w << static_cast<long long>(s.step), w.end();
  w.begin("t_s"), w << s.t_s, w.end();
  w.begin("dt_s"), w << s.dt_s, w.end();
  w.begin("speed_limit_m_s"), w << s.speed_limit_m_s, w.end();
  w.begin("max_overlap_ratio"), w << s.max_overlap_ratio, w.end();
  w.begin("classes"), w << static_cast<long long>(s.class_names.size()), w.end();
  for (size_t k = 0; k < s.class_names.size(); ++k) {
    w.begin("class");
    w << (k < s.initial_count.size() ? s.initial_count[k] : 0) << (k < s.initial_mass_kg.size() ? s.initial_mass_kg[k] : 0.0);
    out << ' ' << encode_name(s.class_names[k]);
    w.end();
  }
  w.begin("intervals"), w << static_cast<long long>(s.interval_loads.size()), w.end();
  for (const IntervalSummary& iv : s.interval_loads) {
    w.begin("interval");
    w << iv.size_class << iv.lower_m << iv.upper_m << iv.initial_count << iv.initial_mass_kg;
    w.end();
  }
  w.begin("spheres"), w << static_cast<long long>(s.spheres.size()) << s.free_spheres, w.end();
  for (const SavedSphere& p : s.spheres) {
    w.begin("s");
    w << p.id << p.size_class << p.body << p.radius_m << p.x << p.v << p.omega << p.force << p.torque << p.x_build
      << p.on_deck << p.deck_onsets << static_cast<int>(p.walls.size());
    for (const SavedWallContact& c : p.walls) w << c.feature << c.history;
    w.end();
  }
  w.begin("bodies"), w << static_cast<long long>(s.bodies.size()), w.end();
  for (const SavedBody& b : s.bodies) {
    w.begin("b");
    w << b.id << b.size_class << b.diameter_m << b.x;
    for (const double q : b.q) w << q;
    for (const double r : b.rot) w << r;
    w << b.v << b.angular_momentum << b.omega << b.force << b.torque << b.on_deck << b.deck_onsets;
    w.end();
  }
  w.begin("pairs"), w << static_cast<long long>(s.pairs.size()), w.end();
  for (const SavedPair& c : s.pairs) {
    w.begin("c");
    w << c.i << c.j << c.history;
    w.end();
  }
  out << "end\n";
}

SavedState read_saved_state(std::istream& in, const std::string& source_name) {
  Lines l(in, source_name);
  SavedState s;
  l.next(kMagic);
  const long long version = l.integer("version", 0, std::numeric_limits<int>::max());
  if (version < kOldestSavedStateVersion || version > kSavedStateVersion)
    l.fail("state format version " + std::to_string(version) + " is not supported (this build reads " +
           std::to_string(kOldestSavedStateVersion) + " to " + std::to_string(kSavedStateVersion) + ")");
  l.done();
  l.next("phase");
  const std::string_view phase = l.token("phase");
  if (phase == "settle") s.phase = SavedPhase::settle;
  else if (phase == "vibrate") s.phase = SavedPhase::vibrate;
  else l.fail("field phase: expected settle or vibrate");
  l.done();
  l.next("step");
  s.step = l.integer("step", 0, std::numeric_limits<std::int64_t>::max());
  l.done();
  l.next("t_s");
  s.t_s = l.number("t_s");
  l.done();
  l.next("dt_s");
  s.dt_s = l.number("dt_s");
  if (!(s.dt_s > 0.0)) l.fail("field dt_s: must be > 0");
  l.done();
  l.next("speed_limit_m_s");
  s.speed_limit_m_s = l.number("speed_limit_m_s");
  l.done();
  l.next("max_overlap_ratio");
  s.max_overlap_ratio = l.number("max_overlap_ratio");
  l.done();
  l.next("classes");
  const long long n_classes = l.integer("classes", 1, 1000000);
  l.done();
  for (long long k = 0; k < n_classes; ++k) {
    l.next("class");
    s.initial_count.push_back(static_cast<int>(l.integer("initial_count", 0, kMaxRecords)));
    s.initial_mass_kg.push_back(l.number("initial_mass_kg"));
    s.class_names.push_back(l.name("name"));
    l.done();
  }
  if (version >= 2) {
    l.next("intervals");
    const long long n_intervals = l.integer("intervals", 0, kMaxRecords);
    l.done();
    for (long long j = 0; j < n_intervals; ++j) {
      l.next("interval");
      IntervalSummary iv;
      iv.size_class = static_cast<int>(l.integer("class", 0, n_classes - 1));
      iv.lower_m = l.number("lower_m");
      iv.upper_m = l.number("upper_m");
      if (!(iv.lower_m >= 0.0 && iv.upper_m > iv.lower_m)) l.fail("fields lower_m, upper_m: need 0 <= lower_m < upper_m");
      iv.initial_count = static_cast<int>(l.integer("initial_count", 0, kMaxRecords));
      iv.initial_mass_kg = l.number("initial_mass_kg");
      if (!(iv.initial_mass_kg >= 0.0)) l.fail("field initial_mass_kg: must be >= 0");
      s.interval_loads.push_back(iv);
      l.done();
    }
  }
  l.next("spheres");
  const long long n = l.integer("spheres", 0, kMaxRecords);
  s.free_spheres = static_cast<int>(l.integer("free spheres", 0, n));
  l.done();
  int last_body = -1;
  for (long long i = 0; i < n; ++i) {
    l.next("s");
    SavedSphere p;
    p.id = static_cast<int>(l.integer("id", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    p.size_class = static_cast<int>(l.integer("class", 0, n_classes - 1));
    p.body = static_cast<int>(l.integer("body", -1, kMaxRecords));
    // Free spheres first, then members grouped by body in ascending body order.
    if ((i < s.free_spheres) != (p.body < 0)) l.fail("field body: free spheres come first, then clump members");
    if (p.body >= 0 && p.body != last_body && p.body != last_body + 1) l.fail("field body: members must be grouped by body in order");
    if (p.body >= 0) last_body = p.body;
    p.radius_m = l.number("radius_m");
    if (!(p.radius_m > 0.0)) l.fail("field radius_m: must be > 0");
    p.x = l.triple("x"), p.v = l.triple("v"), p.omega = l.triple("omega");
    p.force = l.triple("force"), p.torque = l.triple("torque"), p.x_build = l.triple("x_build");
    p.on_deck = static_cast<int>(l.integer("on_deck", 0, 1));
    p.deck_onsets = static_cast<int>(l.integer("deck_onsets", 0, std::numeric_limits<int>::max()));
    const long long walls = l.integer("wall contacts", 0, 8);
    for (long long k = 0; k < walls; ++k) {
      SavedWallContact c;
      c.feature = static_cast<int>(l.integer("wall feature", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
      c.history = l.triple("wall history");
      p.walls.push_back(c);
    }
    l.done();
    s.spheres.push_back(std::move(p));
  }
  l.next("bodies");
  const long long nb = l.integer("bodies", 0, kMaxRecords);
  if (last_body + 1 != nb) l.fail("body count " + std::to_string(nb) + " does not match the members' bodies (" + std::to_string(last_body + 1) + ")");
  l.done();
  for (long long k = 0; k < nb; ++k) {
    l.next("b");
    SavedBody b;
    b.id = static_cast<int>(l.integer("id", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    b.size_class = static_cast<int>(l.integer("class", 0, n_classes - 1));
    b.diameter_m = l.number("diameter_m");
    if (!(b.diameter_m > 0.0)) l.fail("field diameter_m: must be > 0");
    b.x = l.triple("x");
    for (double& q : b.q) q = l.number("q");
    const double qn = std::sqrt(b.q[0] * b.q[0] + b.q[1] * b.q[1] + b.q[2] * b.q[2] + b.q[3] * b.q[3]);
    if (!(std::abs(qn - 1.0) < 1e-6)) l.fail("field q: not a unit quaternion");
    for (double& r : b.rot) r = l.number("rot");
    b.v = l.triple("v"), b.angular_momentum = l.triple("L"), b.omega = l.triple("omega");
    b.force = l.triple("force"), b.torque = l.triple("torque");
    b.on_deck = static_cast<int>(l.integer("on_deck", 0, 1));
    b.deck_onsets = static_cast<int>(l.integer("deck_onsets", 0, std::numeric_limits<int>::max()));
    l.done();
    s.bodies.push_back(b);
  }
  for (const SavedSphere& p : s.spheres)
    if (p.body >= 0 && (s.bodies[static_cast<size_t>(p.body)].id != p.id || s.bodies[static_cast<size_t>(p.body)].size_class != p.size_class))
      l.fail("a clump member's id or class differs from its body's");
  l.next("pairs");
  const long long np = l.integer("pairs", 0, kMaxRecords);
  l.done();
  for (long long k = 0; k < np; ++k) {
    l.next("c");
    SavedPair c;
    c.i = static_cast<int>(l.integer("i", 0, n - 1));
    c.j = static_cast<int>(l.integer("j", c.i + 1, n - 1));
    c.history = l.triple("history");
    if (!s.pairs.empty() && (c.i < s.pairs.back().i || (c.i == s.pairs.back().i && c.j <= s.pairs.back().j)))
      l.fail("pairs must be in ascending (i, j) order");
    l.done();
    s.pairs.push_back(c);
  }
  l.next("end");
  l.done();
  return s;
}

std::vector<PlacedParticle> saved_state_particles(const SavedState& s) {
  std::vector<PlacedParticle> out;
  for (int i = 0; i < s.free_spheres; ++i) {
    const SavedSphere& p = s.spheres[static_cast<size_t>(i)];
    PlacedParticle q;
    q.id = p.id;
    q.size_class = p.size_class;
    q.diameter_m = 2.0 * p.radius_m;
    q.x_m = p.x[0], q.y_m = p.x[1], q.z_m = p.x[2];
    q.vx_m_s = p.v[0], q.vy_m_s = p.v[1], q.vz_m_s = p.v[2];
    q.wx_rad_s = p.omega[0], q.wy_rad_s = p.omega[1], q.wz_rad_s = p.omega[2];
    out.push_back(q);
  }
  for (const SavedBody& b : s.bodies) {
    PlacedParticle q;
    q.id = b.id;
    q.size_class = b.size_class;
    q.diameter_m = b.diameter_m;
    q.x_m = b.x[0], q.y_m = b.x[1], q.z_m = b.x[2];
    q.qw = b.q[0], q.qx = b.q[1], q.qy = b.q[2], q.qz = b.q[3];
    q.vx_m_s = b.v[0], q.vy_m_s = b.v[1], q.vz_m_s = b.v[2];
    q.wx_rad_s = b.omega[0], q.wy_rad_s = b.omega[1], q.wz_rad_s = b.omega[2];
    out.push_back(q);
  }
  return out;
}

}  // namespace sievebench::solver
