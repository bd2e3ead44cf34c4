// integrator_bench [out_dir]: single-contact accuracy versus cost of every integration scheme
// (solver/integrate/integrator.h) at dt/t_c in {1/200, 1/100, 1/50, 1/20, 1/10, 1/5, 1/2, 1, 1.5}.
//
// Accuracy (single_contact.h; G1 contact law, e = 0.5, 3 mm spheres, 1 m/s):
//   pair / wall restitution error: mean over 16 onset phases of e_realised/e - 1 (the mean is free of
//   the onset aliasing of one impact; the largest single-phase error is listed beside it),
//   contact-time error of the pair (phase mean, onset and end interpolated between steps),
//   energy drift at e = 1: relative energy change after 10 bounces on the plane under gravity.
// Verdict: unstable (the engine stopped a run: overlap > 0.25 r, speed limit, non-finite), wrong
// (stable but |pair e error| > 1 %, or the contact never ended), ok.
// Cost: CPU ns per particle-step of a short G1 run (settle 0.05 s, vibrate 0.05 s timed, 1310 spheres at
// G1's dt = t_c/20) per scheme, median of 3; cost_cpu_s in the CSV = CPU seconds to advance one
// particle by one simulated second at that dt on G1's fines-fines contact time, i.e.
// ns_per_particle_step * 1e-9 / (dt/t_c * t_c,G1).
// Files: integrators_pareto.csv (label,cost_cpu_s,error,group; stable rows only, error = |pair e
// error| as a fraction) and integrators_full.csv (every column, every row).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jobs/documents/gauge_scene.h"
#include "bench/integrators/single_contact.h"
#include "solver/integrate/integrator.h"
#include "solver/simulation.h"

namespace {

using namespace sievebench;

constexpr double kG1ContactTimeS = 1.3524e-4;  // fines-fines, docs/G1.md
constexpr double kWrongTolerance = 0.01;        // |pair e error| beyond this: "wrong"
constexpr int kPhases = 16;
constexpr int kBounces = 10;

struct Row {
  std::string scheme;
  std::string dt_label;
  double dt_over_tc = 0.0;
  bool unstable = false, separated = false;
  double pair_err = NAN, pair_worst = NAN, wall_err = NAN, tc_err = NAN, drift = NAN;
  double ns_per_step = NAN;
  std::string verdict;
};

double cost_ns_per_particle_step(solver::IntegratorKind kind) {
  std::vector<double> samples;
  for (int r = 0; r < 3; ++r) {
    solver::Scene s = jobs::gauge_scene("g1");
    s.run.settle_time_s = 0.05;
    s.run.simulated_time_s = 0.05;
    s.run.integrator = kind;
    const solver::RunResult res = solver::run(s);
    const auto& d = res.diagnostics;
    samples.push_back(d.particle_steps > 0 ? d.vibrate_cpu_s * 1e9 / static_cast<double>(d.particle_steps) : NAN);
  }
  std::sort(samples.begin(), samples.end());
  return samples[1];
}

std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "nan";
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const std::vector<std::pair<double, std::string>> fractions{
      {1.0 / 200, "1/200"}, {1.0 / 100, "1/100"}, {1.0 / 50, "1/50"}, {1.0 / 20, "1/20"}, {1.0 / 10, "1/10"},
      {1.0 / 5, "1/5"},     {0.5, "1/2"},         {1.0, "1"},         {1.5, "1.5"}};
  const double e = 0.5;
  std::vector<Row> rows;
  for (std::size_t s = 0; s < solver::kIntegratorCount; ++s) {
    const auto kind = static_cast<solver::IntegratorKind>(s);
    const std::string name(solver::integrator_name(kind));
    const double ns = cost_ns_per_particle_step(kind);
    for (const auto& [f, label] : fractions) {
      Row r;
      r.scheme = name;
      r.dt_label = label;
      r.dt_over_tc = f;
      r.ns_per_step = ns;
      double worst = 0.0, sum_e = 0.0, sum_tc = 0.0;
      bool ok = true;
      for (int j = 0; j < kPhases && ok; ++j) {
        const auto im = bench::impact(kind, bench::ContactRig::pair, e, f, (j + 0.5) / kPhases);
        r.unstable = r.unstable || im.unstable;
        ok = !im.unstable && im.separated;
        if (!ok) break;
        const double err = im.restitution / e - 1.0;
        worst = std::abs(err) > std::abs(worst) ? err : worst;
        sum_e += err / kPhases;
        sum_tc += (im.contact_time_s / im.expected_contact_time_s - 1.0) / kPhases;
      }
      r.separated = ok;
      if (ok) {
        r.pair_err = sum_e;
        r.pair_worst = worst;
        r.tc_err = sum_tc;
      }
      const auto wall = bench::impact_phase_averaged(kind, bench::ContactRig::wall, e, f, kPhases);
      r.unstable = r.unstable || wall.unstable;
      if (wall.separated) r.wall_err = wall.restitution / e - 1.0;
      r.drift = bench::elastic_energy_drift(kind, f, kBounces);
      if (!std::isfinite(r.drift)) r.unstable = true;
      r.verdict = r.unstable ? "unstable" : (!r.separated || std::abs(r.pair_err) > kWrongTolerance ? "wrong" : "ok");
      rows.push_back(r);
    }
  }

  std::printf("%-20s %6s %10s %10s %10s %10s %11s %9s %s\n", "scheme", "dt/tc", "pair_e_%", "worst_%", "wall_e_%",
              "t_c_%", "drift_e=1", "ns/p-step", "verdict");
  for (const Row& r : rows)
    std::printf("%-20s %6s %10s %10s %10s %10s %11s %9s %s\n", r.scheme.c_str(), r.dt_label.c_str(),
                num(100 * r.pair_err).c_str(), num(100 * r.pair_worst).c_str(), num(100 * r.wall_err).c_str(),
                num(100 * r.tc_err).c_str(), num(r.drift, 3).c_str(), num(r.ns_per_step, 4).c_str(), r.verdict.c_str());

  std::ofstream pareto(dir + "/integrators_pareto.csv"), full(dir + "/integrators_full.csv");
  pareto << "label,cost_cpu_s,error,group\n";
  full << "scheme,dt_over_tc,pair_restitution_error,pair_restitution_worst_error,wall_restitution_error,"
          "contact_time_error,energy_drift_elastic,ns_per_particle_step,cost_cpu_s,verdict\n";
  for (const Row& r : rows) {
    const double cost = r.ns_per_step * 1e-9 / (r.dt_over_tc * kG1ContactTimeS);
    full << r.scheme << ',' << num(r.dt_over_tc, 6) << ',' << num(r.pair_err, 6) << ',' << num(r.pair_worst, 6) << ','
         << num(r.wall_err, 6) << ',' << num(r.tc_err, 6) << ',' << num(r.drift, 6) << ',' << num(r.ns_per_step, 6)
         << ',' << num(cost, 6) << ',' << r.verdict << '\n';
    if (r.verdict != "unstable" && std::isfinite(r.pair_err))
      pareto << r.scheme << '@' << r.dt_label << ',' << num(cost, 6) << ',' << num(std::abs(r.pair_err), 6) << ','
             << r.scheme << '\n';
  }
  std::printf("wrote %s/integrators_pareto.csv and %s/integrators_full.csv\n", dir.c_str(), dir.c_str());
  return 0;
}
