// Deposition twin: a height map of substrate and part in the workpiece frame, grown by a
// powder-flow deposition model while the laser is on (docs/sensing_chain.md).
//
// Model: while the laser output is on, material arrives at the volumetric rate
//   Q = m_dot / rho * eta * (1 + heat_gain * H) * (1 + f(t))
// (m_dot powder mass flow, rho alloy density, eta catchment efficiency, H local heat index,
// f a seeded Ornstein-Uhlenbeck powder-flow fluctuation) and is spread over the melt-pool
// footprint (Gaussian, 1/e^2 diameter = beam diameter, cut at 3 sigma) around the laser TCP. Time spent
// at one spot (dwell at fine points, slow-down at track ends) therefore builds up material.
// Footprint cells more than capture_depth below the surface under the TCP get nothing (powder
// falling past a wall), and the melt pool (captured cells within the beam radius) relaxes toward
// its mean height with pool_levelling_time (surface tension), which keeps wall edges square.
// Units: metres, seconds, kilograms; workpiece frame, z up.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "laam_correction/geometry/geometry_types.hpp"
#include "laam_correction/planner/toolpath.hpp"
#include "laam_correction/planner/zigzag.hpp"

namespace laam {

/// Bilinear height of a row-major grid at (x, y), clamped to the nearest edge outside (m).
double sampleHeightGrid(const float* z, int width, int height, double resolution, double origin_x, double origin_y,
                        double x, double y);

/// Regular grid of surface heights; row-major (y rows, x columns), like laam_correction/HeightMap.
struct HeightGrid {
  double resolution = 1e-4;  // m per cell
  int width = 0;             // cells along x
  int height = 0;            // cells along y
  double origin_x = 0.0;     // m, x of the centre of cell (0, 0)
  double origin_y = 0.0;     // m, y of the centre of cell (0, 0)
  std::vector<float> z;      // m, width * height values

  /// Height of cell (ix, iy), m (no bounds check).
  float& at(int ix, int iy) { return z[static_cast<std::size_t>(iy) * width + ix]; }
  /// Height of cell (ix, iy), m (no bounds check).
  float at(int ix, int iy) const { return z[static_cast<std::size_t>(iy) * width + ix]; }
  /// x of the centre of column ix, m.
  double cellX(int ix) const { return origin_x + ix * resolution; }
  /// y of the centre of row iy, m.
  double cellY(int iy) const { return origin_y + iy * resolution; }
  /// True for a grid without cells.
  bool empty() const { return width <= 0 || height <= 0; }
  /// Bilinear height at (x, y); outside the grid the nearest edge value (clamped).
  double sample(double x, double y) const;
  /// Lowest height in the grid, m.
  double minZ() const;
  /// Highest height in the grid, m.
  double maxZ() const;
};

/// A flat grid covering [x_min, x_max] x [y_min, y_max] at height z0.
/// Throws std::invalid_argument for resolution <= 0, an empty or non-finite box.
HeightGrid makeHeightGrid(double x_min, double x_max, double y_min, double y_max, double resolution, double z0 = 0.0);

/// The deposition model's parameters (Table 1 and calibrated values), SI units.
struct DepositionParams {
  double powder_mass_flow = 7.7e-3 / 60.0;  // kg/s (Table 1: 7.7 g/min)
  double density = 8190.0;                  // kg/m^3 (Inconel 718, 8.19 g/cm^3)
  double catchment_efficiency = 0.586;      // dimensionless, fraction of the powder melted in (fitted: the
                                            // open loop on the paper's measure, docs/experiment.md)
  double beam_diameter = 0.002;             // m (Table 1), melt-pool footprint diameter
  double capture_window = 0.010;            // m: no deposit when the surface is farther than this
                                            // from the working plane (laser fired in the air)
  double capture_depth = 0.002;             // m: footprint cells lower than the surface under the TCP
                                            // by more than this get nothing (powder falling past a
                                            // wall, not coating it); 0 = off
  double pool_levelling_time = 0.1;         // s: time constant with which surface tension flattens
                                            // the melt pool (disc of the beam radius, captured cells
                                            // only); ~ the 0.1 s the pool spends over a point; 0 = off
  double focus_offset = 0.0;                // m, working plane = laser TCP z - focus_offset
  double heat_gain = 1.6;                   // 1/s (calibrated): relative extra catchment per second of recent
                                            // exposure (heat accumulation, e.g. at turnarounds)
  double heat_time_constant = 1.0;          // s, decay of the heat index
  double heat_radius = 0.002;               // m, neighbourhood over which recent exposure counts
  double flow_noise = 0.03;                 // dimensionless, stddev of the relative flow fluctuation
  double flow_noise_time = 0.5;             // s, correlation time of the fluctuation
  double max_step = 5e-5;                   // m, sub-step length when depositing along a move
  double max_dt = 2.5e-3;                   // s, sub-step duration (dwell is split too)
  std::uint32_t seed = 1;                   // powder-flow fluctuation seed
};

/// Nominal volumetric deposition rate m_dot / rho * eta, m^3/s.
double nominalDepositionRate(const DepositionParams& p);

/// The digital twin of the deposition: a height map the laser TCP's moves build up.
class DepositionTwin {
 public:
  /// Throws std::invalid_argument for an empty grid or a non-physical parameter.
  DepositionTwin(HeightGrid initial, const DepositionParams& params);

  /// The laser is on while the TCP moves linearly from a (time t0) to b (time t1); t1 >= t0.
  /// Dwell is a = b. Positions are laser TCP positions in the workpiece frame (m, s).
  void depositMove(const Point3& a, const Point3& b, double t0, double t1);

  /// Laser off for a while: only lets heat decay / flow fluctuation evolve (s).
  void idleUntil(double t);

  /// The current height map.
  const HeightGrid& map() const { return map_; }
  /// The parameters it was built with.
  const DepositionParams& params() const { return params_; }
  /// Volume deposited since construction or reset (m^3).
  double depositedVolume() const { return deposited_; }  // m^3 since construction / reset
  /// Time of the last deposit or idle (s).
  double time() const { return time_; }  // s, time of the last deposit / idle
  /// Starts again from an initial map (heat and flow state cleared).
  void reset(HeightGrid initial);

 private:
  void depositAt(const Point3& p, double dt);
  double heatAt(const Point2& p) const;
  void addHeat(const Point2& p, double dt);
  void levelPool(const Point3& p, float floor_z, double dt);

  HeightGrid map_;
  DepositionParams params_;
  double deposited_ = 0.0;
  double time_ = 0.0;
  bool have_time_ = false;
  // Heat index on a coarse grid (cells of heat_radius / 2), decayed lazily.
  double heat_cell_ = 0.001;
  int heat_w_ = 0, heat_h_ = 0;
  std::vector<double> heat_;        // s of exposure, valid at heat_stamp_
  std::vector<double> heat_stamp_;  // s
  // Flow fluctuation (Ornstein-Uhlenbeck), seeded.
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double flow_state_ = 0.0;
  std::vector<float> kernel_w_;          // scratch
  std::vector<std::size_t> pool_cells_;  // scratch
};

/// Nominal part top as a height function z(x, y), m.
using NominalSurface = std::function<double(double x, double y)>;

/// A prism: z_base + height inside the cross-section, z_base outside.
NominalSurface nominalPrism(const PolygonWithHoles& section, double z_base, double height);

/// Integrated absolute volume error  sum |z_map - z_nominal| * cell area  over the whole map, m^3.
double absoluteVolumeError(const HeightGrid& map, const NominalSurface& nominal);

/// Robot motion with fine points at both ends of every laser-on segment (ABB "fine" zones):
/// trapezoidal speed profile and a settling dwell with the laser on at each fine point.
struct MotionProfile {
  double acceleration = 0.5;        // m/s^2, effective path acceleration/deceleration (calibrated)
  double fine_point_dwell = 0.025;  // s (calibrated), dwell with the laser on at each end of a laser-on segment
  double travel_speed = 0.05;       // m/s, laser-off moves (used for time only)
};

/// Deposits one tool path on the twin starting at time t (s); returns the end time (s).
/// Laser-on segments deposit, laser-off segments only advance time.
double executeToolPath(DepositionTwin& twin, const ToolPath& path, const MotionProfile& motion, double t);

/// The paper's open-loop build (Sec. 4.1): a block of the given cross-section, nominal zigzag
/// layers (laam::zigzagGrid + laam::assembleToolPath), no correction.
struct OpenLoopBuild {
  PolygonWithHoles section = makeRectangle(0.0, 0.0, 0.030, 0.030);  // m, workpiece frame
  int layers = 32;
  double layer_height = 0.0005;          // m (Table 1)
  double print_speed = 0.02;             // m/s (Table 1)
  ZigzagParams zigzag{0.001, 1.0, 150};  // hatch 1 mm (Table 1), lines along ~y
  double margin = 0.005;                 // m, substrate beyond the section on each side in the map
  double resolution = 1e-4;              // m, height-map cell
  double inter_layer_time = 5.0;         // s, laser off between layers (heat decays)
};

/// The open-loop build's final map, volume error and times.
struct OpenLoopResult {
  HeightGrid map;
  double volume_error = 0.0;      // m^3, integrated absolute error against the nominal block
  double deposited_volume = 0.0;  // m^3
  double nominal_volume = 0.0;    // m^3
  double build_time = 0.0;        // s
};

/// Layer n (0-based) of the nominal build; the TCP (working plane) is at z = n * layer_height.
ToolPath nominalLayer(const OpenLoopBuild& build, int layer);

/// Builds the open-loop block on a fresh twin (the run the twin is calibrated against).
OpenLoopResult simulateOpenLoopBuild(const OpenLoopBuild& build, const DepositionParams& deposition,
                                     const MotionProfile& motion);

}  // namespace laam
