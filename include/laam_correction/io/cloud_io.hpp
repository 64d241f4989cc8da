// Reading scanned surfaces: PCD and PLY (PCL) and XYZ text (one "x y z" per line; '#' comments);
// writing XYZ text.
#pragma once

#include <string>

#include "laam_correction/geometry/cloud_filter.hpp"

namespace laam {

/// A file that cannot be read or written; what() is one line naming the file and the reason.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The cloud file formats; Auto picks by extension.
enum class CloudFormat { Auto, Pcd, Ply, Xyz };

/// Parses a --format name ("auto", "pcd", "ply", "xyz"); throws IoError otherwise.
CloudFormat parseCloudFormat(const std::string& name);  // "auto", "pcd", "ply", "xyz"

/// Reads the file and scales every coordinate by unit_to_metre (1 for metres, 0.001 for mm).
/// Throws IoError with a one-line reason (missing file, unknown format, unparsable line).
Cloud::Ptr loadCloud(const std::string& path, CloudFormat format = CloudFormat::Auto, double unit_to_metre = 1.0);

/// Writes the cloud as XYZ text (metres, 7 significant digits) after one "# <comment>" line,
/// atomically (writeFileAtomically; throws IoError).
void saveXyz(const std::string& path, const Cloud& cloud, const std::string& comment);

/// What levelCloud did: the transform applied and the tilt and yaw it removed.
struct LevelingResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // applied: p' = T p (metres)
  double tilt_deg = 0.0;  // angle between the fitted plane normal and z before levelling
  double yaw_deg = 0.0;   // rotation about z that aligned the part's edges with x and y
};

/// Levels a scan taken in another frame (e.g. the robot base) into a part frame: least-squares
/// plane -> z up, minimum-area bounding rectangle of the top view -> edges along x and y,
/// rectangle centre -> origin, lowest point -> z = 0.
Cloud::Ptr levelCloud(const Cloud& input, LevelingResult* result = nullptr);

}  // namespace laam
