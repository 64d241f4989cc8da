#include "laam_correction/report/build_figures.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "laam_correction/report/colour_map.hpp"
#include "laam_correction/report/text_format.hpp"

namespace laam {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(150, 150, 150), kLight(225, 225, 225), kWhite(255, 255, 255);
const cv::Scalar kOutline(255, 0, 255);  // magenta: not in the JET scale, visible on all of it
const int kFont = cv::FONT_HERSHEY_SIMPLEX;

void label(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.42, cv::Scalar colour = kBlack,
           int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int textWidth(const std::string& s, double scale = 0.42) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, 1, &base).width;
}

// Distinct line colours (BGR) for the cycles: tab10 without grey and cyan.
cv::Scalar cycleColour(std::size_t i) {
  static const std::size_t p[] = {0, 1, 2, 3, 4, 5, 6, 8};
  return tab10Colour(p[i % (sizeof p / sizeof p[0])]);
}

void dashedLine(cv::Mat& img, cv::Point a, cv::Point b, cv::Scalar colour, int dash = 6) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  for (double s = 0; s < len; s += 2 * dash) {
    const double e = std::min(len, s + dash);
    cv::line(img, a + (b - a) * (s / len), a + (b - a) * (e / len), colour, 1, cv::LINE_AA);
  }
}

struct View {
  double x0, x1, y0, y1;  // m
};

// The area shown: the nominal sections with a margin, else the bulk of the scanned points.
View viewOf(const std::vector<BuildFolder>& builds, double margin) {
  View v{1e9, -1e9, 1e9, -1e9};
  bool any = false;
  for (const auto& b : builds)
    if (b.section_centre && b.section_size) {
      const Eigen::Vector2d lo = *b.section_centre - 0.5 * *b.section_size,
                            hi = *b.section_centre + 0.5 * *b.section_size;
      v = {std::min(v.x0, lo.x() - margin), std::max(v.x1, hi.x() + margin), std::min(v.y0, lo.y() - margin),
           std::max(v.y1, hi.y() + margin)};
      any = true;
    }
  if (!any) {  // 1st..99th percentile of the points (robust to stray spatter far away)
    std::vector<float> xs, ys;
    for (const auto& b : builds)
      for (const auto& c : b.cycles)
        if (c.scan_after_deposition)
          for (const auto& p : c.scan_after_deposition->points)
            if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) xs.push_back(p.x), ys.push_back(p.y);
    if (xs.empty()) return {-0.02, 0.02, -0.02, 0.02};
    auto pct = [](std::vector<float>& a, double q) {
      const std::size_t k = std::size_t(q * (a.size() - 1));
      std::nth_element(a.begin(), a.begin() + k, a.end());
      return double(a[k]);
    };
    v = {pct(xs, 0.01), pct(xs, 0.99), pct(ys, 0.01), pct(ys, 0.99)};
  }
  // Square, so that both axes have the same scale.
  const double cx = 0.5 * (v.x0 + v.x1), cy = 0.5 * (v.y0 + v.y1);
  const double half = std::max({0.5 * (v.x1 - v.x0), 0.5 * (v.y1 - v.y0), 1e-3});
  return {cx - half, cx + half, cy - half, cy + half};
}

// One top view: mean (z - top) per pixel; holes up to 2 pixels filled from their neighbours
// (normalised box filter), the rest left white.
void drawPanel(cv::Mat& img, cv::Rect r, const Cloud& cloud, double top, const View& v, double range) {
  cv::Mat sum = cv::Mat::zeros(r.height, r.width, CV_64F), cnt = cv::Mat::zeros(r.height, r.width, CV_64F);
  for (const auto& p : cloud.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    const int px = int(std::floor((p.x - v.x0) / (v.x1 - v.x0) * r.width));
    const int py = int(std::floor((v.y1 - p.y) / (v.y1 - v.y0) * r.height));  // y up
    if (px < 0 || py < 0 || px >= r.width || py >= r.height) continue;
    sum.at<double>(py, px) += p.z - top;
    cnt.at<double>(py, px) += 1.0;
  }
  cv::Mat bsum, bcnt;
  cv::boxFilter(sum, bsum, -1, {5, 5}, {-1, -1}, false, cv::BORDER_CONSTANT);
  cv::boxFilter(cnt, bcnt, -1, {5, 5}, {-1, -1}, false, cv::BORDER_CONSTANT);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      double d;
      if (cnt.at<double>(y, x) > 0)
        d = sum.at<double>(y, x) / cnt.at<double>(y, x);
      else if (bcnt.at<double>(y, x) > 0)
        d = bsum.at<double>(y, x) / bcnt.at<double>(y, x);
      else
        continue;
      img.at<cv::Vec3b>(r.y + y, r.x + x) = jetColour((d + range) / (2 * range));
    }
}

}  // namespace

cv::Mat drawSurfacesPerCycle(const std::vector<BuildFolder>& builds, const FigureOptions& o) {
  std::size_t cols = 1;
  int row_label_w = 60;
  for (const auto& b : builds) {
    cols = std::max(cols, b.cycles.size());
    row_label_w = std::max(row_label_w, textWidth(b.label, 0.5) + 20);
  }
  row_label_w = std::min(row_label_w, 220);
  const int P = o.panel_px, gap = 14, title_h = 40, head_h = 34, legend_w = 120, foot_h = 40;
  const int W = row_label_w + int(cols) * (P + gap) + legend_w;
  const int rows = std::max<int>(1, int(builds.size()));
  const int H = head_h + rows * (P + title_h) + foot_h;
  cv::Mat img(H, W, CV_8UC3, kWhite);
  const View v = viewOf(builds, o.margin);
  label(img, "Measured surface after each cycle's nominal layers (top view, x right, y up)", {10, 22}, 0.55);

  for (std::size_t r = 0; r < builds.size(); ++r) {
    const BuildFolder& b = builds[r];
    const int y0 = head_h + int(r) * (P + title_h) + title_h;
    label(img, b.label, {10, y0 + P / 2}, 0.5);
    if (!b.complete) label(img, "(incomplete)", {10, y0 + P / 2 + 20}, 0.4, kGrey);
    for (std::size_t c = 0; c < b.cycles.size(); ++c) {
      const BuildFolderCycle& cy = b.cycles[c];
      const cv::Rect rect(row_label_w + int(c) * (P + gap), y0, P, P);
      std::string t = "cycle " + std::to_string(cy.cycle);
      if (cy.has_report) t += ", top " + formatMm(cy.nominal_top, "%.1f") + " mm, dh " + formatMm(cy.delta_h) + " mm";
      label(img, t, {rect.x, y0 - 8}, 0.38);
      if (cy.scan_after_deposition && cy.has_report) {
        drawPanel(img, rect, *cy.scan_after_deposition, cy.nominal_top, v, o.colour_range);
      } else {
        label(img, cy.scan_after_deposition ? "no report (nominal top unknown)" : "no scan", {rect.x + 10, y0 + P / 2},
              0.4, kGrey);
      }
      cv::rectangle(img, rect, kGrey, 1);
      if (b.section_centre && b.section_size) {  // the nominal cross-section's outline
        auto px = [&](double x, double y) {
          return cv::Point(rect.x + int((x - v.x0) / (v.x1 - v.x0) * P), rect.y + int((v.y1 - y) / (v.y1 - v.y0) * P));
        };
        const Eigen::Vector2d lo = *b.section_centre - 0.5 * *b.section_size,
                              hi = *b.section_centre + 0.5 * *b.section_size;
        const cv::Point a = px(lo.x(), lo.y()), bb = px(hi.x(), lo.y()), cc = px(hi.x(), hi.y()),
                        d = px(lo.x(), hi.y());
        for (const auto& [p, q] : {std::pair{a, bb}, std::pair{bb, cc}, std::pair{cc, d}, std::pair{d, a}})
          dashedLine(img, p, q, kOutline, 4);
      }
    }
  }
  // Colour legend.
  const int lx = W - legend_w + 20, ly0 = head_h + title_h, lh = std::max(120, rows * (P + title_h) - title_h);
  for (int y = 0; y < lh; ++y)
    cv::line(img, {lx, ly0 + y}, {lx + 18, ly0 + y}, cv::Scalar(jetColour(1.0 - double(y) / (lh - 1))), 1);
  cv::rectangle(img, {lx, ly0}, {lx + 18, ly0 + lh}, kBlack, 1);
  const double rmm = o.colour_range * 1e3;
  for (int k = 0; k <= 6; ++k) {
    const double val = rmm - k * rmm / 3.0;
    const int y = ly0 + int(std::lround(k / 6.0 * (lh - 1)));
    cv::line(img, {lx + 18, y}, {lx + 23, y}, kBlack, 1);
    label(img, formatText("%+.1f", val), {lx + 26, y + 4}, 0.38);
  }
  label(img, "mm", {lx + 26, ly0 - 10}, 0.38);
  label(img,
        "colour: height - nominal top of the cycle, " + formatText("%.1f", -rmm) + " .. " + formatText("%+.1f", rmm) +
            " mm (clipped)",
        {10, H - 24}, 0.42);
  label(img, "magenta dashes: nominal cross-section; white: no scan point", {10, H - 8}, 0.42);
  return img;
}

cv::Mat drawXzProfiles(const std::vector<BuildFolder>& builds, const FigureOptions& o) {
  const View v = viewOf(builds, o.margin);
  // The section's centre line (y); without a summary the middle of the view.
  double yc = 0.5 * (v.y0 + v.y1);
  for (const auto& b : builds)
    if (b.section_centre) {
      yc = b.section_centre->y();
      break;
    }
  // Profiles: median z in 0.2 mm bins of x of the points within the band.
  const double bin = 2e-4;
  const int nbins = std::max(1, int(std::ceil((v.x1 - v.x0) / bin)));
  struct Prof {
    std::vector<double> z;  // NaN: empty bin
  };
  std::vector<std::vector<Prof>> profs(builds.size());
  double zmax = 0.002;
  for (std::size_t r = 0; r < builds.size(); ++r)
    for (const auto& c : builds[r].cycles) {
      std::vector<std::vector<float>> bins(nbins);
      if (c.scan_after_deposition)
        for (const auto& p : c.scan_after_deposition->points)
          if (std::isfinite(p.x) && std::isfinite(p.z) && std::abs(p.y - yc) <= o.section_band) {
            const int k = int(std::floor((p.x - v.x0) / bin));
            if (k >= 0 && k < nbins) bins[k].push_back(p.z);
          }
      Prof pr;
      pr.z.assign(nbins, std::nan(""));
      for (int k = 0; k < nbins; ++k)
        if (!bins[k].empty()) {
          auto mid = bins[k].begin() + bins[k].size() / 2;
          std::nth_element(bins[k].begin(), mid, bins[k].end());
          pr.z[k] = *mid;
          zmax = std::max(zmax, pr.z[k]);
        }
      if (c.has_report) zmax = std::max(zmax, c.nominal_top);
      profs[r].push_back(std::move(pr));
    }
  const double zstep = zmax > 0.012 ? 0.004 : 0.002;
  zmax = std::ceil((zmax + 0.001) / zstep) * zstep;
  double zmin = 0.0;

  const int w = 640, ml = 60, mr = 20, mt = 40;
  // Legend entries wrap into rows below the plot; the figure grows when more than two are needed.
  auto entry = [](const BuildFolderCycle& cy) {
    return "cycle " + std::to_string(cy.cycle) +
           (cy.has_report ? " (" + std::to_string(cy.nominal_layers) + " layers)" : "");
  };
  int legend_rows = 1;
  for (const auto& b : builds) {
    int x = ml, rows = 1;
    for (const auto& cy : b.cycles) {
      const int adv = 40 + textWidth(entry(cy), 0.38);
      if (x + adv > w - mr && x > ml) x = ml, ++rows;
      x += adv;
    }
    legend_rows = std::max(legend_rows, rows);
  }
  const int mb = 76 + 14 * std::max(2, legend_rows), h = 360 + mb;  // plot 320 px high
  const int n = std::max<int>(1, int(builds.size()));
  cv::Mat img(h, w * n, CV_8UC3, kWhite);
  for (std::size_t r = 0; r < builds.size(); ++r) {
    const BuildFolder& b = builds[r];
    const int x0 = int(r) * w;
    auto px = [&](double x, double z) {
      return cv::Point(x0 + ml + int(std::lround((x - v.x0) / (v.x1 - v.x0) * (w - ml - mr))),
                       h - mb - int(std::lround((z - zmin) / (zmax - zmin) * (h - mt - mb))));
    };
    // Axes, grid, ticks (mm).
    for (double z = zmin; z <= zmax + 1e-9; z += zstep) {
      cv::line(img, px(v.x0, z), px(v.x1, z), kLight, 1);
      label(img, formatMm(z, "%.0f"), px(v.x0, z) + cv::Point(-30, 4), 0.38);
    }
    const double xstep = (v.x1 - v.x0) > 0.03 ? 0.01 : 0.005;
    for (double x = std::ceil(v.x0 / xstep) * xstep; x <= v.x1 + 1e-9; x += xstep) {
      cv::line(img, px(x, zmin), px(x, zmax), kLight, 1);
      label(img, formatMm(x, "%.0f"), px(x, zmin) + cv::Point(-8, 18), 0.38);
    }
    cv::rectangle(img, px(v.x0, zmax), px(v.x1, zmin), kBlack, 1);
    label(img, "x (mm)", px(0.5 * (v.x0 + v.x1), zmin) + cv::Point(-20, 36), 0.42);
    label(img, "z (mm)", {x0 + 8, mt - 16}, 0.42);
    label(img,
          b.label + (b.complete ? "" : " (incomplete)") + ": XZ section at y = " + formatMm(yc, "%.1f") + " mm (+-" +
              formatMm(o.section_band, "%.1f") + " mm)",
          {x0 + ml, 16}, 0.48);
    double sx0 = v.x0, sx1 = v.x1;
    if (b.section_centre && b.section_size)
      sx0 = b.section_centre->x() - 0.5 * b.section_size->x(), sx1 = b.section_centre->x() + 0.5 * b.section_size->x();
    int legend_x = x0 + ml, legend_row = 0;
    for (std::size_t c = 0; c < b.cycles.size(); ++c) {
      const cv::Scalar col = cycleColour(c);
      const BuildFolderCycle& cy = b.cycles[c];
      if (cy.has_report) dashedLine(img, px(sx0, cy.nominal_top), px(sx1, cy.nominal_top), col);
      std::vector<cv::Point> line;
      auto flush = [&] {
        if (line.size() > 1)
          cv::polylines(img, line, false, col, 1, cv::LINE_AA);
        else if (line.size() == 1)
          cv::circle(img, line[0], 1, col, -1);
        line.clear();
      };
      int gap = 0;
      for (int k = 0; k < nbins; ++k) {
        const double z = profs[r][c].z[k];
        if (std::isnan(z)) {
          if (++gap > 3) flush();  // a hole longer than 0.6 mm is not bridged
          continue;
        }
        gap = 0;
        line.push_back(px(v.x0 + (k + 0.5) * bin, std::clamp(z, zmin, zmax)));
      }
      flush();
      // Legend entry.
      const std::string t = entry(cy);
      const int adv = 40 + textWidth(t, 0.38);
      if (legend_x + adv > x0 + w - mr && legend_x > x0 + ml) legend_x = x0 + ml, ++legend_row;
      const int ly = h - mb + 60 + 14 * legend_row;
      cv::line(img, {legend_x, ly - 4}, {legend_x + 18, ly - 4}, col, 2);
      label(img, t, {legend_x + 22, ly}, 0.38);
      legend_x += adv;
    }
    label(img, "solid: measured after the cycle's nominal layers; dashed: nominal top", {x0 + ml, h - 6}, 0.38, kGrey);
  }
  return img;
}

std::string encodePng(const cv::Mat& image) {
  std::vector<uchar> png;
  if (image.empty() || !cv::imencode(".png", image, png)) throw BuildFolderError("cannot encode the figure as PNG");
  return std::string(png.begin(), png.end());
}

}  // namespace laam
