// The RAPID data types, instruction signatures and predefined data the interpreter knows
// (see rapid_interpreter.hpp).
#include "interpreter_internal.hpp"

namespace laam {
namespace rapid {
namespace detail {

const std::map<std::string, std::vector<std::string>>& recordTypes() {
  static const std::map<std::string, std::vector<std::string>> r = {
      {"pos", {"num", "num", "num"}},
      {"orient", {"num", "num", "num", "num"}},
      {"confdata", {"num", "num", "num", "num"}},
      {"extjoint", {"num", "num", "num", "num", "num", "num"}},
      {"robjoint", {"num", "num", "num", "num", "num", "num"}},
      {"pose", {"pos", "orient"}},
      {"robtarget", {"pos", "orient", "confdata", "extjoint"}},
      {"jointtarget", {"robjoint", "extjoint"}},
      {"speeddata", {"num", "num", "num", "num"}},
      {"zonedata", {"bool", "num", "num", "num", "num", "num", "num"}},
      {"loaddata", {"num", "pos", "orient", "num", "num", "num"}},
      {"tooldata", {"bool", "pose", "loaddata"}},
      {"wobjdata", {"bool", "bool", "string", "pose", "pose"}},
  };
  return r;
}

bool isKnownType(const std::string& t) {
  return t == "num" || t == "bool" || t == "string" || t == "triggdata" || t == "intnum" || recordTypes().count(t);
}

// Empty string if `v` has type `type`, else the reason.
std::string shapeError(const Value& v, const std::string& type) {
  if (type == "num" || type == "intnum") return v.kind == Value::Kind::Num ? "" : "expected a num";
  if (type == "bool") return v.kind == Value::Kind::Bool ? "" : "expected a bool";
  if (type == "string") return v.kind == Value::Kind::String ? "" : "expected a string";
  const auto it = recordTypes().find(type);
  if (it == recordTypes().end()) return "values of type " + type + " cannot be written";
  if (v.kind != Value::Kind::Aggregate) return "expected a " + type + " aggregate";
  if (v.items.size() != it->second.size())
    return type + " has " + std::to_string(it->second.size()) + " components, got " + std::to_string(v.items.size());
  for (std::size_t i = 0; i < v.items.size(); ++i) {
    const std::string e = shapeError(v.items[i], it->second[i]);
    if (!e.empty()) return type + " component " + std::to_string(i + 1) + ": " + e;
  }
  return "";
}

const std::map<std::string, Signature>& instructions() {
  static const std::map<std::string, Signature> sig = [] {
    std::map<std::string, Signature> m;
    const std::map<std::string, Param> move_opts = {{"conc", {""}},         {"id", {"num"}}, {"v", {"num"}},
                                                    {"t", {"num"}},         {"z", {"num"}},  {"inpos", {"any"}},
                                                    {"wobj", {"wobjdata"}}, {"corr", {""}},  {"tload", {"loaddata"}}};
    m["movel"] = {{"robtarget", "speeddata", "zonedata", "tooldata"}, move_opts, true};
    m["movej"] = {{"robtarget", "speeddata", "zonedata", "tooldata"}, move_opts, true};
    auto absj = move_opts;
    absj["noeoffs"] = {""};
    m["moveabsj"] = {{"jointtarget", "speeddata", "zonedata", "tooldata"}, absj, true};
    auto trigg = move_opts;
    for (int k = 2; k <= 8; ++k) trigg["t" + std::to_string(k)] = {"triggdata"};
    m["triggl"] = {{"robtarget", "speeddata", "triggdata", "zonedata", "tooldata"}, trigg, true};
    m["triggj"] = {{"robtarget", "speeddata", "triggdata", "zonedata", "tooldata"}, trigg, true};
    m["triggio"] = {{"triggdata", "num", "num"},
                    {{"time", {""}}, {"start", {""}}, {"dop", {"signaldo"}}, {"dodelay", {"num"}}}};
    m["triggequip"] = {{"triggdata", "num", "num", "num"}, {{"start", {""}}, {"dop", {"signaldo"}}}};
    m["setdo"] = {{"signaldo", "num"}, {{"sdelay", {"num"}}, {"sync", {""}}}};
    m["set"] = {{"signaldo"}, {}};
    m["reset"] = {{"signaldo"}, {}};
    m["waittime"] = {{"num"}, {{"inpos", {""}}}};
    m["confj"] = {{}, {{"on", {""}}, {"off", {""}}}};
    m["confl"] = {{}, {{"on", {""}}, {"off", {""}}}};
    m["singarea"] = {{}, {{"wrist", {""}}, {"lockaxis4", {""}}, {"off", {""}}}};
    m["accset"] = {{"num", "num"}, {}};
    m["velset"] = {{"num", "num"}, {}};
    m["tpwrite"] = {{"string"}, {{"num", {"num"}}, {"bool", {"bool"}}}};
    m["tperase"] = {{}, {}};
    m["stop"] = {{}, {{"noregain", {""}}, {"allmovetasks", {""}}}};
    m["exit"] = {{}, {}};
    // Interrupts (CONNECT is parsed on its own: CONNECT <intnum> WITH <trap>).
    m["connect"] = {{"intnum", "trap"}, {}};
    m["idelete"] = {{"intnum"}, {}};
    m["itimer"] = {{"num", "intnum"}, {{"single", {""}}, {"singlesafe", {""}}}};
    m["isignaldo"] = {{"signaldo", "num", "intnum"}, {{"single", {""}}, {"singlesafe", {""}}}};
    m["stopmove"] = {{}, {{"quick", {""}}, {"allmotiontasks", {""}}}};
    m["startmove"] = {{}, {{"allmotiontasks", {""}}}};
    m["errwrite"] = {{"string", "string"},
                     {{"w", {""}}, {"i", {""}}, {"rl2", {"string"}}, {"rl3", {"string"}}, {"rl4", {"string"}}}};
    return m;
  }();
  return sig;
}

// Predefined data of the controller's base modules (RAPID units).
const std::map<std::string, std::pair<std::string, Value>>& predefined() {
  static const std::map<std::string, std::pair<std::string, Value>> p = [] {
    std::map<std::string, std::pair<std::string, Value>> m;
    auto agg = [](std::vector<Value> items) {
      Value v;
      v.kind = Value::Kind::Aggregate;
      v.items = std::move(items);
      return v;
    };
    auto nums = [&](std::vector<double> xs) {
      std::vector<Value> items;
      for (double x : xs) items.push_back(Value::ofNum(x));
      return agg(items);
    };
    auto zone = [&](bool fine, double tcp, double ori, double eax, double zori, double leax, double reax) {
      return agg({Value::ofBool(fine), Value::ofNum(tcp), Value::ofNum(ori), Value::ofNum(eax), Value::ofNum(zori),
                  Value::ofNum(leax), Value::ofNum(reax)});
    };
    m["fine"] = {"zonedata", zone(true, 0, 0, 0, 0, 0, 0)};
    m["z0"] = {"zonedata", zone(false, 0.3, 0.3, 0.3, 0.03, 0.3, 0.03)};
    for (int z : {1, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150, 200})
      m["z" + std::to_string(z)] = {"zonedata", zone(false, z, 1.5 * z, 1.5 * z, 0.15 * z, 1.5 * z, 0.15 * z)};
    for (int v : {5,   10,  20,  30,   40,   50,   60,   80,   100,  150,  200,  300, 400,
                  500, 600, 800, 1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000})
      m["v" + std::to_string(v)] = {
          "speeddata", nums({double(v), kSpeedOrientation, kSpeedLinearExternal, kSpeedRotationalExternal})};
    m["vmax"] = {"speeddata", nums({7000, kSpeedOrientation, kSpeedLinearExternal, kSpeedRotationalExternal})};
    const Value pose0 = agg({nums({0, 0, 0}), nums({1, 0, 0, 0})});
    const Value load0 = agg({Value::ofNum(0.001), nums({0, 0, 0.001}), nums({1, 0, 0, 0}), Value::ofNum(0),
                             Value::ofNum(0), Value::ofNum(0)});
    m["load0"] = {"loaddata", load0};
    m["tool0"] = {"tooldata", agg({Value::ofBool(true), pose0, load0})};
    m["wobj0"] = {"wobjdata", agg({Value::ofBool(false), Value::ofBool(true), Value::ofString(""), pose0, pose0})};
    return m;
  }();
  return p;
}

double num(const Value& v, std::size_t i) { return v.items.at(i).num; }
Eigen::Isometry3d poseFromValue(const Value& pose) {  // [[x,y,z] mm, [q1..q4]]
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Value& p = pose.items.at(0);
  const Value& q = pose.items.at(1);
  t.translation() = Eigen::Vector3d(num(p, 0), num(p, 1), num(p, 2)) * 1e-3;
  t.linear() = Eigen::Quaterniond(num(q, 0), num(q, 1), num(q, 2), num(q, 3)).normalized().toRotationMatrix();
  return t;
}

}  // namespace detail
}  // namespace rapid
}  // namespace laam
