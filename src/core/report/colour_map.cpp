#include "laam_correction/report/colour_map.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace laam {

cv::Vec3b jetColour(double t) {
  // The table is made once from OpenCV itself, so the figures match cv::applyColorMap exactly.
  static const std::vector<cv::Vec3b> lut = [] {
    cv::Mat ramp(256, 1, CV_8UC1), rgb;
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(i) = uchar(i);
    cv::applyColorMap(ramp, rgb, cv::COLORMAP_JET);
    std::vector<cv::Vec3b> v(256);
    for (int i = 0; i < 256; ++i) v[i] = rgb.at<cv::Vec3b>(i);
    return v;
  }();
  return lut[std::size_t(std::lround(std::clamp(t, 0.0, 1.0) * 255))];
}

cv::Scalar tab10Colour(std::size_t i) {
  // blue, orange, green, red, purple, brown, pink, grey, olive, cyan
  static const cv::Scalar t[] = {{180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
                                 {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return t[i % (sizeof t / sizeof t[0])];
}

}  // namespace laam
