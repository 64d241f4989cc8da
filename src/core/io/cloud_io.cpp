#include "laam_correction/io/cloud_io.hpp"

#include <pcl/common/transforms.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <sys/stat.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "laam_correction/io/atomic_write.hpp"

namespace laam {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot + 1));
}

Cloud::Ptr loadXyz(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open " + path);
  Cloud::Ptr cloud(new Cloud);
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const char* s = line.c_str();
    while (*s == ' ' || *s == '\t') ++s;
    if (*s == '\0' || *s == '#' || *s == '\r') continue;
    double v[3];
    char* end = nullptr;
    const char* p = s;
    for (int i = 0; i < 3; ++i) {
      while (*p == ' ' || *p == '\t' || *p == ',') ++p;
      v[i] = std::strtod(p, &end);
      if (end == p) {
        std::ostringstream m;
        m << path << ":" << lineno << ": expected three numbers \"x y z\"";
        throw IoError(m.str());
      }
      p = end;
    }
    cloud->push_back(pcl::PointXYZ(v[0], v[1], v[2]));  // nan/inf parse and are filtered later
  }
  if (in.bad()) throw IoError("read error on " + path);
  cloud->is_dense = false;
  return cloud;
}

}  // namespace

CloudFormat parseCloudFormat(const std::string& name) {
  const std::string n = lower(name);
  if (n == "auto") return CloudFormat::Auto;
  if (n == "pcd") return CloudFormat::Pcd;
  if (n == "ply") return CloudFormat::Ply;
  if (n == "xyz" || n == "txt") return CloudFormat::Xyz;
  throw IoError("unknown cloud format '" + name + "' (use pcd, ply or xyz)");
}

Cloud::Ptr loadCloud(const std::string& path, CloudFormat format, double unit_to_metre) {
  if (!(unit_to_metre > 0.0) || !std::isfinite(unit_to_metre)) throw IoError("unit scale must be > 0");
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw IoError("no such file: " + path);
  if (!S_ISREG(st.st_mode)) throw IoError("not a regular file: " + path);
  if (format == CloudFormat::Auto) {
    const std::string ext = extension(path);
    if (ext == "pcd")
      format = CloudFormat::Pcd;
    else if (ext == "ply")
      format = CloudFormat::Ply;
    else if (ext == "xyz" || ext == "txt" || ext == "asc")
      format = CloudFormat::Xyz;
    else
      throw IoError("unknown cloud format for " + path + " (extension '" + ext + "'; use --format)");
  }
  Cloud::Ptr cloud(new Cloud);
  if (format == CloudFormat::Xyz) {
    cloud = loadXyz(path);
  } else if (format == CloudFormat::Pcd) {
    // PCL 1.13's reader crashes on some malformed files: check the header first.
    pcl::PCDReader reader;
    pcl::PCLPointCloud2 header;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    if (reader.readHeader(path, header, origin, orientation, version, data_type, data_idx) < 0)
      throw IoError("cannot parse the PCD header of " + path);
    bool has_x = false, has_y = false, has_z = false;
    for (const auto& f : header.fields) {
      has_x |= f.name == "x";
      has_y |= f.name == "y";
      has_z |= f.name == "z";
    }
    if (header.fields.empty()) throw IoError(path + " is not a PCD file (no FIELDS line)");
    if (static_cast<std::size_t>(header.width) * header.height == 0) return cloud;  // no point
    if (!(has_x && has_y && has_z)) throw IoError("PCD file " + path + " has no x, y, z fields");
    if (reader.read(path, *cloud) < 0) throw IoError("cannot parse PCD file " + path);
  } else {
    if (pcl::io::loadPLYFile(path, *cloud) < 0) throw IoError("cannot parse PLY file " + path);
  }
  if (unit_to_metre != 1.0)
    for (auto& p : cloud->points) {
      p.x *= unit_to_metre;
      p.y *= unit_to_metre;
      p.z *= unit_to_metre;
    }
  return cloud;
}

void saveXyz(const std::string& path, const Cloud& cloud, const std::string& comment) {
  std::ostringstream s;
  s << "# " << comment << '\n';
  s.precision(7);
  for (const auto& q : cloud.points) s << q.x << ' ' << q.y << ' ' << q.z << '\n';
  writeFileAtomically(path, s.str());
}

Cloud::Ptr levelCloud(const Cloud& input, LevelingResult* result) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : input.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) pts.emplace_back(p.x, p.y, p.z);
  if (pts.size() < 3) throw IoError("cannot level a cloud with fewer than 3 finite points");

  // Least-squares plane: the normal is the eigenvector of the smallest covariance eigenvalue.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= pts.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.z() < 0) normal = -normal;
  const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(normal, Eigen::Vector3d::UnitZ());

  std::vector<cv::Point2f> top;
  top.reserve(pts.size());
  for (auto& p : pts) {
    p = tilt * (p - mean);
    top.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  // Edges of the part along x and y: rotate by the angle of the minimum-area rectangle.
  const cv::RotatedRect rect = cv::minAreaRect(top);
  double yaw = rect.angle * M_PI / 180.0;  // OpenCV: angle of one rectangle edge, in [0, 90)
  if (yaw > M_PI / 4) yaw -= M_PI / 2;     // smallest rotation that aligns an edge with x
  const Eigen::AngleAxisd unyaw(-yaw, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d centre = unyaw * Eigen::Vector3d(rect.center.x, rect.center.y, 0.0);
  double zmin = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) zmin = std::min(zmin, (unyaw * p).z());

  Eigen::Affine3d T =
      Eigen::Translation3d(-centre.x(), -centre.y(), -zmin) * unyaw * tilt * Eigen::Translation3d(-mean);
  Cloud::Ptr out(new Cloud);
  pcl::transformPointCloud(input, *out, T.matrix().cast<float>());
  if (result) {
    result->transform = T.matrix();
    result->tilt_deg = std::acos(std::min(1.0, normal.z())) * 180.0 / M_PI;
    result->yaw_deg = yaw * 180.0 / M_PI;
  }
  return out;
}

}  // namespace laam
