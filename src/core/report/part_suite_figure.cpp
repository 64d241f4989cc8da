#include "laam_correction/report/part_suite_figure.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "laam_correction/report/colour_map.hpp"
#include "laam_correction/report/text_format.hpp"

namespace laam {

cv::Mat drawSuitePart(const SuitePartResult& r, const NominalSurface& nominal, double half) {
  if (r.open_map.empty() || r.corrected_map.empty() || !nominal)
    throw std::invalid_argument("drawSuitePart: the part's maps or its nominal surface are missing");
  const int cell = 300, pad = 34, plot_w = 520;
  cv::Mat img(cell + 2 * pad, 2 * cell + plot_w + 2 * pad, CV_8UC3, cv::Scalar(255, 255, 255));
  const HeightGrid* maps[2] = {&r.open_map, &r.corrected_map};
  const char* names[2] = {"open loop", "corrected"};
  const double mean_open = r.meanOpenLoop() * 1e9, mean_corr = r.meanCorrected() * 1e9;
  for (int k = 0; k < 2; ++k) {
    for (int py = 0; py < cell - 10; ++py)
      for (int px = 0; px < cell - 10; ++px) {
        const double x = -half + 2 * half * px / (cell - 10.0), y = half - 2 * half * py / (cell - 10.0);
        img.at<cv::Vec3b>(pad + py, pad / 2 + k * cell + px) =
            jetColour((maps[k]->sample(x, y) - nominal(x, y) + 0.0015) / 0.003);
      }
    const std::string t = formatText("%s, seed %u: %.1f mm^3", names[k], r.seeds.front().seed,
                                     (k == 0 ? r.seeds.front().open_loop : r.seeds.front().corrected) * 1e9);
    cv::putText(img, t, {pad / 2 + k * cell, pad - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  }
  // XZ profiles at y = 0: nominal (grey), open loop (blue), corrected (red).
  const int x0 = 2 * cell + pad, top = pad, bottom = cell + pad - 10, w = plot_w - pad;
  const double zmax = std::max(0.004, r.nominal_height * 1.4);
  auto px = [&](double x, double z) {
    return cv::Point(x0 + static_cast<int>((x + half) / (2 * half) * w),
                     bottom - static_cast<int>(z / zmax * (bottom - top)));
  };
  cv::rectangle(img, px(-half, 0), px(half, zmax), {0, 0, 0}, 1);
  const cv::Scalar colours[3] = {{150, 150, 150}, {200, 80, 0}, {0, 0, 220}};
  for (int k = 0; k < 3; ++k) {
    std::vector<cv::Point> line;
    for (double x = -half; x <= half; x += 0.0001)
      line.push_back(px(x, k == 0 ? nominal(x, 0.0) : maps[k - 1]->sample(x, 0.0)));
    cv::polylines(img, line, false, colours[k], k == 0 ? 2 : 1, cv::LINE_AA);
  }
  cv::putText(img, formatText("XZ at y = 0; grey nominal, blue open, red corrected; z to %.1f mm", zmax * 1e3),
              {x0, pad - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img,
              formatText("%s - mean over %zu seeds: open %.1f, corrected %.1f mm^3; colour z - z_nom -1.5 (blue) .. "
                         "+1.5 mm (red)",
                         r.name.c_str(), r.seeds.size(), mean_open, mean_corr),
              {pad / 2, img.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

}  // namespace laam
