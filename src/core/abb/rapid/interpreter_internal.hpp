// Private to the RAPID interpreter (rapid_lexer / rapid_types / rapid_parser / rapid_checker /
// rapid_task / rapid_motion .cpp): tokens, the language's types and instruction signatures,
// the static checker and the task's execution state. The public API is rapid_interpreter.hpp.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "laam_correction/abb/rapid/rapid_interpreter.hpp"
#include "laam_correction/abb/rapid/rapid_lexicon.hpp"

namespace laam {
namespace rapid {
namespace detail {

// --- lexer (rapid_lexer.cpp) ---------------------------------------------------------------------
// One token; `num` is set for Num, `text` holds the identifier / punctuation / string value.
struct Token {
  enum class T { Ident, Num, Str, Punct, End };
  T t = T::End;
  std::string text;
  double num = 0.0;
  int line = 0;
};

// Tokens of `src`, ending with an End token; throws RapidError(module_label, line, reason).
std::vector<Token> lex(const std::string& src, const std::string& module_label);

// --- types, signatures, predefined data (rapid_types.cpp) ---------------------------------------
// Shape of a data type: "num", "bool", "string" or an aggregate of component types.
const std::map<std::string, std::vector<std::string>>& recordTypes();
bool isKnownType(const std::string& t);
// Empty string if `v` has type `type`, else the reason.
std::string shapeError(const Value& v, const std::string& type);

struct Param {
  std::string type;  // "" = switch; "any" = any value
};
struct Signature {
  std::vector<std::string> positional;
  std::map<std::string, Param> optional;  // lower-case names
  bool motion = false;
};
// The supported instructions by lower-case name.
const std::map<std::string, Signature>& instructions();
// Predefined data of the controller's base modules (RAPID units): name -> (type, value).
const std::map<std::string, std::pair<std::string, Value>>& predefined();

// Component i of an aggregate as a num.
double num(const Value& v, std::size_t i);
// A pose value [[x,y,z] mm, [q1..q4]] as an isometry in metres.
Eigen::Isometry3d poseFromValue(const Value& pose);

// --- static checking (rapid_checker.cpp) --------------------------------------------------------
// Types and references of module `index` against all `modules`; `strict` also refuses
// unresolved references (link time). Throws RapidError naming the module and line.
void checkModule(const std::vector<Module>& modules, std::size_t index, const std::vector<std::string>& signals,
                 bool strict);

}  // namespace detail

// --- execution state of RapidTask (rapid_task.cpp, rapid_motion.cpp) ----------------------------
struct RapidTask::Frame {
  std::size_t module = 0;
  const std::vector<Statement>* body = nullptr;
  std::size_t pc = 0;
  const Statement* loop = nullptr;  // FOR / WHILE statement owning this block
  std::string loop_var;
  double loop_value = 0, loop_to = 0, loop_step = 1;
  bool routine_top = false;
  std::string routine;
};

struct RapidTask::Trigger {
  double s_fire = 0;  // path units along the motion
  double lag = 0;     // s (TriggEquip)
  std::string signal;
  int value = 0;
  bool fired = false;
};

struct RapidTask::Motion {
  enum class Type { Linear, Joint, Io, Wait } type = Type::Linear;
  int line = 0;
  std::string module;
  // Linear: TCP pose in the object frame, tool, work object value.
  Eigen::Isometry3d start_obj = Eigen::Isometry3d::Identity(), end_obj = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  Value wobj;
  std::array<double, 2> pos_start{}, pos_end{};
  Irb4400Joints q_start{}, q_end{};
  double length = 0;  // path units: m (TCP), rad (reorientation) or s (joint moves)
  double v_max = 0;   // path units / s
  double accel = 0;   // path units / s^2
  double v_end = 0;   // path units / s at the end point (0 at fine points)
  bool fine = true;
  double zone_radius = 0;  // m
  Eigen::Vector3d dir_start = Eigen::Vector3d::Zero(), dir_end = Eigen::Vector3d::Zero();
  std::vector<Trigger> triggers;
  // Io / Wait
  std::string signal;
  int value = 0;
  double duration = 0;
  // progress
  double s = 0, v = 0, settle = -1;
  bool started = false;

  // Interpolation at path parameter u in [0, 1] (the slice end and a trigger position share it).
  std::array<double, 2> positionerAt(double u) const {
    return {pos_start[0] + u * (pos_end[0] - pos_start[0]), pos_start[1] + u * (pos_end[1] - pos_start[1])};
  }
  Irb4400Joints jointsAt(double u) const {  // Joint motions
    Irb4400Joints q;
    for (int k = 0; k < 6; ++k) q[k] = q_start[k] + u * (q_end[k] - q_start[k]);
    return q;
  }
  Eigen::Isometry3d objectPoseAt(double u) const {  // Linear motions: TCP in the object frame
    Eigen::Isometry3d obj = Eigen::Isometry3d::Identity();
    obj.translation() = start_obj.translation() + u * (end_obj.translation() - start_obj.translation());
    obj.linear() =
        Eigen::Quaterniond(start_obj.linear()).slerp(u, Eigen::Quaterniond(end_obj.linear())).toRotationMatrix();
    return obj;
  }
};

}  // namespace rapid
}  // namespace laam
