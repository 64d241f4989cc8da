#include "laam_correction/twin/deposition_twin.hpp"
#include "laam_correction/cad/nominal_paths.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "laam_correction/planner/toolpath_assembly.hpp"

namespace laam {

namespace {

bool finite(double v) { return std::isfinite(v); }

bool insideRing(const Ring& r, double x, double y) {
  bool inside = false;
  const auto& v = r.vertices;
  for (std::size_t i = 0, n = v.size(), j = n - 1; i < n; j = i++) {
    if ((v[i].y() > y) != (v[j].y() > y)) {
      const double xi = v[j].x() + (y - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y());
      if (x < xi) inside = !inside;
    }
  }
  return inside;
}

}  // namespace

double sampleHeightGrid(const float* zs, int width, int height, double resolution, double origin_x, double origin_y,
                        double x, double y) {
  if (width <= 0 || height <= 0) return 0.0;
  auto at = [&](int ix, int iy) { return double(zs[std::size_t(iy) * width + ix]); };
  double fx = std::clamp((x - origin_x) / resolution, 0.0, double(width - 1));
  double fy = std::clamp((y - origin_y) / resolution, 0.0, double(height - 1));
  const int ix = std::min(int(fx), std::max(0, width - 2));
  const int iy = std::min(int(fy), std::max(0, height - 2));
  const double u = width > 1 ? fx - ix : 0.0, v = height > 1 ? fy - iy : 0.0;
  const int ix1 = std::min(ix + 1, width - 1), iy1 = std::min(iy + 1, height - 1);
  return (1 - v) * ((1 - u) * at(ix, iy) + u * at(ix1, iy)) + v * ((1 - u) * at(ix, iy1) + u * at(ix1, iy1));
}

double HeightGrid::sample(double x, double y) const {
  return sampleHeightGrid(z.data(), width, height, resolution, origin_x, origin_y, x, y);
}

double HeightGrid::minZ() const { return z.empty() ? 0.0 : *std::min_element(z.begin(), z.end()); }
double HeightGrid::maxZ() const { return z.empty() ? 0.0 : *std::max_element(z.begin(), z.end()); }

HeightGrid makeHeightGrid(double x_min, double x_max, double y_min, double y_max, double resolution, double z0) {
  if (!(resolution > 0) || !finite(resolution) || !finite(x_min) || !finite(x_max) || !finite(y_min) ||
      !finite(y_max) || !finite(z0))
    throw std::invalid_argument("height grid: resolution must be > 0 and every bound finite");
  if (!(x_max > x_min) || !(y_max > y_min))
    throw std::invalid_argument("height grid: empty box (need x_max > x_min and y_max > y_min)");
  HeightGrid g;
  g.resolution = resolution;
  g.width = int(std::floor((x_max - x_min) / resolution + 1e-9)) + 1;
  g.height = int(std::floor((y_max - y_min) / resolution + 1e-9)) + 1;
  g.origin_x = x_min;
  g.origin_y = y_min;
  g.z.assign(std::size_t(g.width) * g.height, float(z0));
  return g;
}

double nominalDepositionRate(const DepositionParams& p) {
  return p.powder_mass_flow / p.density * p.catchment_efficiency;
}

DepositionTwin::DepositionTwin(HeightGrid initial, const DepositionParams& params)
    : params_(params), rng_(params.seed) {
  const auto& p = params_;
  if (!(p.powder_mass_flow >= 0) || !(p.density > 0) || !(p.catchment_efficiency >= 0) ||
      !(p.catchment_efficiency <= 1) || !(p.beam_diameter > 0) || !(p.capture_window > 0) || !(p.capture_depth >= 0) ||
      !(p.pool_levelling_time >= 0) || !(p.heat_gain >= 0) || !(p.heat_time_constant > 0) || !(p.heat_radius > 0) ||
      !(p.flow_noise >= 0) || !(p.flow_noise_time > 0) || !(p.max_step > 0) || !(p.max_dt > 0) ||
      !finite(p.focus_offset))
    throw std::invalid_argument(
        "deposition twin: need powder_mass_flow >= 0, density > 0, 0 <= catchment_efficiency <= 1, "
        "beam_diameter, capture_window, heat_time_constant, heat_radius, flow_noise_time, max_step, "
        "max_dt > 0, heat_gain >= 0, flow_noise >= 0, capture_depth >= 0, pool_levelling_time >= 0");
  reset(std::move(initial));
}

void DepositionTwin::reset(HeightGrid initial) {
  if (initial.empty() || initial.z.size() != std::size_t(initial.width) * initial.height || !(initial.resolution > 0))
    throw std::invalid_argument("deposition twin: empty or inconsistent height grid");
  map_ = std::move(initial);
  deposited_ = 0.0;
  time_ = 0.0;
  have_time_ = false;
  heat_cell_ = params_.heat_radius / 2.0;
  const double sx = map_.width * map_.resolution, sy = map_.height * map_.resolution;
  heat_w_ = int(std::ceil(sx / heat_cell_)) + 1;
  heat_h_ = int(std::ceil(sy / heat_cell_)) + 1;
  heat_.assign(std::size_t(heat_w_) * heat_h_, 0.0);
  heat_stamp_.assign(heat_.size(), 0.0);
  flow_state_ = 0.0;
  rng_.seed(params_.seed);
}

double DepositionTwin::heatAt(const Point2& p) const {
  if (params_.heat_gain <= 0) return 0.0;
  const int cx = int(std::floor((p.x() - map_.origin_x) / heat_cell_));
  const int cy = int(std::floor((p.y() - map_.origin_y) / heat_cell_));
  const int r = int(std::ceil(params_.heat_radius / heat_cell_));
  double sum = 0.0;
  for (int iy = std::max(0, cy - r); iy <= std::min(heat_h_ - 1, cy + r); ++iy)
    for (int ix = std::max(0, cx - r); ix <= std::min(heat_w_ - 1, cx + r); ++ix) {
      const double dx = (ix - cx) * heat_cell_, dy = (iy - cy) * heat_cell_;
      if (dx * dx + dy * dy > params_.heat_radius * params_.heat_radius) continue;
      const std::size_t i = std::size_t(iy) * heat_w_ + ix;
      sum += heat_[i] * std::exp(-(time_ - heat_stamp_[i]) / params_.heat_time_constant);
    }
  return sum;
}

void DepositionTwin::addHeat(const Point2& p, double dt) {
  if (params_.heat_gain <= 0) return;
  const int cx = int(std::floor((p.x() - map_.origin_x) / heat_cell_));
  const int cy = int(std::floor((p.y() - map_.origin_y) / heat_cell_));
  if (cx < 0 || cy < 0 || cx >= heat_w_ || cy >= heat_h_) return;
  const std::size_t i = std::size_t(cy) * heat_w_ + cx;
  heat_[i] = heat_[i] * std::exp(-(time_ - heat_stamp_[i]) / params_.heat_time_constant) + dt;
  heat_stamp_[i] = time_;
}

void DepositionTwin::idleUntil(double t) {
  if (!finite(t)) throw std::invalid_argument("deposition twin: non-finite time");
  if (have_time_ && t > time_ && params_.flow_noise > 0) {
    const double a = std::exp(-(t - time_) / params_.flow_noise_time);
    flow_state_ = flow_state_ * a + params_.flow_noise * std::sqrt(1 - a * a) * normal_(rng_);
  }
  if (!have_time_ || t > time_) time_ = t;
  have_time_ = true;
}

void DepositionTwin::depositAt(const Point3& p, double dt) {
  const double res = map_.resolution;
  // Capture gate: material only joins the surface near the working plane.
  const double plane = p.z() - params_.focus_offset;
  const double pool = map_.sample(p.x(), p.y());
  if (std::abs(pool - plane) > params_.capture_window) return;
  // Powder landing on a cell far below the melt pool (beside a wall) falls past it: lost.
  const float floor_z =
      params_.capture_depth > 0 ? float(pool - params_.capture_depth) : -std::numeric_limits<float>::infinity();
  const double flow = std::max(0.0, 1.0 + flow_state_);
  const double heat = 1.0 + params_.heat_gain * heatAt(p.head<2>());
  const double volume = nominalDepositionRate(params_) * flow * heat * dt;
  addHeat(p.head<2>(), dt);
  if (volume <= 0) return;
  // Gaussian footprint, 1/e^2 diameter = beam diameter (sigma = D/4), truncated at 3 sigma.
  const double sigma = params_.beam_diameter / 4.0, R = 3.0 * sigma, R2 = R * R;
  const double inv2s2 = 1.0 / (2.0 * sigma * sigma);
  const int x0 = std::max(0, int(std::ceil((p.x() - R - map_.origin_x) / res)));
  const int x1 = std::min(map_.width - 1, int(std::floor((p.x() + R - map_.origin_x) / res)));
  const int y0 = std::max(0, int(std::ceil((p.y() - R - map_.origin_y) / res)));
  const int y1 = std::min(map_.height - 1, int(std::floor((p.y() + R - map_.origin_y) / res)));
  if (x1 < x0 || y1 < y0) return;  // footprint entirely off the map: the powder is lost
  // Weights normalised on the discrete footprint, so the volume is exact at any resolution;
  // cells off the map lose their share (powder falling beside the substrate).
  const int nw = x1 - x0 + 1;
  kernel_w_.assign(std::size_t(nw) * (y1 - y0 + 1), 0.0f);
  double full = 0.0;
  {
    const int fx0 = int(std::ceil((p.x() - R - map_.origin_x) / res));
    const int fx1 = int(std::floor((p.x() + R - map_.origin_x) / res));
    const int fy0 = int(std::ceil((p.y() - R - map_.origin_y) / res));
    const int fy1 = int(std::floor((p.y() + R - map_.origin_y) / res));
    for (int iy = fy0; iy <= fy1; ++iy)
      for (int ix = fx0; ix <= fx1; ++ix) {
        const double dx = map_.origin_x + ix * res - p.x(), dy = map_.origin_y + iy * res - p.y();
        const double r2 = dx * dx + dy * dy;
        if (r2 > R2) continue;
        const double w = std::exp(-r2 * inv2s2);
        full += w;
        if (ix >= x0 && ix <= x1 && iy >= y0 && iy <= y1) kernel_w_[std::size_t(iy - y0) * nw + (ix - x0)] = float(w);
      }
  }
  if (full <= 0) {  // footprint smaller than a cell: put it all in the nearest cell
    const int ix = int(std::lround((p.x() - map_.origin_x) / res));
    const int iy = int(std::lround((p.y() - map_.origin_y) / res));
    if (ix < 0 || iy < 0 || ix >= map_.width || iy >= map_.height) return;
    map_.at(ix, iy) += float(volume / (res * res));
    deposited_ += volume;
    return;
  }
  const double scale = volume / (full * res * res);
  double added = 0.0;
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) {
      const float w = kernel_w_[std::size_t(iy - y0) * nw + (ix - x0)];
      if (w <= 0 || map_.at(ix, iy) < floor_z) continue;
      map_.at(ix, iy) += float(scale * w);
      added += w;
    }
  deposited_ += scale * added * res * res;
  levelPool(p, floor_z, dt);
}

void DepositionTwin::levelPool(const Point3& p, float floor_z, double dt) {
  // Surface tension flattens the liquid pool: captured cells under the melt pool (disc of the
  // beam radius) relax toward their mean height. Toward the plain mean, so volume is conserved.
  if (!(params_.pool_levelling_time > 0)) return;
  const double res = map_.resolution, R = params_.beam_diameter / 2.0, R2 = R * R;
  const int x0 = std::max(0, int(std::ceil((p.x() - R - map_.origin_x) / res)));
  const int x1 = std::min(map_.width - 1, int(std::floor((p.x() + R - map_.origin_x) / res)));
  const int y0 = std::max(0, int(std::ceil((p.y() - R - map_.origin_y) / res)));
  const int y1 = std::min(map_.height - 1, int(std::floor((p.y() + R - map_.origin_y) / res)));
  pool_cells_.clear();
  double sum = 0.0;
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) {
      const double dx = map_.cellX(ix) - p.x(), dy = map_.cellY(iy) - p.y();
      if (dx * dx + dy * dy > R2) continue;
      const std::size_t i = std::size_t(iy) * map_.width + ix;
      if (map_.z[i] < floor_z) continue;
      pool_cells_.push_back(i);
      sum += map_.z[i];
    }
  if (pool_cells_.size() < 2) return;
  const double mean = sum / double(pool_cells_.size());
  const double beta = 1.0 - std::exp(-dt / params_.pool_levelling_time);
  for (std::size_t i : pool_cells_) map_.z[i] += float(beta * (mean - map_.z[i]));
}

void DepositionTwin::depositMove(const Point3& a, const Point3& b, double t0, double t1) {
  if (!a.allFinite() || !b.allFinite() || !finite(t0) || !finite(t1))
    throw std::invalid_argument("deposition twin: non-finite move");
  if (t1 < t0) throw std::invalid_argument("deposition twin: move ends before it starts");
  idleUntil(t0);
  const double len = (b - a).norm(), dur = t1 - t0;
  if (dur <= 0) return;  // no time at the spot: no material
  const int n = std::max({1, int(std::ceil(len / params_.max_step)), int(std::ceil(dur / params_.max_dt))});
  const double dt = dur / n;
  for (int k = 0; k < n; ++k) {
    const Point3 p = a + (b - a) * ((k + 0.5) / n);
    idleUntil(t0 + (k + 0.5) * dt);
    depositAt(p, dt);
  }
  idleUntil(t1);
}

NominalSurface nominalPrism(const PolygonWithHoles& section, double z_base, double height) {
  return [section, z_base, height](double x, double y) {
    if (!insideRing(section.outer, x, y)) return z_base;
    for (const Ring& h : section.holes)
      if (insideRing(h, x, y)) return z_base;
    return z_base + height;
  };
}

double absoluteVolumeError(const HeightGrid& map, const NominalSurface& nominal) {
  double sum = 0.0;
  for (int iy = 0; iy < map.height; ++iy)
    for (int ix = 0; ix < map.width; ++ix)
      sum += std::abs(double(map.at(ix, iy)) - nominal(map.cellX(ix), map.cellY(iy)));
  return sum * map.resolution * map.resolution;
}

double executeToolPath(DepositionTwin& twin, const ToolPath& path, const MotionProfile& motion, double t) {
  if (!(motion.acceleration > 0) || !(motion.fine_point_dwell >= 0) || !(motion.travel_speed > 0))
    throw std::invalid_argument("motion profile: need acceleration > 0, fine_point_dwell >= 0, travel_speed > 0");
  const double max_dt = twin.params().max_dt;
  // Consecutive collinear laser-on segments are one robot move (the planner splits lines where
  // they cross region edges); fine points, hence stops, are only where a move ends.
  std::vector<ToolSegment> moves;
  for (const ToolSegment& s : path.segments) {
    if (!moves.empty() && s.laser_on && moves.back().laser_on && (moves.back().end - s.start).norm() < 1e-9 &&
        std::abs(moves.back().speed - s.speed) < 1e-12) {
      const Point3 d0 = moves.back().end - moves.back().start, d1 = s.end - s.start;
      if (d0.norm() > 0 && d1.norm() > 0 && d0.normalized().dot(d1.normalized()) > 1.0 - 1e-9) {
        moves.back().end = s.end;
        continue;
      }
    }
    moves.push_back(s);
  }
  for (const ToolSegment& s : moves) {
    const double L = (s.end - s.start).norm();
    if (!s.laser_on) {
      t += L / motion.travel_speed;
      twin.idleUntil(t);
      continue;
    }
    if (!(s.speed > 0)) throw std::invalid_argument("tool path: laser-on segment with speed <= 0");
    const double a = motion.acceleration;
    // Trapezoidal (or triangular) speed profile from rest to rest.
    const double v = std::min(s.speed, std::sqrt(a * L));
    const double ta = v / a, sa = 0.5 * v * ta;
    const double tc = L > 2 * sa ? (L - 2 * sa) / v : 0.0;
    const double T = 2 * ta + tc;
    auto pos = [&](double tau) {
      double d;
      if (tau < ta)
        d = 0.5 * a * tau * tau;
      else if (tau < ta + tc)
        d = sa + v * (tau - ta);
      else {
        const double r = std::max(0.0, T - tau);
        d = L - 0.5 * a * r * r;
      }
      return L > 0 ? Point3(s.start + (s.end - s.start) * (d / L)) : s.start;
    };
    if (motion.fine_point_dwell > 0) {
      twin.depositMove(s.start, s.start, t, t + motion.fine_point_dwell);
      t += motion.fine_point_dwell;
    }
    const int n = std::max(1, int(std::ceil(T / max_dt)));
    Point3 prev = s.start;
    for (int k = 1; k <= n; ++k) {
      const double tau = T * k / n;
      const Point3 p = pos(tau);
      twin.depositMove(prev, p, t + T * (k - 1) / n, t + tau);
      prev = p;
    }
    t += T;
    if (motion.fine_point_dwell > 0) {
      twin.depositMove(s.end, s.end, t, t + motion.fine_point_dwell);
      t += motion.fine_point_dwell;
    }
  }
  return t;
}

ToolPath nominalLayer(const OpenLoopBuild& build, int layer) {
  // The same nominal hatch the build runner deposits (nominal_paths), one direction throughout.
  NominalPathParams p;
  p.zigzag = build.zigzag;
  p.layer_height = build.layer_height;
  p.print_speed = build.print_speed;
  return nominalLayerPath({build.section}, layer * build.layer_height, layer, 0.0, p);
}

OpenLoopResult simulateOpenLoopBuild(const OpenLoopBuild& build, const DepositionParams& deposition,
                                     const MotionProfile& motion) {
  if (build.layers < 0 || !(build.layer_height > 0) || !(build.margin >= 0) || build.section.outer.vertices.size() < 3)
    throw std::invalid_argument("open-loop build: need layers >= 0, layer_height > 0, margin >= 0 and a section");
  Point2 lo = build.section.outer.vertices.front(), hi = lo;
  for (const auto& v : build.section.outer.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  DepositionTwin twin(makeHeightGrid(lo.x() - build.margin, hi.x() + build.margin, lo.y() - build.margin,
                                     hi.y() + build.margin, build.resolution, 0.0),
                      deposition);
  double t = 0.0;
  for (int n = 0; n < build.layers; ++n) {
    t = executeToolPath(twin, nominalLayer(build, n), motion, t);
    t += build.inter_layer_time;
    twin.idleUntil(t);
  }
  OpenLoopResult r;
  const double H = build.layers * build.layer_height;
  r.volume_error = absoluteVolumeError(twin.map(), nominalPrism(build.section, 0.0, H));
  r.deposited_volume = twin.depositedVolume();
  r.nominal_volume = area(build.section) * H;
  r.build_time = t;
  r.map = twin.map();
  return r;
}

}  // namespace laam
