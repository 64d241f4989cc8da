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
#include <boost/program_options.hpp>
#include <iostream>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/io/hand_eye_io.hpp"
#include "laam_correction/sensing/hand_eye.hpp"

namespace po = boost::program_options;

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
    p.initial_guess = laam::readHandEyeYaml(initial);
    laam::SphereProfileSet set = laam::readSphereProfiles(input, radius);
    p.sphere_radius = set.sphere_radius;
    profiles = std::move(set.profiles);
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

  try {
    laam::writeHandEyeYaml(output, r, profiles.size(), p.sphere_radius);
  } catch (const laam::IoError& e) {
    std::cerr << "calibrate_hand_eye: " << e.what() << "\n";
    return 1;
  }
  const Eigen::Quaterniond q(r.T_E_S.linear());
  const Eigen::Vector3d t = r.T_E_S.translation();
  std::cout << "T_E^S translation (m): " << t.transpose() << "\nrotation (x y z w): " << q.x() << " " << q.y() << " "
            << q.z() << " " << q.w() << "\nrms " << r.rms * 1e6 << " um over " << r.used.size()
            << " profiles; written to " << output << "\n";
  return 0;
}
