// calibrate_hand_eye: sphere-based hand-eye calibration of the line scanner (T_E^S, tool0 ->
// scancontrol). Runs without ROS: `rosrun laam_correction calibrate_hand_eye --help`.
//
// Input (JSON, metres):
//   { "sphere_radius_m": 0.0127,
//     "profiles": [ { "flange_pose": { "translation_m": [x, y, z], "rotation_xyzw": [qx, qy, qz, qw] },
//                     "points_xz_m": [[x, z], ...] }, ... ] }
// flange_pose is T_R^E (tool0 in the robot base frame) at the profile's stamp; points are the
// profile in the sensor frame (y = 0). The initial guess (CAD) is read from a hand_eye.yaml;
// the result is written in the same format. Exit code 0 on success, 1 on bad input, 2 when the
// pose set is degenerate (nothing is written then).
#include <yaml-cpp/yaml.h>

#include <boost/program_options.hpp>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "laam_correction/sensing/hand_eye.hpp"

namespace po = boost::program_options;

namespace {

laam::Pose readHandEyeYaml(const std::string& path) {
  const YAML::Node he = YAML::LoadFile(path)["hand_eye"];
  if (!he) throw std::runtime_error(path + ": no 'hand_eye' key");
  const auto t = he["translation"], r = he["rotation"];
  return laam::makePose(Eigen::Vector3d(t["x"].as<double>(), t["y"].as<double>(), t["z"].as<double>()),
                        r["x"].as<double>(), r["y"].as<double>(), r["z"].as<double>(), r["w"].as<double>());
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, initial, output;
  laam::HandEyeCalibrationParams p;
  double radius = 0.0;
  po::options_description opts("calibrate_hand_eye: sphere-based hand-eye calibration (metres)");
  opts.add_options()("help,h", "this help")("input,i", po::value(&input)->required(),
                                            "profiles JSON (see the header of this tool)")(
      "initial", po::value(&initial)->required(), "hand_eye.yaml with the CAD guess (config/hand_eye.yaml)")(
      "output,o", po::value(&output)->required(), "calibrated hand_eye.yaml to write")(
      "sphere-radius", po::value(&radius), "m, overrides sphere_radius_m of the input")(
      "side", po::value(&p.side)->default_value(0),
      "+1/-1: sphere centre on sensor +y/-y for all profiles; 0: from the guess")(
      "min-poses", po::value(&p.min_poses)->default_value(p.min_poses), "minimum usable profiles")(
      "min-rotation-deg", po::value(&p.min_rotation_spread_deg)->default_value(p.min_rotation_spread_deg),
      "deg, minimum orientation spread of the flange poses");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    if (vm.count("help")) {
      std::cout << opts << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "calibrate_hand_eye: " << e.what() << "\n" << opts << "\n";
    return 1;
  }

  std::vector<laam::SphereProfile> profiles;
  try {
    p.initial_guess = readHandEyeYaml(initial);
    std::ifstream f(input);
    if (!f) throw std::runtime_error("cannot open " + input);
    const nlohmann::json j = nlohmann::json::parse(f);
    p.sphere_radius = radius > 0 ? radius : j.at("sphere_radius_m").get<double>();
    for (const auto& e : j.at("profiles")) {
      const auto& t = e.at("flange_pose").at("translation_m");
      const auto& q = e.at("flange_pose").at("rotation_xyzw");
      laam::SphereProfile sp;
      sp.T_R_E = laam::makePose(Eigen::Vector3d(t.at(0), t.at(1), t.at(2)), q.at(0), q.at(1), q.at(2), q.at(3));
      for (const auto& pt : e.at("points_xz_m")) sp.xz.emplace_back(pt.at(0).get<double>(), pt.at(1).get<double>());
      profiles.push_back(std::move(sp));
    }
  } catch (const std::exception& e) {
    std::cerr << "calibrate_hand_eye: bad input: " << e.what() << "\n";
    return 1;
  }

  laam::HandEyeCalibrationResult r;
  try {
    r = laam::calibrateHandEye(profiles, p);
  } catch (const laam::CalibrationError& e) {
    std::cerr << "calibrate_hand_eye: " << e.what() << "\n";
    return 2;
  }
  for (const auto& why : r.rejected) std::cerr << "calibrate_hand_eye: rejected profile " << why << "\n";

  const Eigen::Quaterniond q(r.T_E_S.linear());
  const Eigen::Vector3d t = r.T_E_S.translation();
  std::ofstream out(output);
  out << std::setprecision(9) << std::fixed;
  out << "# Hand-eye calibration (calibrate_hand_eye): pose of the scancontrol sensor frame in tool0.\n"
      << "# p_tool0 = R * p_scancontrol + t.  From " << r.used.size() << " of " << profiles.size()
      << " sphere profiles (radius " << p.sphere_radius << " m);\n"
      << "# centre spread rms " << r.rms * 1e6 << " um, max " << r.max_residual * 1e6 << " um, condition "
      << std::setprecision(1) << r.condition << std::setprecision(9) << ".\n"
      << "# Sphere centre in the robot frame: " << r.sphere_centre_R.x() << " " << r.sphere_centre_R.y() << " "
      << r.sphere_centre_R.z() << " m.\n"
      << "hand_eye:\n  parent_frame: tool0          # frame id (flange)\n"
      << "  child_frame: scancontrol     # frame id (sensor)\n  translation:\n"
      << "    x: " << t.x() << "   # m\n    y: " << t.y() << "   # m\n    z: " << t.z() << "   # m\n"
      << "  rotation:                    # unit quaternion (x, y, z, w)\n"
      << "    x: " << q.x() << "   # dimensionless\n    y: " << q.y() << "   # dimensionless\n"
      << "    z: " << q.z() << "   # dimensionless\n    w: " << q.w() << "   # dimensionless\n";
  if (!out) {
    std::cerr << "calibrate_hand_eye: cannot write " << output << "\n";
    return 1;
  }
  std::cout << "T_E^S translation (m): " << t.transpose() << "\nrotation (x y z w): " << q.x() << " " << q.y() << " "
            << q.z() << " " << q.w() << "\nrms " << r.rms * 1e6 << " um over " << r.used.size()
            << " profiles; written to " << output << "\n";
  return 0;
}
