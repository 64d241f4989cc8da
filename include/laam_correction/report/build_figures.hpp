// The figures of Sec. 4.1 from build folders (build_folder.hpp): the measured surface per
// cycle (like Fig. 15) and XZ cross-section profiles per cycle (like Fig. 17), and writing the
// report's files all or none. ROS-free; metres inside, millimetres only on the figures' axes
// (their labels say so).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "laam_correction/io/atomic_write.hpp"  // writeFilesAtomically, declared here before
#include "laam_correction/report/build_folder.hpp"

namespace laam {

/// What the build figures show and how large.
struct FigureOptions {
  double colour_range = 0.0015;  // m, colour scale = height - cycle's nominal top in +-this
  double section_band = 0.0005;  // m, XZ profile: points within +-this of y = section centre
  double margin = 0.003;         // m, shown around the nominal section
  int panel_px = 260;            // surface panel side (pixels)
};

/// Height-coloured top views: rows = builds, columns = cycles (the scan after the cycle's
/// nominal layers), colour legend, labels. Pixels without a scan point stay white.
cv::Mat drawSurfacesPerCycle(const std::vector<BuildFolder>& builds, const FigureOptions& options = {});

/// XZ cross-section profiles per cycle, one plot per build side by side, nominal tops dashed.
cv::Mat drawXzProfiles(const std::vector<BuildFolder>& builds, const FigureOptions& options = {});

/// PNG bytes of an image (throws BuildFolderError if OpenCV cannot encode it).
std::string encodePng(const cv::Mat& image);

}  // namespace laam
