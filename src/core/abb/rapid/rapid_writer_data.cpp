// RAPID writer: input checks and the text of RAPID data (robtarget, tooldata, wobjdata,
// speeddata, triggdata set-ups); see writer_internal.hpp.
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "writer_internal.hpp"

namespace laam {
namespace rapid {
namespace writer {

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("RAPID writer: " + message); }

// --- input checks ---------------------------------------------------------------------------------
bool isPrintableAscii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u >= 0x20 && u <= 0x7E;
  });
}

void requireIdentifier(const std::string& name, const std::string& what) {
  if (!isValidRapidIdentifier(name)) {
    std::string shown = isPrintableAscii(name) ? name : std::string("<non-ASCII text>");
    fail(what + " '" + shown +
         "' is not a valid RAPID identifier (1-32 chars, letter first, then letters, digits or _, "
         "not a reserved word)");
  }
}

// A RAPID string literal, quotes included: printable ASCII only, '"' and '\' doubled.
std::string rapidString(const std::string& value, const std::string& what) {
  if (!isPrintableAscii(value)) fail(what + " must be printable ASCII");
  std::string escaped;
  for (char c : value) {
    if (c == '"' || c == '\\') escaped += c;
    escaped += c;
  }
  if (escaped.size() > kMaxStringLength) {
    fail(what + " is longer than " + std::to_string(kMaxStringLength) + " characters");
  }
  return "\"" + escaped + "\"";
}

// Comment lines ("! text"), wrapped at kCommentWidth; printable ASCII only.
void appendComment(std::string& out, const std::string& indent, const std::string& text, const std::string& what) {
  if (!isPrintableAscii(text)) {
    fail(what + " must be printable ASCII (no control characters, no non-ASCII)");
  }
  std::string line;
  auto flush = [&]() {
    out += indent + "!" + (line.empty() ? "" : " " + line) + "\n";
    line.clear();
  };
  std::size_t i = 0;
  bool any = false;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    std::string word = text.substr(i, j - i);
    i = j;
    while (!word.empty()) {
      const std::size_t room = line.empty()                       ? kCommentWidth
                               : line.size() + 1 >= kCommentWidth ? 0
                                                                  : kCommentWidth - line.size() - 1;
      if (word.size() <= room) {
        line += (line.empty() ? "" : " ") + word;
        word.clear();
      } else if (line.empty()) {  // a single word longer than a line
        line = word.substr(0, kCommentWidth);
        word = word.substr(kCommentWidth);
        flush();
      } else {
        flush();
      }
      any = true;
    }
  }
  if (!line.empty() || !any) flush();
}

void requireFinite(double v, const std::string& what) {
  if (!std::isfinite(v)) fail(what + " is not finite");
}

void requireFinite(const Eigen::Vector3d& v, const std::string& what) {
  if (!v.allFinite()) fail(what + " has a NaN or infinite coordinate");
}

void requirePoint(const Point3& p, const std::string& what) {
  requireFinite(p, what);
  if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
    fail(what + " has a coordinate beyond +-" + formatRapidFixed(kMaxCoordinate, 0) +
         " m (the API is in metres, not millimetres)");
  }
}

void requireSpeed(double v, const std::string& what) {
  if (!std::isfinite(v) || v <= 0.0) {
    fail(what + " must be positive and finite (got " +
         (std::isfinite(v) ? formatRapidFixed(v, 6) : std::string("non-finite")) + " m/s)");
  }
  if (v < kMinSpeed) fail(what + " is below 1e-6 m/s (0.001 mm/s), the output resolution");
  if (v > kMaxSpeed) {
    fail(what + " " + formatRapidFixed(v, 3) + " m/s exceeds 7 m/s (the API is in m/s, not mm/s)");
  }
}

void requireNonNegative(double v, double max, const std::string& what, const std::string& unit) {
  if (!std::isfinite(v) || v < 0.0 || v > max) {
    fail(what + " must be in [0, " + formatRapidFixed(max, 0) + "] " + unit);
  }
}

void validateCommon(const RapidCommonOptions& o) {
  requireIdentifier(o.module_name, "module_name");
  requireIdentifier(o.routine_prefix, "routine_prefix");
  // Generated names append "_M002" / "_0001" / "_G001": keep them within 32 characters.
  if (o.module_name.size() > kMaxIdentifierLength - 5) {
    fail("module_name '" + o.module_name + "' is longer than 27 characters (module names get _M002 etc.)");
  }
  if (o.routine_prefix.size() > kMaxIdentifierLength - 5) {
    fail("routine_prefix '" + o.routine_prefix + "' is longer than 27 characters (routines get _0001 etc.)");
  }
  requireIdentifier(o.tool.name, "tool.name");
  requireIdentifier(o.wobj.name, "wobj.name");
  requireIdentifier(o.zone, "zone");
  requireIdentifier(o.laser_output, "laser_output");
  if (!isPrintableAscii(o.comment)) fail("comment must be printable ASCII");
  rapidString(o.wobj.ufmec, "wobj.ufmec");
  requirePoint(o.tool.head_offset, "tool.head_offset");
  requireNonNegative(o.tool.standoff, kMaxCoordinate, "tool.standoff", "m");
  quaternionText(o.tool.orientation, "tool.orientation");
  if (!std::isfinite(o.tool.mass) || o.tool.mass <= 0.0) fail("tool.mass must be > 0 kg");
  requirePoint(o.tool.centre_of_gravity, "tool.centre_of_gravity");
  if (!o.tool.inertia.allFinite() || o.tool.inertia.minCoeff() < 0.0) {
    fail("tool.inertia must be finite and >= 0 kg m^2");
  }
  frameText(o.wobj.uframe, "wobj.uframe");
  frameText(o.wobj.oframe, "wobj.oframe");
  quaternionText(o.target.orientation, "target.orientation");
  for (int i = 0; i < 3; ++i) {
    if (o.target.conf[i] < -4 || o.target.conf[i] > 3) fail("target.conf cf1/cf4/cf6 must be in [-4, 3]");
  }
  if (o.target.conf[3] < 0 || o.target.conf[3] > 7) fail("target.conf cfx must be in [0, 7]");
  if (o.target.positioner_eax_a) requireFinite(*o.target.positioner_eax_a, "target.positioner_eax_a");
  if (o.target.positioner_eax_b) requireFinite(*o.target.positioner_eax_b, "target.positioner_eax_b");
  requireSpeed(o.travel_speed, "travel_speed");
  requireNonNegative(o.approach_height, kMaxCoordinate, "approach_height", "m");
  requireNonNegative(o.retract_height, kMaxCoordinate, "retract_height", "m");
  if (o.max_targets_per_routine < 1) fail("max_targets_per_routine must be >= 1");
  if (o.max_targets_per_module < o.max_targets_per_routine || o.max_targets_per_module < 2) {
    fail("max_targets_per_module must be >= max_targets_per_routine and >= 2");
  }
}

void requireOutputs(const std::vector<std::string>& outputs) {
  std::set<std::string> seen;
  for (const auto& s : outputs) {
    requireIdentifier(s, "digital output");
    if (!seen.insert(upper(s)).second) fail("digital output '" + s + "' is listed twice");
  }
}

// --- RAPID text -----------------------------------------------------------------------------------
std::string mm(double metres) { return formatRapidMillimetres(metres); }

std::string quaternionText(const Eigen::Quaterniond& q_in, const std::string& what) {
  Eigen::Vector4d c(q_in.w(), q_in.x(), q_in.y(), q_in.z());
  if (!c.allFinite() || c.norm() < 1e-9) fail(what + " is not a valid (non-zero) quaternion");
  c.normalize();
  return "[" + formatRapidFixed(c[0], 6) + "," + formatRapidFixed(c[1], 6) + "," + formatRapidFixed(c[2], 6) + "," +
         formatRapidFixed(c[3], 6) + "]";
}

std::string positionText(const Point3& p) { return "[" + mm(p.x()) + "," + mm(p.y()) + "," + mm(p.z()) + "]"; }

std::string frameText(const RapidFrame& f, const std::string& what) {
  requirePoint(f.position, what + " position");
  return "[" + positionText(f.position) + "," + quaternionText(f.orientation, what) + "]";
}

namespace {
std::string boolText(bool b) { return b ? "TRUE" : "FALSE"; }
}  // namespace

std::string padded(std::size_t n, std::size_t width) {
  std::string s = std::to_string(n);
  while (s.size() < width) s.insert(0, "0");
  return s;
}

std::string speedNameFor(std::vector<std::pair<std::string, double>>& speeds,
                         std::map<long long, std::string>& by_value, double speed, const std::string& base,
                         bool numbered) {
  const long long key = std::llround(speed * 1e6);  // um/s
  auto it = by_value.find(key);
  if (it != by_value.end()) return it->second;
  const std::string name = numbered ? base + std::to_string(by_value.size() + 1) : base;
  by_value.emplace(key, name);
  speeds.emplace_back(name, speed);
  return name;
}

namespace {
std::string eaxText(const std::optional<double>& rad) {
  if (!rad) return kUnusedAxisText;
  return formatRapidFixed(*rad * kRadToDeg, 3);
}
}  // namespace

std::string robtargetText(const Point3& p, const RapidTargetOptions& t) {
  return "[" + positionText(p) + "," + quaternionText(t.orientation, "target.orientation") + ",[" +
         std::to_string(t.conf[0]) + "," + std::to_string(t.conf[1]) + "," + std::to_string(t.conf[2]) + "," +
         std::to_string(t.conf[3]) + "],[" + eaxText(t.positioner_eax_a) + "," + eaxText(t.positioner_eax_b) + "," +
         kUnusedAxisText + "," + kUnusedAxisText + "," + kUnusedAxisText + "," + kUnusedAxisText + "]]";
}

std::string toolText(const RapidToolOptions& t) {
  const Eigen::Quaterniond q = t.orientation.normalized();
  const Point3 tcp = t.head_offset + t.standoff * (q * Eigen::Vector3d::UnitZ());
  RapidFrame tframe{tcp, q};
  return "[" + boolText(t.robhold) + "," + frameText(tframe, "tool frame") + ",[" + formatRapidFixed(t.mass, 3) + "," +
         positionText(t.centre_of_gravity) + ",[1.000000,0.000000,0.000000,0.000000]," +
         formatRapidFixed(t.inertia.x(), 6) + "," + formatRapidFixed(t.inertia.y(), 6) + "," +
         formatRapidFixed(t.inertia.z(), 6) + "]]";
}

std::string wobjText(const RapidWorkObjectOptions& w) {
  return "[" + boolText(w.robhold) + "," + boolText(w.ufprog) + "," + rapidString(w.ufmec, "wobj.ufmec") + "," +
         frameText(w.uframe, "wobj.uframe") + "," + frameText(w.oframe, "wobj.oframe") + "]";
}

std::string speedText(double speed) {
  return "[" + formatRapidFixed(speed * 1000.0, 3) + "," + formatRapidFixed(kSpeedOrientation, 3) + "," +
         formatRapidFixed(kSpeedLinearExternal, 3) + "," + formatRapidFixed(kSpeedRotationalExternal, 3) + "]";
}

std::string triggText(const std::string& name, bool at_start, double lag, const std::string& output, int value) {
  // Distance 0 mm from the start (\Start) or from the end point of the TriggL movement.
  if (lag == 0.0) {
    return "TriggIO " + name + ", 0" + (at_start ? " \\Start" : "") + " \\DOp:=" + output + ", " +
           std::to_string(value) + ";";
  }
  return "TriggEquip " + name + ", 0" + (at_start ? " \\Start" : "") + ", " + formatRapidFixed(lag, 3) +
         " \\DOp:=" + output + ", " + std::to_string(value) + ";";
}

}  // namespace writer
}  // namespace rapid
}  // namespace laam
