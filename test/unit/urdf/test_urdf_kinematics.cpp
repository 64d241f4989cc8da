// test_urdf_kinematics.cpp - kinematic sanity checks for urdf/laam_cell.urdf.
//
// Plain gtest, no ROS node. Uses kdl_parser (URDF -> KDL::Tree), orocos KDL
// forward kinematics and urdfdom (joint limits).
//
// URDF path resolution (first hit wins):
//   1. command-line argument  --urdf=<path>  or a plain first argument
//   2. environment variable   LAAM_URDF_PATH
//   3. compile definition     LAAM_URDF_PATH="..."
//
// Reference data: ABB IRB 4400/60 product specification (working range figure):
//   wrist centre (intersection of axes 4, 5, 6) at all axes 0      : X 1080, Z 1720 mm
//   wrist centre at axis 2 = +95 deg, axis 3 = -60 deg             : X 1894, Z  221 mm
// These two poses fix the signs of joint_2 / joint_3: flipping either axis moves
// the second wrist position by metres, so the test fails.

#include <gtest/gtest.h>

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace {

std::string g_urdf_path;  // resolved in main()

constexpr double kDeg = M_PI / 180.0;

std::string resolveUrdfPath(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--urdf=", 0) == 0) return a.substr(7);
    if (!a.empty() && a[0] != '-') return a;
  }
  if (const char* env = std::getenv("LAAM_URDF_PATH")) {
    if (*env) return env;
  }
#ifdef LAAM_URDF_PATH
  return LAAM_URDF_PATH;
#else
  return "urdf/laam_cell.urdf";
#endif
}

class UrdfKinematics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ifstream f(g_urdf_path);
    file_ok_ = f.good();
    if (!file_ok_) return;
    tree_ok_ = kdl_parser::treeFromFile(g_urdf_path, tree_);
    model_ = urdf::parseURDFFile(g_urdf_path);
  }

  void SetUp() override {
    ASSERT_TRUE(file_ok_) << "cannot open URDF '" << g_urdf_path << "'";
    ASSERT_TRUE(tree_ok_) << "kdl_parser failed on '" << g_urdf_path << "'";
    ASSERT_TRUE(model_) << "urdfdom failed on '" << g_urdf_path << "'";
  }

  static KDL::Chain chain(const std::string& root, const std::string& tip) {
    KDL::Chain c;
    EXPECT_TRUE(tree_.getChain(root, tip, c)) << "no chain " << root << " -> " << tip;
    return c;
  }

  static std::vector<std::string> jointNames(const KDL::Chain& c) {
    std::vector<std::string> names;
    for (unsigned i = 0; i < c.getNrOfSegments(); ++i) {
      const KDL::Joint& j = c.getSegment(i).getJoint();
      if (j.getType() != KDL::Joint::None) names.push_back(j.getName());
    }
    return names;
  }

  // Frame of the segment (link) named `link` in chain `c` for joint values `q`.
  static KDL::Frame fkToLink(const KDL::Chain& c, const KDL::JntArray& q, const std::string& link) {
    int seg_nr = -1;
    for (unsigned i = 0; i < c.getNrOfSegments(); ++i) {
      if (c.getSegment(i).getName() == link) seg_nr = static_cast<int>(i) + 1;
    }
    EXPECT_GT(seg_nr, 0) << "link " << link << " not in chain";
    KDL::Frame f = KDL::Frame::Identity();
    if (seg_nr <= 0) return f;
    KDL::ChainFkSolverPos_recursive fk(c);
    EXPECT_GE(fk.JntToCart(q, f, seg_nr), 0);
    return f;
  }

  // Robot joint vector from ABB axis angles in degrees.
  static KDL::JntArray abbAxes(double a1, double a2, double a3, double a4, double a5, double a6) {
    KDL::JntArray q(6);
    const double a[6] = {a1, a2, a3, a4, a5, a6};
    for (int i = 0; i < 6; ++i) q(i) = a[i] * kDeg;
    return q;
  }

  static bool file_ok_;
  static bool tree_ok_;
  static KDL::Tree tree_;
  static urdf::ModelInterfaceSharedPtr model_;
};

bool UrdfKinematics::file_ok_ = false;
bool UrdfKinematics::tree_ok_ = false;
KDL::Tree UrdfKinematics::tree_;
urdf::ModelInterfaceSharedPtr UrdfKinematics::model_;

// ---------------------------------------------------------------------------

TEST_F(UrdfKinematics, RobotChainHasSixJointsInOrder) {
  const KDL::Chain c = chain("base_link", "tool0");
  ASSERT_EQ(c.getNrOfJoints(), 6u);
  const std::vector<std::string> expected = {"joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"};
  EXPECT_EQ(jointNames(c), expected);
}

TEST_F(UrdfKinematics, WristCentreAtZeroMatchesAbbData) {
  const KDL::Chain c = chain("base_link", "tool0");
  ASSERT_EQ(c.getNrOfJoints(), 6u);
  const KDL::Frame wc = fkToLink(c, abbAxes(0, 0, 0, 0, 0, 0), "link_5");
  EXPECT_NEAR(wc.p.x() * 1000.0, 1080.0, 1.0);
  EXPECT_NEAR(wc.p.y() * 1000.0, 0.0, 1.0);
  EXPECT_NEAR(wc.p.z() * 1000.0, 1720.0, 1.0);
}

TEST_F(UrdfKinematics, WristCentreAtAxis2Plus95Axis3Minus60MatchesAbbData) {
  const KDL::Chain c = chain("base_link", "tool0");
  ASSERT_EQ(c.getNrOfJoints(), 6u);
  const KDL::Frame wc = fkToLink(c, abbAxes(0, 95, -60, 0, 0, 0), "link_5");
  EXPECT_NEAR(wc.p.x() * 1000.0, 1894.0, 2.0);
  EXPECT_NEAR(wc.p.y() * 1000.0, 0.0, 1.0);
  EXPECT_NEAR(wc.p.z() * 1000.0, 221.0, 2.0);
}

TEST_F(UrdfKinematics, WristCentreInvariantUnderWristAxes) {
  // Axes 4, 5, 6 intersect at the wrist centre: moving them must not move it.
  const KDL::Chain c = chain("base_link", "tool0");
  ASSERT_EQ(c.getNrOfJoints(), 6u);
  const KDL::Frame a = fkToLink(c, abbAxes(10, 20, -15, 0, 0, 0), "link_5");
  const KDL::Frame b = fkToLink(c, abbAxes(10, 20, -15, 70, -45, 120), "link_5");
  EXPECT_NEAR((a.p - b.p).Norm(), 0.0, 1e-9);
}

TEST_F(UrdfKinematics, FlangeAtZeroAndAxisSigns) {
  const KDL::Chain c = chain("base_link", "tool0");
  ASSERT_EQ(c.getNrOfJoints(), 6u);

  // Zero pose: flange 140 mm ahead of the wrist centre, tool0 aligned with base.
  const KDL::Frame f0 = fkToLink(c, abbAxes(0, 0, 0, 0, 0, 0), "tool0");
  EXPECT_NEAR(f0.p.x(), 1.220, 1e-6);
  EXPECT_NEAR(f0.p.y(), 0.0, 1e-6);
  EXPECT_NEAR(f0.p.z(), 1.720, 1e-6);
  EXPECT_NEAR((f0.M.UnitX() - KDL::Vector(1, 0, 0)).Norm(), 0.0, 1e-9);
  EXPECT_NEAR((f0.M.UnitZ() - KDL::Vector(0, 0, 1)).Norm(), 0.0, 1e-9);

  // ABB axis 5 = +90 deg turns the flange normal (tool0 +x) straight down.
  const KDL::Frame f5 = fkToLink(c, abbAxes(0, 0, 0, 0, 90, 0), "tool0");
  EXPECT_NEAR(f5.p.x(), 1.080, 1e-6);
  EXPECT_NEAR(f5.p.z(), 1.720 - 0.140, 1e-6);
  EXPECT_NEAR((f5.M.UnitX() - KDL::Vector(0, 0, -1)).Norm(), 0.0, 1e-9);

  // ABB axis 1 positive = counter-clockwise seen from above: wrist moves to +y.
  const KDL::Frame f1 = fkToLink(c, abbAxes(90, 0, 0, 0, 0, 0), "link_5");
  EXPECT_NEAR(f1.p.x(), 0.0, 1e-6);
  EXPECT_NEAR(f1.p.y(), 1.080, 1e-6);
}

TEST_F(UrdfKinematics, JointLimitsMatchDatasheet) {
  struct Lim {
    double lower_deg, upper_deg, vel_deg_s;
  };
  // Robot: ABB IRB 4400/60. Positioner: ABB IRBP A as modelled in the URDF.
  const std::map<std::string, Lim> expected = {
      {"joint_1", {-165, 165, 150}},
      {"joint_2", {-70, 95, 120}},
      {"joint_3", {-60, 65, 120}},
      {"joint_4", {-200, 200, 225}},
      {"joint_5", {-120, 120, 250}},
      {"joint_6", {-400, 400, 330}},
      {"positioner_joint_1", {-135, 135, 150}},
      {"positioner_joint_2", {-360, 360, 180}},
  };
  for (const auto& kv : expected) {
    SCOPED_TRACE(kv.first);
    const urdf::JointConstSharedPtr j = model_->getJoint(kv.first);
    ASSERT_TRUE(j) << "joint " << kv.first << " missing";
    EXPECT_EQ(j->type, urdf::Joint::REVOLUTE);
    ASSERT_TRUE(j->limits);
    EXPECT_NEAR(j->limits->lower, kv.second.lower_deg * kDeg, 1e-5);
    EXPECT_NEAR(j->limits->upper, kv.second.upper_deg * kDeg, 1e-5);
    EXPECT_NEAR(j->limits->velocity, kv.second.vel_deg_s * kDeg, 1e-5);
    EXPECT_GT(j->limits->effort, 0.0);
  }
}

TEST_F(UrdfKinematics, LaserTcpChainExists) {
  const KDL::Chain c = chain("tool0", "laser_tcp");
  ASSERT_EQ(c.getNrOfSegments(), 1u);
  EXPECT_EQ(c.getNrOfJoints(), 0u);
  const KDL::Frame f = fkToLink(c, KDL::JntArray(0), "laser_tcp");
  // Focus on the flange normal, beam direction (laser_tcp z) == tool0 +x.
  EXPECT_GT(f.p.x(), 0.2);
  EXPECT_LT(f.p.x(), 0.6);
  EXPECT_NEAR(f.p.y(), 0.0, 1e-9);
  EXPECT_NEAR(f.p.z(), 0.0, 1e-9);
  EXPECT_NEAR((f.M.UnitZ() - KDL::Vector(1, 0, 0)).Norm(), 0.0, 1e-6);
}

TEST_F(UrdfKinematics, ScancontrolChainExistsAndLooksAtPart) {
  const KDL::Chain c = chain("tool0", "scancontrol");
  ASSERT_EQ(c.getNrOfSegments(), 1u);
  EXPECT_EQ(c.getNrOfJoints(), 0u);
  const KDL::Frame s = fkToLink(c, KDL::JntArray(0), "scancontrol");
  const KDL::Frame t = fkToLink(chain("tool0", "laser_tcp"), KDL::JntArray(0), "laser_tcp");

  // Sensor z parallel to the beam, towards the part.
  EXPECT_NEAR((s.M.UnitZ() - KDL::Vector(1, 0, 0)).Norm(), 0.0, 1e-6);
  // Nozzle focus 12 mm above the part -> sensor 90..95 mm above the part.
  const double part_x = t.p.x() + 0.012;
  const double standoff = part_x - s.p.x();
  EXPECT_GE(standoff, 0.090 - 1e-9);
  EXPECT_LE(standoff, 0.095 + 1e-9);
  // Beside the head, about 80 mm sideways.
  const double lateral = std::hypot(s.p.y(), s.p.z());
  EXPECT_NEAR(lateral, 0.080, 0.010);
}

TEST_F(UrdfKinematics, PositionerChainToWorkpiece) {
  const KDL::Chain c = chain("world", "workpiece");
  ASSERT_EQ(c.getNrOfJoints(), 2u);
  const std::vector<std::string> expected = {"positioner_joint_1", "positioner_joint_2"};
  EXPECT_EQ(jointNames(c), expected);

  KDL::JntArray q(2);
  const KDL::Frame w0 = fkToLink(c, q, "workpiece");
  // In front of the robot, on a table of plausible height, plate normal up.
  EXPECT_GT(w0.p.x(), 0.8);
  EXPECT_GT(w0.p.z(), 0.3);
  EXPECT_LT(w0.p.z(), 1.5);
  EXPECT_NEAR((w0.M.UnitZ() - KDL::Vector(0, 0, 1)).Norm(), 0.0, 1e-9);

  // Tilt axis horizontal: tilting 90 deg makes the plate normal horizontal.
  q(0) = 90 * kDeg;
  const KDL::Frame w1 = fkToLink(c, q, "workpiece");
  EXPECT_NEAR(w1.M.UnitZ().z(), 0.0, 1e-9);

  // Turntable rotates about the plate normal: the normal stays put.
  q(0) = 30 * kDeg;
  const KDL::Frame a = fkToLink(c, q, "workpiece");
  q(1) = 120 * kDeg;
  const KDL::Frame b = fkToLink(c, q, "workpiece");
  EXPECT_NEAR((a.M.UnitZ() - b.M.UnitZ()).Norm(), 0.0, 1e-9);
  EXPECT_GT((a.M.UnitX() - b.M.UnitX()).Norm(), 0.5);
}

TEST_F(UrdfKinematics, RequiredFramesExist) {
  for (const char* name :
       {"world", "base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "tool0", "laser_tcp",
        "scancontrol", "positioner_base", "positioner_tilt", "positioner_turntable", "workpiece"}) {
    EXPECT_TRUE(model_->getLink(name) != nullptr) << "link " << name << " missing";
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);  // strips --gtest_* arguments
  g_urdf_path = resolveUrdfPath(argc, argv);
  return RUN_ALL_TESTS();
}
