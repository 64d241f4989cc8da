#include "ros_support/plan_markers.hpp"

#include <cmath>

namespace laam_correction {

namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b, float a = 1.0f) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point pt(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// Distinct colours for cluster ids (golden-angle hue walk), noise grey.
std_msgs::ColorRGBA clusterColour(int id) {
  if (id < 0) return rgba(0.5f, 0.5f, 0.5f);
  const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;
  const int i = static_cast<int>(h);
  const float f = static_cast<float>(h - i), q = 1.0f - f;
  switch (i % 6) {
    case 0:
      return rgba(1, f, 0);
    case 1:
      return rgba(q, 1, 0);
    case 2:
      return rgba(0, 1, f);
    case 3:
      return rgba(0, q, 1);
    case 4:
      return rgba(f, 0, 1);
    default:
      return rgba(1, 0, q);
  }
}

}  // namespace

visualization_msgs::MarkerArray planMarkers(const laam::CorrectionPlan& plan, const laam::PolygonWithHoles& section,
                                            const std::string& frame, const ros::Time& stamp) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.header.frame_id = frame;
  clear.header.stamp = stamp;
  clear.action = visualization_msgs::Marker::DELETEALL;  // drop the previous plan's markers
  array.markers.push_back(clear);
  int id = 0;
  auto base = [&](const std::string& ns, int type, double width) {
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.header.stamp = stamp;
    m.ns = ns;
    m.id = id++;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = width;
    m.scale.y = width;
    m.color = rgba(1, 1, 1);
    return m;
  };
  auto ring = [&](const std::string& ns, const laam::Ring& r, double z, const std_msgs::ColorRGBA& c) {
    visualization_msgs::Marker m = base(ns, visualization_msgs::Marker::LINE_STRIP, 0.0002);
    m.color = c;
    for (const auto& v : r.vertices) m.points.push_back(pt(v.x(), v.y(), z));
    if (!r.vertices.empty()) m.points.push_back(m.points.front());
    array.markers.push_back(m);
  };
  ring("cross_section", section.outer, plan.z_max, rgba(0.8f, 0.8f, 0.8f));
  for (const auto& h : section.holes) ring("cross_section", h, plan.z_max, rgba(0.8f, 0.8f, 0.8f));
  for (const auto& layer : plan.layers) {
    visualization_msgs::Marker pts = base("clusters", visualization_msgs::Marker::POINTS, 0.0002);
    for (std::size_t i = 0; i < layer.above.size(); ++i) {
      pts.points.push_back(pt(layer.above[i].x(), layer.above[i].y(), layer.z_ref));
      pts.colors.push_back(clusterColour(i < layer.labels.size() ? layer.labels[i] : -1));
    }
    if (!pts.points.empty()) array.markers.push_back(pts);
    for (const auto& c : layer.clusters) {
      ring("hulls", c.hull.ring, layer.z_ref, clusterColour(c.id));
      for (const auto& d : c.dents) ring("hulls", d, layer.z_ref, rgba(1, 1, 0));
    }
    for (const auto& poly : layer.region) {
      ring("region", poly.outer, layer.z_tool, rgba(0, 0, 1));
      for (const auto& h : poly.holes) ring("region", h, layer.z_tool, rgba(0, 0, 1));
    }
  }
  visualization_msgs::Marker on = base("laser_on", visualization_msgs::Marker::LINE_LIST, 0.0003);
  visualization_msgs::Marker off = base("laser_off", visualization_msgs::Marker::LINE_LIST, 0.0001);
  on.color = rgba(1, 0, 0);
  off.color = rgba(0, 1, 0);
  for (const auto& s : plan.toolpath.segments) {
    auto& m = s.laser_on ? on : off;
    m.points.push_back(pt(s.start.x(), s.start.y(), s.start.z()));
    m.points.push_back(pt(s.end.x(), s.end.y(), s.end.z()));
  }
  if (!on.points.empty()) array.markers.push_back(on);
  if (!off.points.empty()) array.markers.push_back(off);
  return array;
}

}  // namespace laam_correction
