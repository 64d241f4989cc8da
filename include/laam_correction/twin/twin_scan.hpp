// The twin's part scanned the way the cell scans it, offline: the sensor sweeps the scan passes
// of the CellSupervisor (cell/scan_pass.hpp) at the scan speed, one profile every 1 / profile_rate,
// each profile ray-cast by the scanCONTROL model (sensing/scanner_model.hpp, with its noise and
// faults), and the profiles are placed by the hand-eye assembler (sensing/hand_eye.hpp, Eq. 1)
// from the flange pose T_R^E = T_R^S (T_E^S)^-1. This is the final on-machine scan the paper's
// measure (report/scan_volume_error.hpp) is taken on. Defaults = the simulated cell's values
// (config/sensor.yaml, config/cell.yaml scan_*, config/hand_eye.yaml; test_twin_scan checks
// them against those files). ROS-free; SI units (m, s, Hz).
#pragma once

#include <cstdint>

#include "laam_correction/cell/scan_pass.hpp"
#include "laam_correction/sensing/hand_eye.hpp"
#include "laam_correction/sensing/scanner_model.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// How the cell scans: the sensor, its profile rate, the passes, the hand-eye transform.
struct TwinScanParams {
  ScannerParams scanner;      // the scanCONTROL model, with config/sensor.yaml's faults (below)
  double profile_rate = 500;  // Hz (config/sensor.yaml profile_rate)
  ScanPassParams passes;      // config/cell.yaml scan_height, scan_margin, scan_width, scan_speed
  AssemblerParams assembler;  // measuring range the assembler keeps (70..120 mm)
  Pose hand_eye;              // T_E^S, sensor in the flange frame (config/hand_eye.yaml)
  /// The simulated cell's values: sensor.yaml's spatter 0.001, drop-outs 0.005, shiny spots 2 %
  /// of 0.5 mm with 0.9 drop-out, 4 um noise, 2 um digits; hand_eye.yaml's nominal transform.
  TwinScanParams();
};

/// Scans the map over the box lo..hi (m, workpiece frame; the part's footprint) with the sensor
/// at top + passes.height, pointing down (sensor z = -z, line along x); faults seeded with seed.
/// Throws std::invalid_argument for bad pass parameters or a profile rate outside (0, max].
AssembledScan scanTwin(const HeightGrid& map, const Point3& lo, const Point3& hi, double top,
                       const TwinScanParams& params, std::uint32_t seed);

}  // namespace laam
