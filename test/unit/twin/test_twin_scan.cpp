// The twin scanned as the cell scans it (twin/twin_scan.hpp): scanner model + scan passes +
// hand-eye assembler, and the paper's measure on that scan.
#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/io/hand_eye_io.hpp"
#include "laam_correction/io/yaml_param_source.hpp"
#include "laam_correction/report/scan_volume_error.hpp"
#include "laam_correction/twin/twin_scan.hpp"

namespace laam_test {
namespace {

const std::vector<laam::PolygonWithHoles> kSquare{laam::makeRectangle(0, 0, 0.030, 0.030)};
const laam::Point3 kLo(-0.015, -0.015, 0), kHi(0.015, 0.015, 0);

// A 30 x 30 mm block of height top with a `step` higher half (x > 0) on a 40 x 40 mm substrate.
laam::HeightGrid block(double top, double step) {
  laam::HeightGrid g = laam::makeHeightGrid(-0.02, 0.02, -0.02, 0.02, 1e-4, 0.0);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (std::abs(g.cellX(ix)) <= 0.015 && std::abs(g.cellY(iy)) <= 0.015)
        g.at(ix, iy) = float(top + (g.cellX(ix) > 0 ? step : 0.0));
  return g;
}

laam::TwinScanParams idealSensor() {
  laam::TwinScanParams p;
  p.scanner.spatter_probability = p.scanner.dropout_probability = p.scanner.shiny_fraction = 0;
  p.scanner.noise_sigma = 0;
  return p;
}

TEST(TwinScan, SeesTheTopInTheWorkpieceFrameThroughTheHandEyeChain) {
  const laam::AssembledScan s = laam::scanTwin(block(0.016, 0.0), kLo, kHi, 0.016, idealSensor(), 1);
  ASSERT_TRUE(s.cloud);
  // One pass of 46 mm at 20 mm/s and 500 Hz: 1151 profiles of 640 points.
  EXPECT_EQ(s.counters.profiles_assembled, 1151u);
  const laam::ScanVolumeError e = laam::scanVolumeError(*s.cloud, kSquare, 0.016);
  EXPECT_LT(e.volume, 1e-9);  // < 1 mm^3: only the 2 um digits of the sensor
  EXPECT_NEAR(e.mean_height, 0.016, 5e-6);
  // A / N = the point pitch along the line (~50 mm / 640) x the profile spacing (40 um).
  EXPECT_NEAR(e.area_per_point, 0.050 / 640 * 4e-5, 0.15 * 0.050 / 640 * 4e-5);
}

TEST(TwinScan, AStepOnTheTopIsMeasuredWithItsVolume) {
  // Half the top 1 mm high: 450 mm^3, less what the triangulation shadow hides at the step.
  const laam::AssembledScan s = laam::scanTwin(block(0.016, 0.001), kLo, kHi, 0.016, idealSensor(), 1);
  EXPECT_NEAR(laam::scanVolumeError(*s.cloud, kSquare, 0.016).volume, 450e-9, 10e-9);
}

TEST(TwinScan, TheSensorsFaultsAreOnAndCostLittleOnAFlatTop) {
  const laam::AssembledScan s = laam::scanTwin(block(0.016, 0.0), kLo, kHi, 0.016, laam::TwinScanParams{}, 1);
  EXPECT_GT(s.counters.points_invalid, 0u);  // drop-outs and shiny spots
  const laam::ScanVolumeError e = laam::scanVolumeError(*s.cloud, kSquare, 0.016);
  EXPECT_GT(e.volume, 1e-9);  // noise and spatter are measured as error, as on the real part ...
  EXPECT_LT(e.volume, 8e-9);  // ... but a few mm^3 against the paper's 334.1 mm^3
}

TEST(TwinScan, DefaultsAreTheSimulatedCellsValues) {
  const laam::TwinScanParams p;
  laam::YamlParamSource sensor(std::string(LAAM_CONFIG_DIR) + "/sensor.yaml");
  auto expect = [](const laam::YamlParamSource& f, const char* key, double value) {
    double v = std::nan("");
    ASSERT_TRUE(f.get(key, v)) << key;
    EXPECT_DOUBLE_EQ(v, value) << key;
  };
  expect(sensor, "profile_rate", p.profile_rate);
  expect(sensor, "noise_sigma", p.scanner.noise_sigma);
  expect(sensor, "z_digit", p.scanner.z_digit);
  expect(sensor, "spatter_probability", p.scanner.spatter_probability);
  expect(sensor, "spatter_max_height", p.scanner.spatter_max_height);
  expect(sensor, "dropout_probability", p.scanner.dropout_probability);
  expect(sensor, "shiny_fraction", p.scanner.shiny_fraction);
  expect(sensor, "shiny_spot_size", p.scanner.shiny_spot_size);
  expect(sensor, "shiny_dropout_probability", p.scanner.shiny_dropout_probability);
  expect(sensor, "camera_y", p.scanner.camera_y);
  int resolution = 0;
  ASSERT_TRUE(sensor.get("resolution", resolution));
  EXPECT_EQ(resolution, p.scanner.resolution);
  laam::YamlParamSource cell(std::string(LAAM_CONFIG_DIR) + "/cell.yaml");
  expect(cell, "scan_height", p.passes.height);
  expect(cell, "scan_margin", p.passes.margin);
  expect(cell, "scan_width", p.passes.width);
  expect(cell, "scan_speed", p.passes.speed);
  const laam::Pose he = laam::readHandEyeYaml(std::string(LAAM_CONFIG_DIR) + "/hand_eye.yaml");
  EXPECT_TRUE(he.isApprox(p.hand_eye, 1e-12));
}

}  // namespace
}  // namespace laam_test
