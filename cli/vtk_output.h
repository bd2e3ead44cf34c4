// ParaView output of `sievebench simulate --vtk DIR`: VTK XML PolyData (.vtp, binary appended raw
// data, little endian, UInt64 block headers, Float32 geometry and fields: visualisation precision,
// ~1e-7 relative; the residual CSV and the database keep exact values) with a `.pvd` series file.
//
// Files in DIR:
//   frame_NNNNNN.vtp   particles of one output time: one vertex per sphere (clump members are their
//                      spheres, sharing the clump's id) with point fields radius_m, size_class, id,
//                      velocity_m_s (3), angular_velocity_rad_s (3), orientation (4: unit quaternion
//                      w, x, y, z of the clump a member belongs to; identity for free spheres), and
//                      field data TimeValue [s]. Glyph filter: scale by radius_m.
//   deck_NNNNNN.vtp    the deck at the same time, translated by its displacement X(t): polygons of
//                      the deck top face and the four side walls (from the underside to the side-wall
//                      height), lines of the apertures (plate hole outlines on the top face; woven
//                      wire axes), cell field `part` (0 deck face, 1 side wall, 2 aperture outline,
//                      3 wire).
//   frames.pvd         ParaView collection: each time step, part 0 = particles, part 1 = deck.
//   passages.vtp       every passage event as a point: the particle's last position seen in a frame
//                      (centre; clumps: centroid of the members), at most one output interval before
//                      it passed; point fields t_s (passage time), seen_t_s (time of that frame), id,
//                      size_class, deck_contacts. Written after the run.
// All files are created by jobs::write_file_atomic (a planted link is replaced, never followed).
// The legacy ASCII format (frame_NNNNNN.vtk + frames.vtk.series, cli/run_output.h) stays available
// with --vtk-format legacy.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "solver/result.h"
#include "solver/scene.h"
#include "solver/simulation.h"

namespace sievebench::cli {

// The .vtp text of the particles of `frame` / of the deck at the frame's time, moved by the deck
// displacement X(t) = solver::kinematics(motion, t).displacement (vibration starts at t = 0).
std::string vtp_particles(const solver::Frame& frame);
std::string vtp_deck(const solver::Deck& deck, const solver::DeckMotion& motion, const solver::Frame& frame);

// Last position of every particle seen in the frames; the passage events as a point set.
class PassageTracker {
 public:
  void observe(const solver::Frame& frame);
  std::string vtp(const std::vector<solver::PassageEvent>& passages) const;

 private:
  std::map<int, std::array<double, 4>> last_seen_;  // id -> x, y, z, frame time
};

struct VtpFrameFiles {
  double t_s = 0.0;
  std::string particles, deck;  // file names in the directory
};

// Writes frame_<index>.vtp and deck_<index>.vtp into dir; returns their names.
VtpFrameFiles write_vtp_frame(const std::filesystem::path& dir, int index, const solver::Deck& deck,
                              const solver::DeckMotion& motion, const solver::Frame& frame);

// frames.pvd listing every frame's particles (part 0) and deck (part 1) at its time.
void write_pvd(const std::filesystem::path& dir, const std::vector<VtpFrameFiles>& frames);

}  // namespace sievebench::cli
