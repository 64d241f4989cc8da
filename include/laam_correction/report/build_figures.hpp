// Reports of finished (or cancelled) builds from the folders the CellSupervisor writes: the
// comparison table beside the paper's values and the figures of Sec. 4.1 - the measured surface
// per cycle (like Fig. 15) and XZ cross-section profiles per cycle (like Fig. 17). ROS-free;
// metres and seconds inside, millimetres only in the printed table and on the figures' axes
// (their labels say so).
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
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "laam_correction/geometry/cloud_filter.hpp"
#include "laam_correction/io/cloud_io.hpp"  // IoError

namespace laam {

// A build folder that cannot be read; what() is one line naming the file and the reason.
class BuildFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// cycle_<NN>/ (report.json and the scans).
struct BuildFolderCycle {
  int cycle = 0;
  bool has_report = false;  // false: the build stopped inside this cycle (only scans, if any)
  int nominal_layers = 0;
  double nominal_top = 0.0;     // m, nominal top after the cycle's nominal layers
  double height_before = 0.0;   // m, measured reference height before correction
  double delta_h = 0.0;         // m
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

// build.json, the cycles in order, and summary.json when the build finished.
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
  double final_height = 0.0, height_error = 0.0;  // m
  std::optional<double> volume_error;             // m^3
  std::optional<Eigen::Vector2d> section_centre, section_size;  // m, workpiece frame
};

// Reads a build folder. Scans are loaded when load_scans (PCD, x y z in metres).
// Throws BuildFolderError: no folder, no or malformed build.json / report.json / summary.json,
// a missing or mistyped field, an unreadable PCD.
BuildFolder loadBuildFolder(const std::string& dir, bool load_scans = true);

// The comparison table: one column per build and the paper's; values already formatted.
struct ComparisonTable {
  std::vector<std::string> columns;  // build labels, then "paper"
  struct Row {
    std::string name;
    std::vector<std::string> values;  // one per column (the paper's last)
  };
  std::vector<Row> rows;
};

// Paper (Sec. 4.1): integrated absolute volume error 1767.6 mm^3 uncorrected, 334.1 mm^3
// corrected; 3.06 s planning time per layer.
constexpr double kPaperVolumeErrorOpen = 1767.6e-9;       // m^3
constexpr double kPaperVolumeErrorCorrected = 334.1e-9;   // m^3
constexpr double kPaperPlanTimePerLayer = 3.06;           // s

// Rows: status, volume error (mm^3), final height error (mm), delta h per cycle (mm), correction
// layers, planning time per correction layer (s). An incomplete build reports what its cycles
// hold (the last cycle's height and volume error) and says "incomplete".
ComparisonTable compareBuilds(const std::vector<BuildFolder>& builds);
std::string formatTableText(const ComparisonTable& table);      // fixed-width, for the terminal
std::string formatTableMarkdown(const ComparisonTable& table);  // GitHub Markdown table

struct FigureOptions {
  double colour_range = 0.0015;  // m, colour scale = height - cycle's nominal top in +-this
  double section_band = 0.0005;  // m, XZ profile: points within +-this of y = section centre
  double margin = 0.003;         // m, shown around the nominal section
  int panel_px = 260;            // surface panel side (pixels)
};

// Height-coloured top views: rows = builds, columns = cycles (the scan after the cycle's
// nominal layers), colour legend, labels. Pixels without a scan point stay white.
cv::Mat drawSurfacesPerCycle(const std::vector<BuildFolder>& builds, const FigureOptions& options = {});

// XZ cross-section profiles per cycle, one plot per build side by side, nominal tops dashed.
cv::Mat drawXzProfiles(const std::vector<BuildFolder>& builds, const FigureOptions& options = {});

// PNG bytes of an image (throws BuildFolderError if OpenCV cannot encode it).
std::string encodePng(const cv::Mat& image);

// Writes every (path, contents) to a temporary name first and renames them only when all were
// written, so an error leaves none of them (throws IoError with the path).
void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace laam
