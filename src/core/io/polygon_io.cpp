#include "laam_correction/io/polygon_io.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/planner/deposition_region.hpp"

namespace laam {
namespace {

Ring parseRing(const nlohmann::json& j, double scale, const std::string& what) {
  if (!j.is_array()) throw IoError(what + " must be an array of [x, y] pairs");
  Ring r;
  for (const auto& v : j) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw IoError(what + " must be an array of [x, y] pairs");
    r.vertices.emplace_back(v[0].get<double>() * scale, v[1].get<double>() * scale);
  }
  // Accept a closed ring written with its first vertex repeated at the end.
  if (r.vertices.size() > 1 && r.vertices.front() == r.vertices.back()) r.vertices.pop_back();
  return r;
}

}  // namespace

PolygonWithHoles parsePolygonJson(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(std::string("polygon file is not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("unit") || !j.contains("outer"))
    throw IoError("polygon file needs \"unit\" and \"outer\" fields");
  const std::string unit = j["unit"].is_string() ? j["unit"].get<std::string>() : "";
  double scale = 0.0;
  if (unit == "m")
    scale = 1.0;
  else if (unit == "mm")
    scale = 1e-3;
  else
    throw IoError("polygon file unit must be \"m\" or \"mm\"");
  PolygonWithHoles p;
  p.outer = parseRing(j["outer"], scale, "\"outer\"");
  if (j.contains("holes")) {
    if (!j["holes"].is_array()) throw IoError("\"holes\" must be an array of rings");
    for (std::size_t i = 0; i < j["holes"].size(); ++i)
      p.holes.push_back(parseRing(j["holes"][i], scale, "hole " + std::to_string(i)));
  }
  validatePolygon(p);
  return normalised(p);
}

PolygonWithHoles loadPolygonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open polygon file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parsePolygonJson(ss.str());
}

}  // namespace laam
