#include "laam_correction/sensing/hand_eye.hpp"

#include <pcl/io/pcd_io.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "laam_correction/io/atomic_write.hpp"

namespace laam {

Pose makePose(const Eigen::Vector3d& t, double qx, double qy, double qz, double qw) {
  if (!t.allFinite() || !std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) || !std::isfinite(qw))
    throw std::invalid_argument("pose: non-finite translation or quaternion");
  Eigen::Quaterniond q(qw, qx, qy, qz);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    throw std::invalid_argument("pose: quaternion (x, y, z, w) is not unit length (norm " + std::to_string(q.norm()) +
                                ")");
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// ---------------------------------------------------------------------------------------------
// Assembly
// ---------------------------------------------------------------------------------------------
ScanAssembler::ScanAssembler(const AssemblerParams& params, const Pose& T_E_S) : params_(params), T_E_S_(T_E_S) {
  if (!(params.range_max > params.range_min))
    throw std::invalid_argument("assembler: range_max must be greater than range_min");
  scan_.cloud.reset(new ScanCloud);
}

void ScanAssembler::start(double stamp) {
  scan_ = AssembledScan();
  scan_.cloud.reset(new ScanCloud);
  scan_.start_stamp = stamp;
  scan_.T_E_S = T_E_S_;
  running_ = true;
}

bool ScanAssembler::addProfile(const std::vector<SensorPoint>& points, const Pose& T_R_E, double stamp) {
  if (!running_) return false;
  auto& c = scan_.counters;
  ++c.profiles;
  ++c.profiles_assembled;
  c.points_received += points.size();
  const Pose T_R_S = sensorPose(T_R_E, T_E_S_);  // eq. (1)
  for (const SensorPoint& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      ++c.points_invalid;
      continue;
    }
    if (p.z < params_.range_min || p.z > params_.range_max) {
      ++c.points_out_of_range;
      continue;
    }
    const Eigen::Vector3d q = T_R_S * Eigen::Vector3d(p.x, p.y, p.z);
    pcl::PointXYZI o;
    o.x = float(q.x());
    o.y = float(q.y());
    o.z = float(q.z());
    o.intensity = p.intensity;
    scan_.cloud->push_back(o);
    ++c.points_kept;
  }
  scan_.poses.push_back({stamp, T_R_E});
  return true;
}

bool ScanAssembler::dropProfileNoPose(std::size_t /*points*/, double /*stamp*/) {
  if (!running_) return false;
  ++scan_.counters.profiles;
  ++scan_.counters.profiles_no_tf;
  return true;
}

AssembledScan ScanAssembler::stop(double stamp) {
  AssembledScan out = std::move(scan_);
  out.stop_stamp = stamp;
  out.cloud->width = std::uint32_t(out.cloud->size());
  out.cloud->height = 1;
  out.cloud->is_dense = true;
  running_ = false;
  scan_ = AssembledScan();
  scan_.cloud.reset(new ScanCloud);
  return out;
}

namespace {
nlohmann::json poseJson(const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{"translation_m", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}
}  // namespace

void writeScan(const AssembledScan& scan, const std::string& dir, const std::string& stem, std::string* pcd_path,
               std::string* json_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ScanWriteError("cannot create scan folder '" + dir + "': " + ec.message());
  const std::string pcd = (fs::path(dir) / (stem + ".pcd")).string();
  const std::string json = (fs::path(dir) / (stem + ".json")).string();
  try {
    if (!scan.cloud || scan.cloud->empty()) {
      // PCL refuses to write an empty cloud; write a valid empty PCD by hand so the scan is kept.
      writeFileAtomically(pcd,
                          "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n"
                          "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                          "POINTS 0\nDATA ascii\n");
    } else {
      writeFileAtomicallyWith(pcd, [&](const std::string& tmp) {
        if (pcl::io::savePCDFileBinary(tmp, *scan.cloud) != 0) throw ScanWriteError("cannot write '" + pcd + "'");
      });
    }
  } catch (const ScanWriteError&) {
    throw;
  } catch (const std::exception& e) {
    throw ScanWriteError("cannot write '" + pcd + "': " + e.what());
  }
  nlohmann::json j;
  j["units"] = "metres, seconds; points x y z intensity in frame_id";
  j["frame_id"] = scan.frame_id;
  j["sensor_frame"] = scan.sensor_frame;
  j["flange_frame"] = scan.flange_frame;
  j["start_stamp_s"] = scan.start_stamp;
  j["stop_stamp_s"] = scan.stop_stamp;
  j["hand_eye_T_E_S"] = poseJson(scan.T_E_S);
  const auto& c = scan.counters;
  j["counters"] = {{"profiles", c.profiles},
                   {"profiles_assembled", c.profiles_assembled},
                   {"profiles_no_tf", c.profiles_no_tf},
                   {"points_received", c.points_received},
                   {"points_invalid", c.points_invalid},
                   {"points_out_of_range", c.points_out_of_range},
                   {"points_kept", c.points_kept}};
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : scan.poses) {
    nlohmann::json e = poseJson(p.T_R_E);
    e["stamp_s"] = p.stamp;
    poses.push_back(e);
  }
  j["flange_poses"] = poses;
  std::ostringstream text;
  text << std::setprecision(12) << j.dump(1) << "\n";
  try {
    writeFileAtomically(json, text.str());
  } catch (const std::exception& e) {
    throw ScanWriteError("cannot write '" + json + "': " + e.what());
  }
  if (pcd_path) *pcd_path = pcd;
  if (json_path) *json_path = json;
}

// ---------------------------------------------------------------------------------------------
// Calibration
// ---------------------------------------------------------------------------------------------
namespace {

CircleFit fitOnce(const std::vector<Eigen::Vector2d>& pts) {
  const std::size_t n = pts.size();
  // Kasa: x^2 + z^2 + D x + E z + F = 0, centred for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(n);
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = pts[i] - mean;
    A.row(i) << q.x(), q.y(), 1.0;
    b(i) = -q.squaredNorm();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto sv = svd.singularValues();
  if (sv(2) < 1e-9 * sv(0)) throw std::invalid_argument("circle fit: points are collinear");
  const Eigen::Vector3d s = svd.solve(b);
  Eigen::Vector2d c(-s(0) / 2, -s(1) / 2);
  double r = std::sqrt(std::max(0.0, c.squaredNorm() - s(2)));
  // Geometric refinement (Gauss-Newton on distance residuals).
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd J(n, 3);
    Eigen::VectorXd res(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d d = (pts[i] - mean) - c;
      const double dn = std::max(d.norm(), 1e-12);
      res(i) = dn - r;
      J.row(i) << -d.x() / dn, -d.y() / dn, -1.0;
    }
    const Eigen::Vector3d delta = J.colPivHouseholderQr().solve(-res);
    c += delta.head<2>();
    r += delta(2);
    if (delta.norm() < 1e-12) break;
  }
  CircleFit f;
  f.cx = c.x() + mean.x();
  f.cz = c.y() + mean.y();
  f.radius = r;
  double ss = 0;
  for (const auto& p : pts) {
    const double e = (p - Eigen::Vector2d(f.cx, f.cz)).norm() - r;
    ss += e * e;
  }
  f.rms = std::sqrt(ss / double(n));
  f.inliers = n;
  return f;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

}  // namespace

CircleFit fitCircle(const std::vector<Eigen::Vector2d>& xz, double outlier_threshold) {
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(xz.size());
  for (const auto& p : xz)
    if (p.allFinite()) pts.push_back(p);
  if (pts.size() < 3) throw std::invalid_argument("circle fit: fewer than 3 finite points");
  CircleFit f = fitOnce(pts);
  for (int round = 0; round < 5; ++round) {
    const double thr = std::max(outlier_threshold, 3.0 * f.rms);
    std::vector<Eigen::Vector2d> in;
    for (const auto& p : pts)
      if (std::abs((p - Eigen::Vector2d(f.cx, f.cz)).norm() - f.radius) <= thr) in.push_back(p);
    if (in.size() == pts.size() || in.size() < 3) break;
    pts.swap(in);
    f = fitOnce(pts);
  }
  return f;
}

HandEyeCalibrationResult calibrateHandEye(const std::vector<SphereProfile>& profiles,
                                          const HandEyeCalibrationParams& params) {
  const double R = params.sphere_radius;
  if (!(R > 0)) throw CalibrationError("hand-eye calibration: sphere radius must be > 0");
  HandEyeCalibrationResult result;

  // 1. One circle per profile -> the two candidate sphere centres in the sensor frame.
  struct Obs {
    std::size_t index;
    Eigen::Vector3d s_plus, s_minus;
    const Pose* T;
  };
  std::vector<Obs> obs;
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    std::ostringstream why;
    std::size_t finite = 0;
    for (const auto& p : profiles[i].xz) finite += p.allFinite() ? 1 : 0;
    if (finite < params.min_points) {
      why << i << ": only " << finite << " valid points (need " << params.min_points << ")";
      result.rejected.push_back(why.str());
      continue;
    }
    CircleFit c;
    try {
      c = fitCircle(profiles[i].xz, params.outlier_threshold);
    } catch (const std::invalid_argument& e) {
      why << i << ": " << e.what();
      result.rejected.push_back(why.str());
      continue;
    }
    const double ratio = c.radius / R;
    if (!(ratio >= params.min_circle_ratio && ratio <= params.max_circle_ratio)) {
      why << i << ": circle radius " << c.radius * 1e3 << " mm is " << ratio << " of the sphere radius (accepted "
          << params.min_circle_ratio << ".." << params.max_circle_ratio << ")";
      result.rejected.push_back(why.str());
      continue;
    }
    const double y = std::sqrt(R * R - c.radius * c.radius);
    obs.push_back({i, Eigen::Vector3d(c.cx, y, c.cz), Eigen::Vector3d(c.cx, -y, c.cz), &profiles[i].T_R_E});
  }
  if (obs.size() < params.min_poses) {
    std::ostringstream m;
    m << "hand-eye calibration: " << obs.size() << " usable sphere profiles, need at least " << params.min_poses
      << " (scan the sphere from more robot poses)";
    for (const auto& r : result.rejected) m << "; rejected " << r;
    throw CalibrationError(m.str());
  }

  // 2. Degenerate pose sets: orientation differences must exist about two different axes,
  // otherwise part of the translation trades off against the sphere position.
  double max_angle = 0;
  std::vector<Eigen::Vector3d> axes;
  const Eigen::Matrix3d R0 = obs.front().T->linear();
  for (const auto& a : obs)
    for (const auto& b : obs) max_angle = std::max(max_angle, angleDeg(a.T->linear().transpose() * b.T->linear()));
  for (const auto& a : obs) {
    const Eigen::AngleAxisd aa(R0.transpose() * a.T->linear());
    if (aa.angle() * 180 / M_PI > 2.0) axes.push_back(aa.axis());
  }
  double axis_spread = 0;
  for (const auto& a : axes)
    for (const auto& b : axes)
      axis_spread = std::max(axis_spread, std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180 / M_PI);
  if (max_angle < params.min_rotation_spread_deg) {
    std::ostringstream m;
    m << "hand-eye calibration: degenerate pose set: the flange orientations differ by at most " << max_angle
      << " deg (need " << params.min_rotation_spread_deg
      << "); with (nearly) one orientation the sensor offset cannot be told from the sphere position. "
         "Tilt the tool about at least two different axes";
    throw CalibrationError(m.str());
  }
  // Relative rotations about axes that are all parallel leave the translation along that axis unobservable.
  if (axis_spread < params.min_axis_spread_deg) {
    std::ostringstream m;
    m << "hand-eye calibration: degenerate pose set: every orientation change is about one axis (spread " << axis_spread
      << " deg, need " << params.min_axis_spread_deg
      << "); the sensor offset along that axis is unobservable. Add poses tilted about a second axis";
    throw CalibrationError(m.str());
  }

  // 3. Side of the laser plane: the candidate set that agrees under the initial guess.
  Pose X = params.initial_guess;
  std::vector<Eigen::Vector3d> s(obs.size());
  if (params.side != 0) {
    for (std::size_t i = 0; i < obs.size(); ++i) s[i] = params.side > 0 ? obs[i].s_plus : obs[i].s_minus;
  } else {
    std::vector<Eigen::Vector3d> cand;
    for (const auto& o : obs) {
      cand.push_back(*o.T * (X * o.s_plus));
      cand.push_back(*o.T * (X * o.s_minus));
    }
    // The candidate with the most support; support = profiles with a candidate within 5 mm.
    std::size_t best = 0, best_support = 0;
    for (std::size_t c = 0; c < cand.size(); ++c) {
      std::size_t support = 0;
      for (std::size_t i = 0; i < obs.size(); ++i)
        if (std::min((cand[2 * i] - cand[c]).norm(), (cand[2 * i + 1] - cand[c]).norm()) < 0.005) ++support;
      if (support > best_support) best_support = support, best = c;
    }
    for (std::size_t i = 0; i < obs.size(); ++i)
      s[i] =
          (cand[2 * i] - cand[best]).norm() <= (cand[2 * i + 1] - cand[best]).norm() ? obs[i].s_plus : obs[i].s_minus;
  }

  // 4. Gauss-Newton: r_i = A_i (R s_i + t) + b_i - c, unknowns (rotation increment, t, c).
  Eigen::Matrix3d Rm = X.linear();
  Eigen::Vector3d t = X.translation();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < obs.size(); ++i) c += *obs[i].T * (X * s[i]);
  c /= double(obs.size());
  const std::size_t m = obs.size();
  Eigen::MatrixXd J(3 * m, 9);
  Eigen::VectorXd r(3 * m);
  auto linearise = [&]() {
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Matrix3d A = obs[i].T->linear();
      const Eigen::Vector3d Rs = Rm * s[i];
      r.segment<3>(3 * i) = A * (Rs + t) + obs[i].T->translation() - c;
      J.block<3, 3>(3 * i, 0) = -A * skew(Rs);
      J.block<3, 3>(3 * i, 3) = A;
      J.block<3, 3>(3 * i, 6) = -Eigen::Matrix3d::Identity();
    }
  };
  int it = 0;
  for (; it < params.max_iterations; ++it) {
    linearise();
    const Eigen::VectorXd d = J.colPivHouseholderQr().solve(-r);
    Rm = Eigen::AngleAxisd(d.head<3>().norm(), d.head<3>().norm() > 0 ? Eigen::Vector3d(d.head<3>().normalized())
                                                                      : Eigen::Vector3d::UnitX())
             .toRotationMatrix() *
         Rm;
    t += d.segment<3>(3);
    c += d.segment<3>(6);
    if (d.norm() < 1e-12) break;
  }
  linearise();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const auto sv = svd.singularValues();
  result.condition = sv(sv.size() - 1) > 0 ? (sv(0) * sv(0)) / (sv(sv.size() - 1) * sv(sv.size() - 1))
                                           : std::numeric_limits<double>::infinity();
  if (!(result.condition <= params.max_condition)) {
    std::ostringstream msg;
    msg << "hand-eye calibration: degenerate pose set: the least-squares problem is ill-conditioned (condition "
        << result.condition << " > " << params.max_condition
        << "); vary the flange orientation and the sphere's position in the laser line more";
    throw CalibrationError(msg.str());
  }
  result.T_E_S = Pose::Identity();
  result.T_E_S.linear() = Eigen::Quaterniond(Rm).normalized().toRotationMatrix();
  result.T_E_S.translation() = t;
  result.sphere_centre_R = c;
  result.iterations = it;
  double ss = 0, mx = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double e = r.segment<3>(3 * i).norm();
    ss += e * e;
    mx = std::max(mx, e);
    result.used.push_back(obs[i].index);
  }
  result.rms = std::sqrt(ss / double(m));
  result.max_residual = mx;
  return result;
}

}  // namespace laam
