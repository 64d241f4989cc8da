// RAPID static checks (types, references) and RapidProgram: loading and linking modules
// (see rapid_interpreter.hpp).
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "interpreter_internal.hpp"

namespace laam {
namespace rapid {

using namespace detail;

namespace {

struct Symbol {
  std::string type;
  bool constant = false;
  const Value* value = nullptr;  // predefined only
};

class Checker {
 public:
  Checker(const std::vector<Module>& modules, std::size_t index, const std::vector<std::string>& signals, bool strict)
      : modules_(modules), index_(index), strict_(strict) {
    for (const auto& s : signals) signals_.insert(lower(s));
  }

  void run() {
    const Module& m = modules_[index_];
    for (const auto& d : m.data) {
      if (!d.init) continue;
      const std::string t = typeOf(*d.init, {});
      if (t == "?") continue;
      if (!compatible(t, d.type)) fail(d.line, "initial value of '" + d.name + "' is " + t + ", not " + d.type);
      if (d.init->kind == Expr::Kind::Aggregate || d.init->kind == Expr::Kind::Literal) {
        Value v;
        if (constantValue(*d.init, &v)) {
          const std::string e = shapeError(v, d.type);
          if (!e.empty()) fail(d.line, "initial value of '" + d.name + "': " + e);
          checkValueRules(v, d.type, d.line, d.name);
        }
      }
    }
    for (const auto& r : m.routines) block(r.body, {});
  }

 private:
  [[noreturn]] void fail(int line, const std::string& why) const { throw RapidError(modules_[index_].name, line, why); }

  std::optional<Symbol> resolve(const std::string& name, const std::map<std::string, std::string>& locals) const {
    const std::string n = lower(name);
    if (auto it = locals.find(n); it != locals.end()) return Symbol{it->second, false, nullptr};
    for (const auto& d : modules_[index_].data)
      if (lower(d.name) == n) return Symbol{d.type, d.storage == DataDecl::Storage::Const, nullptr};
    for (std::size_t k = 0; k < modules_.size(); ++k) {
      if (k == index_) continue;
      for (const auto& d : modules_[k].data)
        if (!d.local && lower(d.name) == n) return Symbol{d.type, d.storage == DataDecl::Storage::Const, nullptr};
    }
    if (auto it = predefined().find(n); it != predefined().end())
      return Symbol{it->second.first, true, &it->second.second};
    if (signals_.count(n)) return Symbol{"signaldo", true, nullptr};
    return std::nullopt;
  }

  // The routine `name` visible from this module (its own first, then global ones), or nullptr.
  const Routine* findRoutine(const std::string& name) const {
    const std::string n = lower(name);
    for (const auto& r : modules_[index_].routines)
      if (lower(r.name) == n) return &r;
    for (std::size_t k = 0; k < modules_.size(); ++k)
      if (k != index_)
        for (const auto& r : modules_[k].routines)
          if (!r.local && lower(r.name) == n) return &r;
    return nullptr;
  }

  static bool compatible(const std::string& actual, const std::string& wanted) {
    if (actual == wanted || wanted == "any" || actual == "?") return true;
    if (actual == "aggregate") return recordTypes().count(wanted) > 0;
    return false;
  }

  // Static type of an expression: a type name, "aggregate" (untyped [..]) or "?" (unresolved).
  std::string typeOf(const Expr& e, const std::map<std::string, std::string>& locals) const {
    switch (e.kind) {
      case Expr::Kind::Literal:
        return e.literal.kind == Value::Kind::Num ? "num" : e.literal.kind == Value::Kind::Bool ? "bool" : "string";
      case Expr::Kind::Aggregate:
        for (const auto& i : e.items) typeOf(*i, locals);
        return "aggregate";
      case Expr::Kind::Name: {
        const auto s = resolve(e.name, locals);
        if (!s) {
          if (strict_) fail(e.line, "reference to unknown data '" + e.name + "'");
          return "?";
        }
        return s->type;
      }
      case Expr::Kind::Call: {
        const std::string f = lower(e.name);
        std::vector<std::string> t;
        for (const auto& i : e.items) t.push_back(typeOf(*i, locals));
        if (f == "offs") {
          if (!compatible(t[0], "robtarget")) fail(e.line, "Offs needs a robtarget");
          for (int k = 1; k < 4; ++k)
            if (!compatible(t[k], "num")) fail(e.line, "Offs offsets must be num");
          return "robtarget";
        }
        if (!compatible(t[0], "num")) fail(e.line, e.name + " needs a num");
        return "num";
      }
      case Expr::Kind::Unary: {
        const std::string t = typeOf(*e.items[0], locals);
        if (e.name == "NOT") {
          if (!compatible(t, "bool")) fail(e.line, "NOT needs a bool");
          return "bool";
        }
        if (!compatible(t, "num")) fail(e.line, "unary " + e.name + " needs a num");
        return "num";
      }
      case Expr::Kind::Binary: {
        const std::string a = typeOf(*e.items[0], locals);
        const std::string b = typeOf(*e.items[1], locals);
        const std::string& op = e.name;
        if (op == "AND" || op == "OR" || op == "XOR") {
          if (!compatible(a, "bool") || !compatible(b, "bool")) fail(e.line, op + " needs bool operands");
          return "bool";
        }
        if (op == "=" || op == "<>") {
          if (a != "?" && b != "?" && a != b) fail(e.line, "cannot compare " + a + " with " + b);
          return "bool";
        }
        if (op == "+" && a == "string" && b == "string") return "string";
        if (!compatible(a, "num") || !compatible(b, "num")) fail(e.line, "operator " + op + " needs num operands");
        return (op == "<" || op == ">" || op == "<=" || op == ">=") ? "bool" : "num";
      }
    }
    return "?";
  }

  bool constantValue(const Expr& e, Value* out) const {
    switch (e.kind) {
      case Expr::Kind::Literal:
        *out = e.literal;
        return true;
      case Expr::Kind::Aggregate: {
        out->kind = Value::Kind::Aggregate;
        out->items.clear();
        for (const auto& i : e.items) {
          Value v;
          if (!constantValue(*i, &v)) return false;
          out->items.push_back(v);
        }
        return true;
      }
      case Expr::Kind::Unary: {
        if (e.name != "-" && e.name != "+") return false;
        Value v;
        if (!constantValue(*e.items[0], &v) || v.kind != Value::Kind::Num) return false;
        *out = Value::ofNum(e.name == "-" ? -v.num : v.num);
        return true;
      }
      default:
        return false;
    }
  }

  void checkValueRules(const Value& v, const std::string& type, int line, const std::string& name) const {
    auto unitQuat = [&](const Value& q) {
      double n = 0;
      for (const auto& c : q.items) n += c.num * c.num;
      if (std::abs(std::sqrt(n) - 1.0) > 1e-4) fail(line, "orientation of '" + name + "' is not a unit quaternion");
    };
    if (type == "robtarget") unitQuat(v.items[1]);
    if (type == "tooldata") {
      unitQuat(v.items[1].items[1]);
      if (v.items[2].items[0].num <= 0.0) fail(line, "tool '" + name + "' has no load: mass must be > 0 kg");
    }
    if (type == "wobjdata") {
      unitQuat(v.items[3].items[1]);
      unitQuat(v.items[4].items[1]);
    }
    if (type == "speeddata")
      for (const auto& c : v.items)
        if (c.num <= 0.0) fail(line, "speeddata '" + name + "' must have positive speeds");
  }

  void block(const std::vector<Statement>& body, std::map<std::string, std::string> locals) {
    for (const auto& s : body) {
      switch (s.kind) {
        case Statement::Kind::Return:
          break;
        case Statement::Kind::Assign: {
          const auto sym = resolve(s.name, locals);
          const std::string t = typeOf(*s.condition, locals);
          if (!sym) {
            if (strict_) fail(s.line, "assignment to unknown data '" + s.name + "'");
            break;
          }
          if (sym->constant || locals.count(lower(s.name)))
            fail(s.line, "'" + s.name + "' is not assignable (CONST, loop variable or predefined)");
          if (!compatible(t, sym->type)) fail(s.line, "cannot assign " + t + " to " + sym->type + " '" + s.name + "'");
          break;
        }
        case Statement::Kind::If: {
          if (!compatible(typeOf(*s.condition, locals), "bool")) fail(s.line, "IF condition must be bool");
          block(s.body, locals);
          for (const auto& ei : s.elseifs) {
            if (!compatible(typeOf(*ei.first, locals), "bool")) fail(ei.first->line, "ELSEIF condition must be bool");
            block(ei.second, locals);
          }
          block(s.else_body, locals);
          break;
        }
        case Statement::Kind::While:
          if (!compatible(typeOf(*s.condition, locals), "bool")) fail(s.line, "WHILE condition must be bool");
          block(s.body, locals);
          break;
        case Statement::Kind::For: {
          for (const ExprPtr& x : {s.condition, s.to, s.step})
            if (x && !compatible(typeOf(*x, locals), "num")) fail(s.line, "FOR bounds must be num");
          auto inner = locals;
          inner[lower(s.loop_var)] = "num";
          block(s.body, inner);
          break;
        }
        case Statement::Kind::Call:
          call(s, locals);
          break;
      }
    }
  }

  void call(const Statement& s, const std::map<std::string, std::string>& locals) {
    const auto it = instructions().find(lower(s.name));
    if (it == instructions().end()) {
      const Routine* r = findRoutine(s.name);
      if (r && r->trap) fail(s.line, "'" + s.name + "' is a TRAP routine: it runs only through CONNECT, not by a call");
      if (!r) {
        if (resolve(s.name, locals)) fail(s.line, "'" + s.name + "' is data, not a procedure");
        if (strict_) fail(s.line, "reference to unknown procedure '" + s.name + "'");
      }
      return;
    }
    const Signature& sig = it->second;
    std::size_t k = 0;
    for (const auto& a : s.args) {
      std::string wanted;
      if (a.name.empty())
        wanted = sig.positional[k++];
      else if (a.value)
        wanted = sig.optional.at(lower(a.name)).type;
      else
        continue;
      if (wanted == "trap") {
        const Routine* r = findRoutine(a.value->name);
        if (r && !r->trap) fail(a.line, "CONNECT: '" + a.value->name + "' is a PROC, not a TRAP routine");
        if (!r && strict_) fail(a.line, "CONNECT: unknown trap routine '" + a.value->name + "'");
        continue;
      }
      if (wanted == "intnum") {
        const auto sym = a.value->kind == Expr::Kind::Name ? resolve(a.value->name, locals) : std::nullopt;
        if (a.value->kind != Expr::Kind::Name || (sym && sym->type != "intnum"))
          fail(a.line, s.name + ": expected a VAR intnum");
        if (!sym && strict_) fail(a.line, "reference to unknown data '" + a.value->name + "'");
        continue;
      }
      const std::string t = typeOf(*a.value, locals);
      if (wanted == "signaldo") {
        if (a.value->kind != Expr::Kind::Name) fail(a.line, s.name + ": expected a digital output signal");
        // The I/O configuration is known when a module loads: unknown signals never link.
        if (!signals_.count(lower(a.value->name)))
          fail(a.line, "unknown digital output '" + a.value->name + "' (not in the I/O configuration)");
        continue;
      }
      if (!compatible(t, wanted)) fail(a.line, s.name + ": argument is " + t + ", expected " + wanted);
      if (t == "aggregate") {
        Value v;
        if (constantValue(*a.value, &v)) {
          const std::string e = shapeError(v, wanted);
          if (!e.empty()) fail(a.line, s.name + ": " + e);
        }
      }
    }
  }

  const std::vector<Module>& modules_;
  std::size_t index_;
  bool strict_;
  std::set<std::string> signals_;
};

}  // namespace

namespace detail {
void checkModule(const std::vector<Module>& modules, std::size_t index, const std::vector<std::string>& signals,
                 bool strict) {
  Checker(modules, index, signals, strict).run();
}
}  // namespace detail

// ---------------------------------------------------------------------------------------
// RapidProgram
// ---------------------------------------------------------------------------------------
RapidProgram::RapidProgram(std::vector<std::string> signals) : signals_(std::move(signals)) {}

std::string RapidProgram::loadModule(const std::string& text, const std::string& file_name, bool replace) {
  Module m = parseModule(text, file_name);
  std::vector<Module> next = modules_;
  const auto same =
      std::find_if(next.begin(), next.end(), [&](const Module& x) { return lower(x.name) == lower(m.name); });
  std::size_t index = static_cast<std::size_t>(same - next.begin());
  if (same != next.end()) {
    if (!replace)
      throw RapidError(m.name, 0, "module " + m.name + " is already loaded (load with replace to overwrite)");
    next[index] = m;
  } else {
    index = next.size();
    next.push_back(m);
  }
  // Global names must be unique across the task.
  for (std::size_t k = 0; k < next.size(); ++k) {
    if (k == index) continue;
    std::set<std::string> globals;
    for (const auto& d : next[k].data)
      if (!d.local) globals.insert(lower(d.name));
    for (const auto& r : next[k].routines)
      if (!r.local) globals.insert(lower(r.name));
    for (const auto& d : m.data)
      if (!d.local && globals.count(lower(d.name)))
        throw RapidError(m.name, d.line, "global name '" + d.name + "' is already declared in module " + next[k].name);
    for (const auto& r : m.routines)
      if (!r.local && globals.count(lower(r.name)))
        throw RapidError(m.name, r.line,
                         "global routine '" + r.name + "' is already declared in module " + next[k].name);
  }
  checkModule(next, index, signals_, false);
  modules_ = std::move(next);
  return m.name;
}

void RapidProgram::unloadModule(const std::string& name) {
  auto it =
      std::find_if(modules_.begin(), modules_.end(), [&](const Module& x) { return lower(x.name) == lower(name); });
  if (it == modules_.end()) throw RapidError(name, 0, "module " + name + " is not loaded");
  modules_.erase(it);
}

std::vector<std::string> RapidProgram::moduleNames() const {
  std::vector<std::string> n;
  for (const auto& m : modules_) n.push_back(m.name);
  return n;
}

void RapidProgram::link() const {
  int mains = 0;
  for (const auto& m : modules_)
    for (const auto& r : m.routines)
      if (!r.local && !r.trap && lower(r.name) == "main") ++mains;
  if (mains == 0) throw RapidError("", 0, "no global PROC main() in the task (entry routine not found)");
  for (std::size_t k = 0; k < modules_.size(); ++k) checkModule(modules_, k, signals_, true);
}

}  // namespace rapid
}  // namespace laam
