// Reading the folders the CellSupervisor writes, one per build (finished or cancelled), for the
// reports (comparison_table.hpp, build_figures.hpp). ROS-free; metres and seconds.
//
// Build folder (metres, workpiece frame):
//   build.json    part_file, layer_height_m, cycle_height_m, total_height_m, correction, seed, label
//   cycle_<NN>/   NN = 01, 02, ...: report.json (cycle, nominal_layers, nominal_top_m,
//                 height_before_m, delta_h_m, corrected, correction_layers, plan_time_s,
//                 plan_time_per_layer_s, height_after_m, delta_h_after_m, height_error_m,
//                 next_layers, volume_error_m3 or null), scan_after_deposition.pcd and, when the
//                 cycle was corrected and measured again, scan_after_correction.pcd (x y z)
//   summary.json  at the end only: success, message, cycles (the reports), nominal_layers,
//                 correction_layers, final_height_m, height_error_m, volume_error_m3 or null,
//                 section {centre_m: [x, y], size_m: [x, y]}
// No summary.json: the build was cancelled or crashed; what the cycle folders hold is reported.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/io/cloud_io.hpp"  // IoError

namespace laam {

/// A build folder that cannot be read; what() is one line naming the file and the reason.
class BuildFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One cycle_<NN>/ folder: its report.json and the scans.
struct BuildFolderCycle {
  int cycle = 0;
  bool has_report = false;  // false: the build stopped inside this cycle (only scans, if any)
  int nominal_layers = 0;
  double nominal_top = 0.0;    // m, nominal top after the cycle's nominal layers
  double height_before = 0.0;  // m, measured reference height before correction
  double delta_h = 0.0;        // m
  bool corrected = false;
  int correction_layers = 0;
  double plan_time = 0.0;            // s, all correction layers of the cycle
  double plan_time_per_layer = 0.0;  // s
  double height_after = 0.0;         // m
  double delta_h_after = 0.0;        // m
  double height_error = 0.0;         // m
  int next_layers = 0;
  std::optional<double> volume_error;  // m^3
  Cloud::Ptr scan_after_deposition;    // null when the file is not there
  Cloud::Ptr scan_after_correction;    // null when not measured again
};

/// A whole build folder: build.json, the cycles in order, and summary.json when it finished.
struct BuildFolder {
  std::string dir;
  std::string label;  // build.json "label" unless the caller overrides it
  std::string part_file;
  double layer_height = 0.0, cycle_height = 0.0, total_height = 0.0;  // m
  bool correction = false;
  long long seed = 0;
  std::vector<BuildFolderCycle> cycles;
  bool complete = false;  // summary.json present
  // From summary.json (complete builds only).
  bool success = false;
  std::string message;
  int nominal_layers = 0, correction_layers = 0;
  double final_height = 0.0, height_error = 0.0;                // m
  std::optional<double> volume_error;                           // m^3
  std::optional<Eigen::Vector2d> section_centre, section_size;  // m, workpiece frame
};

/// Reads a build folder; scans are loaded when load_scans (PCD, x y z in metres).
/// Throws BuildFolderError: no folder, no or malformed build.json / report.json / summary.json,
/// a missing or mistyped field, an unreadable PCD.
BuildFolder loadBuildFolder(const std::string& dir, bool load_scans = true);

}  // namespace laam
