#include "cli/run_output.h"

#include <algorithm>
#include <iomanip>
#include <string>

#include "jobs/io/atomic_file.h"
#include "jobs/io/csv.h"

namespace sievebench::cli {

const char* stop_reason_name(solver::StopReason reason) {
  switch (reason) {
    case solver::StopReason::completed: return "completed";
    case solver::StopReason::unstable: return "unstable";
    case solver::StopReason::stopped_by_hook: return "stopped";
  }
  return "unknown";
}

void write_residual_csv(const solver::RunResult& result, std::ostream& out) {
  out << "t_s";
  for (const auto& c : result.classes) {
    out << ',' << jobs::csv_field(c.name + "_mass_kg") << ',' << jobs::csv_field(c.name + "_count") << ','
        << jobs::csv_field(c.name + "_fraction");
  }
  // Sieve intervals (scene /output/sieve_intervals_m): CLASS_LOWER_UPPER_mass_kg, ..._count (edges in m).
  for (const auto& iv : result.intervals) {
    const std::string name = result.classes[static_cast<std::size_t>(iv.size_class)].name + "_" + jobs::round_trip_text(iv.lower_m) +
                             "_" + jobs::round_trip_text(iv.upper_m);
    out << ',' << name << "_mass_kg," << name << "_count";
  }
  out << ",kinetic_energy_j\n";
  for (const auto& s : result.samples) {
    out << jobs::round_trip_text(s.t_s);
    for (std::size_t k = 0; k < result.classes.size(); ++k) {
      const double m0 = result.classes[k].initial_mass_kg;
      out << ',' << jobs::round_trip_text(s.mass_kg[k]) << ',' << s.count[k] << ','
          << jobs::round_trip_text(m0 > 0 ? s.mass_kg[k] / m0 : 0.0);
    }
    for (std::size_t j = 0; j < s.interval_mass_kg.size(); ++j) out << ',' << jobs::round_trip_text(s.interval_mass_kg[j]) << ',' << s.interval_count[j];
    out << ',' << jobs::round_trip_text(s.kinetic_energy_j) << '\n';
  }
}

void print_run_summary(const solver::RunResult& result, std::ostream& out, int rows) {
  out << "remaining fraction per class\n" << std::setw(8) << "t_s";
  for (const auto& c : result.classes) out << std::setw(14) << c.name;
  out << '\n';
  const std::size_t n = result.samples.size();
  std::vector<std::size_t> picks;
  for (int r = 0; r < rows && n > 0; ++r) {
    const std::size_t i = rows > 1 ? (n - 1) * static_cast<std::size_t>(r) / (rows - 1) : n - 1;
    if (picks.empty() || picks.back() != i) picks.push_back(i);
  }
  out << std::fixed;
  for (std::size_t i : picks) {
    const auto& s = result.samples[i];
    out << std::setw(8) << std::setprecision(3) << s.t_s;
    for (std::size_t k = 0; k < result.classes.size(); ++k) {
      const double m0 = result.classes[k].initial_mass_kg;
      out << std::setw(14) << std::setprecision(4) << (m0 > 0 ? s.mass_kg[k] / m0 : 0.0);
    }
    out << '\n';
  }
  out.unsetf(std::ios::floatfield);
  out << std::setprecision(6);
  out << "classes:";
  for (const auto& c : result.classes) {
    out << "  " << c.name << " d=" << c.diameter_m * 1e3 << " mm n0=" << c.initial_count
        << " m0=" << c.initial_mass_kg * 1e3 << " g";
  }
  out << "\nstop: " << stop_reason_name(result.stop_reason);
  if (result.instability) {
    out << " at t=" << result.instability->t_s << " s, particle " << result.instability->particle_id
        << ": " << result.instability->cause;
  }
  const auto& d = result.diagnostics;
  out << "\nsteps " << d.steps << " (settle " << d.settle_steps << "), dt " << d.dt_s
      << " s, smallest contact time " << d.min_contact_time_s << " s (dt = t_c/"
      << (d.dt_s > 0 ? d.min_contact_time_s / d.dt_s : 0.0) << ")"
      << "\nmax overlap/diameter " << d.max_overlap_ratio << ", passage plane z " << d.pass_plane_z_m
      << " m, neighbour skin " << d.neighbor_skin_m << " m, rebuilds " << d.neighbor_rebuilds
      << "\nsettle " << d.settle_wall_s << " s wall / " << d.settle_cpu_s << " s CPU; vibrate "
      << d.vibrate_wall_s << " s wall / " << d.vibrate_cpu_s << " s CPU; " << d.particle_steps
      << " particle-steps, " << d.particle_steps_per_s << " particle-steps/s\n";
}

void write_vtk_frame(const solver::Frame& frame, const std::filesystem::path& file) {
  jobs::write_file_atomic(file, [&frame](std::ostream& out) { write_vtk_text(frame, out); });
}

void write_vtk_text(const solver::Frame& frame, std::ostream& out) {
  const std::size_t n = frame.id.size();
  out << "# vtk DataFile Version 3.0\nsievebench t_s=" << jobs::round_trip_text(frame.t_s)
      << "\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (std::size_t i = 0; i < n; ++i) {
    out << jobs::round_trip_text(frame.x_m[i]) << ' ' << jobs::round_trip_text(frame.y_m[i]) << ' ' << jobs::round_trip_text(frame.z_m[i]) << '\n';
  }
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (double r : frame.radius_m) out << jobs::round_trip_text(r) << '\n';
  out << "SCALARS size_class int 1\nLOOKUP_TABLE default\n";
  for (int c : frame.size_class) out << c << '\n';
  out << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (int id : frame.id) out << id << '\n';
  out << "VECTORS velocity_m_s double\n";
  for (std::size_t i = 0; i < n; ++i) {
    out << jobs::round_trip_text(frame.vx_m_s[i]) << ' ' << jobs::round_trip_text(frame.vy_m_s[i]) << ' ' << jobs::round_trip_text(frame.vz_m_s[i])
        << '\n';
  }
}

void write_series_index(const std::filesystem::path& dir,
                        const std::vector<std::pair<double, std::string>>& frames) {
  jobs::write_file_atomic(dir / "frames.vtk.series", [&frames](std::ostream& out) {
    out << "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [";
    for (std::size_t i = 0; i < frames.size(); ++i) {
      out << (i ? ",\n" : "\n") << "    {\"name\": \"" << frames[i].second << "\", \"time\": "
          << jobs::round_trip_text(frames[i].first) << "}";
    }
    out << "\n  ]\n}\n";
  });
}

}  // namespace sievebench::cli
