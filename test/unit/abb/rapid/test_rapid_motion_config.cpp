// RapidMotion() is what `laam_experiment --motion rapid` runs when no --bridge-config is given:
// it must be the simulated cell's program options (config/bridge.yaml, read by the same reader
// as the RapidBridge) and controller motion (cell.launch's abb_controller_emulator flags).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "laam_correction/abb/rapid/rapid_print_config.hpp"
#include "laam_correction/io/yaml_param_source.hpp"
#include "laam_correction/twin/rapid_twin.hpp"

using namespace laam;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

void expectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose();
}

}  // namespace

TEST(RapidMotionConfig, DefaultsAreTheCellsBridgeConfig) {
  const RapidMotion motion;
  RapidPrintOptions file;  // bridge defaults, then the file, exactly as the RapidBridge does
  YamlParamSource src(std::string(LAAM_CONFIG_DIR) + "/bridge.yaml");
  readRapidPrintOptions(src, file, "bridge.yaml");
  const RapidPrintOptions& d = motion.program;
  expectNear(d.tool.head_offset, file.tool.head_offset);
  EXPECT_DOUBLE_EQ(d.tool.standoff, file.tool.standoff);
  EXPECT_LT(d.tool.orientation.angularDistance(file.tool.orientation), 1e-12);
  EXPECT_DOUBLE_EQ(d.tool.mass, file.tool.mass);
  expectNear(d.tool.centre_of_gravity, file.tool.centre_of_gravity);
  expectNear(d.tool.inertia, file.tool.inertia);
  expectNear(d.wobj.oframe.position, file.wobj.oframe.position);
  EXPECT_LT(d.wobj.oframe.orientation.angularDistance(file.wobj.oframe.orientation), 1e-12);
  EXPECT_EQ(d.wobj.ufmec, file.wobj.ufmec);
  EXPECT_EQ(d.laser_switching, file.laser_switching);
  EXPECT_DOUBLE_EQ(d.fine_point_dwell, file.fine_point_dwell);
  EXPECT_DOUBLE_EQ(d.travel_speed, file.travel_speed);
  EXPECT_EQ(d.laser_output, file.laser_output);
}

TEST(RapidMotionConfig, DefaultsAreTheCellsEmulatorMotion) {
  const RapidMotion motion;
  const std::string launch = readFile(std::string(LAAM_LAUNCH_DIR) + "/cell.launch");
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(launch, m, std::regex(R"(--acceleration\s+([0-9.eE+-]+)\s+--settle-time\s+([0-9.eE+-]+))")))
      << "cell.launch no longer passes --acceleration / --settle-time to abb_controller_emulator";
  EXPECT_DOUBLE_EQ(motion.controller.tcp_acceleration, std::stod(m[1]));
  EXPECT_DOUBLE_EQ(motion.controller.settle_time, std::stod(m[2]));
}

TEST(RapidMotionConfig, ReaderKeepsAbsentKeysAndRefusesBadValues) {
  RapidPrintOptions o;
  o.fine_point_dwell = 0.5;
  YamlParamSource partial(writeTemp("partial.yaml", "laser_switching: fine_points\ntool_offset: [0.0, 0.0, 0.3]\n"));
  readRapidPrintOptions(partial, o, "partial");
  EXPECT_EQ(o.laser_switching, RapidPrintOptions::LaserSwitching::FinePoints);
  EXPECT_DOUBLE_EQ(o.fine_point_dwell, 0.5);  // absent: unchanged
  EXPECT_DOUBLE_EQ(o.tool.head_offset.z(), 0.3);

  auto refuses = [](const std::string& name, const std::string& text) {
    RapidPrintOptions p;
    YamlParamSource src(writeTemp(name, text));
    EXPECT_THROW(readRapidPrintOptions(src, p, name), std::invalid_argument) << text;
  };
  refuses("switching.yaml", "laser_switching: sometimes\n");
  refuses("offset.yaml", "tool_offset: [0.0, 0.3]\n");
  refuses("quat.yaml", "tool_orientation: [0, 0, 0, 0]\n");
  refuses("type.yaml", "tool_mass: heavy\n");
  EXPECT_THROW(YamlParamSource(writeTemp("list.yaml", "- 1\n- 2\n")), std::invalid_argument);
  EXPECT_THROW(YamlParamSource("/nonexistent/bridge.yaml"), std::invalid_argument);
}
