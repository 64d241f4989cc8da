#include "laam_correction/report/plan_image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/io/plan_json.hpp"
#include "laam_correction/report/colour_map.hpp"

namespace laam {
namespace {

struct View {
  Point2 lo, hi;
  int size;
  double scale;
  cv::Point px(const Point2& p, int x0) const {
    return {x0 + static_cast<int>(std::lround((p.x() - lo.x()) * scale)) + 20,
            size - 20 - static_cast<int>(std::lround((p.y() - lo.y()) * scale))};
  }
};

std::vector<cv::Point> pixels(const Ring& r, const View& v, int x0) {
  std::vector<cv::Point> out;
  for (const auto& p : r.vertices) out.push_back(v.px(p, x0));
  return out;
}

}  // namespace

cv::Mat drawPlan(const CorrectionPlan& plan, const PolygonWithHoles& cross_section, int panel) {
  const int panels = std::max<int>(1, plan.layers.size());
  cv::Mat img(panel + 30, panel * panels, CV_8UC3, cv::Scalar(255, 255, 255));
  Point2 lo = cross_section.outer.vertices.front(), hi = lo;
  for (const auto& v : cross_section.outer.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (const auto& l : plan.layers)
    for (const auto& p : l.above) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  View v{lo, hi, panel, (panel - 40) / std::max(extent, 1e-9)};
  // Cluster colours: tab10 without red (laser-on) and grey.
  static const std::size_t palette[] = {0, 1, 2, 4, 5, 6, 8, 9};

  for (int i = 0; i < panels; ++i) {
    const int x0 = i * panel;
    char title[160];
    if (plan.layers.empty()) {
      std::snprintf(title, sizeof title, "no correction: dh = %.3f mm <= h = %.3f mm", plan.delta_h * 1e3,
                    plan.layer_height * 1e3);
      cv::polylines(img, pixels(cross_section.outer, v, x0), true, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
      cv::putText(img, title, {x0 + 10, panel + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
      continue;
    }
    const LayerPlan& l = plan.layers[i];
    // Deposition region in light blue, holes back to white.
    for (const auto& p : l.region) {
      std::vector<std::vector<cv::Point>> fill = {pixels(p.outer, v, x0)};
      cv::fillPoly(img, fill, cv::Scalar(250, 220, 170), cv::LINE_AA);
      for (const auto& h : p.holes) {
        std::vector<std::vector<cv::Point>> hole = {pixels(h, v, x0)};
        cv::fillPoly(img, hole, cv::Scalar(255, 255, 255), cv::LINE_AA);
      }
    }
    for (std::size_t k = 0; k < l.above.size(); ++k) {
      const int label = l.labels[k];
      const cv::Scalar c = label < 0 ? cv::Scalar(0, 0, 0) : tab10Colour(palette[label % 8]);
      cv::circle(img, v.px(l.above[k], x0), 1, c, -1);
    }
    for (const auto& c : l.clusters)
      cv::polylines(img, pixels(c.hull.ring, v, x0), true, cv::Scalar(0, 0, 160), 2, cv::LINE_AA);
    cv::polylines(img, pixels(cross_section.outer, v, x0), true, cv::Scalar(120, 60, 0), 2, cv::LINE_AA);
    for (const auto& s : l.toolpath.segments) {
      const cv::Scalar c = s.laser_on ? cv::Scalar(0, 0, 230) : cv::Scalar(0, 170, 0);
      cv::line(img, v.px(s.start.head<2>(), x0), v.px(s.end.head<2>(), x0), c, 1, cv::LINE_AA);
    }
    std::snprintf(title, sizeof title, "layer %d  z_ref = %.2f mm  clusters %zu  laser-on %.0f mm", l.index + 1,
                  l.z_ref * 1e3, l.clusters.size(), l.toolpath.laserOnLength() * 1e3);
    cv::putText(img, title, {x0 + 10, panel + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  }
  return img;
}

void writePlanImage(const std::string& path, const CorrectionPlan& plan, const PolygonWithHoles& cross_section) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", drawPlan(plan, cross_section), png)) throw IoError("cannot encode PNG for " + path);
  writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace laam
