// RAPID parser, linker and motion interpreter (see rapid_interpreter.hpp).
#include "laam_correction/abb/rapid/rapid_interpreter.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

namespace laam {
namespace rapid {

RapidError::RapidError(std::string module, int line, const std::string& reason)
    : std::runtime_error((module.empty() ? std::string("RAPID") : module) +
                         (line > 0 ? " line " + std::to_string(line) : std::string()) + ": " + reason),
      module_(std::move(module)),
      line_(line),
      reason_(reason) {}

Value Value::ofNum(double v) { Value x; x.kind = Kind::Num; x.num = v; return x; }
Value Value::ofBool(bool v) { Value x; x.kind = Kind::Bool; x.boolean = v; return x; }
Value Value::ofString(std::string s) { Value x; x.kind = Kind::String; x.str = std::move(s); return x; }

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kUnusedAxis = 8.9e9;  // RAPID 9E+09 marks an unused external axis

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

const std::set<std::string>& reservedWords() {
  static const std::set<std::string> words = {
      "ALIAS", "AND", "BACKWARD", "CASE", "CONNECT", "CONST", "DEFAULT", "DIV", "DO", "ELSE",
      "ELSEIF", "ENDFOR", "ENDFUNC", "ENDIF", "ENDMODULE", "ENDPROC", "ENDRECORD", "ENDTEST",
      "ENDTRAP", "ENDWHILE", "ERROR", "EXIT", "FALSE", "FOR", "FROM", "FUNC", "GOTO", "IF",
      "INOUT", "LOCAL", "MOD", "MODULE", "NOSTEPIN", "NOT", "NOVIEW", "OR", "PERS", "PROC",
      "RAISE", "READONLY", "RECORD", "RETRY", "RETURN", "STEP", "SYSMODULE", "TEST", "THEN",
      "TO", "TRAP", "TRUE", "TRYNEXT", "UNDO", "VAR", "VIEWONLY", "WHILE", "WITH", "XOR"};
  return words;
}

// ---------------------------------------------------------------------------------------
// Lexer
// ---------------------------------------------------------------------------------------
struct Token {
  enum class T { Ident, Num, Str, Punct, End };
  T t = T::End;
  std::string text;
  double num = 0.0;
  int line = 0;
};

std::vector<Token> lex(const std::string& src, const std::string& module_label) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  auto err = [&](const std::string& why) { throw RapidError(module_label, line, why); };
  while (i < src.size()) {
    const unsigned char c = static_cast<unsigned char>(src[i]);
    if (c >= 128) err("non-ASCII character (byte 0x" + [&] { std::ostringstream s; s << std::hex << int(c); return s.str(); }() + ")");
    if (c == '\n') { ++line; ++i; continue; }
    if (c == ' ' || c == '\t' || c == '\r') { ++i; continue; }
    if (c < 32) err("control character in program text");
    if (c == '!') { while (i < src.size() && src[i] != '\n') { if (static_cast<unsigned char>(src[i]) >= 128) err("non-ASCII character in comment"); ++i; } continue; }
    Token tok;
    tok.line = line;
    if (std::isalpha(c)) {
      std::size_t j = i;
      while (j < src.size() && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '_')) ++j;
      tok.t = Token::T::Ident;
      tok.text = src.substr(i, j - i);
      i = j;
    } else if (std::isdigit(c) || (c == '.' && i + 1 < src.size() && std::isdigit(static_cast<unsigned char>(src[i + 1])))) {
      std::size_t j = i;
      while (j < src.size() && std::isdigit(static_cast<unsigned char>(src[j]))) ++j;
      if (j < src.size() && src[j] == '.') { ++j; while (j < src.size() && std::isdigit(static_cast<unsigned char>(src[j]))) ++j; }
      if (j < src.size() && (src[j] == 'E' || src[j] == 'e')) {
        std::size_t k = j + 1;
        if (k < src.size() && (src[k] == '+' || src[k] == '-')) ++k;
        if (k >= src.size() || !std::isdigit(static_cast<unsigned char>(src[k]))) err("malformed number exponent");
        while (k < src.size() && std::isdigit(static_cast<unsigned char>(src[k]))) ++k;
        j = k;
      }
      if (j < src.size() && (std::isalpha(static_cast<unsigned char>(src[j])) || src[j] == '_')) err("malformed number '" + src.substr(i, j - i + 1) + "'");
      tok.t = Token::T::Num;
      tok.text = src.substr(i, j - i);
      std::istringstream in(tok.text);
      in.imbue(std::locale::classic());
      in >> tok.num;
      i = j;
    } else if (c == '"') {
      std::string s;
      std::size_t j = i + 1;
      for (;;) {
        if (j >= src.size() || src[j] == '\n') err("string not terminated on its line");
        if (src[j] == '"') {
          if (j + 1 < src.size() && src[j + 1] == '"') { s += '"'; j += 2; continue; }
          break;
        }
        s += src[j++];
      }
      if (s.size() > 80) err("string longer than 80 characters");
      tok.t = Token::T::Str;
      tok.text = s;
      i = j + 1;
    } else {
      static const char* two[] = {":=", "<>", "<=", ">="};
      tok.t = Token::T::Punct;
      bool done = false;
      for (const char* t : two) {
        if (src.compare(i, 2, t) == 0) { tok.text = t; i += 2; done = true; break; }
      }
      if (!done) {
        if (std::string(",;[]()\\+-*/<>=:{}").find(static_cast<char>(c)) == std::string::npos)
          err(std::string("unexpected character '") + static_cast<char>(c) + "'");
        tok.text = std::string(1, static_cast<char>(c));
        ++i;
      }
    }
    out.push_back(tok);
  }
  Token end;
  end.line = line;
  out.push_back(end);
  return out;
}

// ---------------------------------------------------------------------------------------
// Types and instruction signatures
// ---------------------------------------------------------------------------------------
// Shape of a data type: "num", "bool", "string" or an aggregate of component types.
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
  return t == "num" || t == "bool" || t == "string" || t == "triggdata" || recordTypes().count(t);
}

// Empty string if `v` has type `type`, else the reason.
std::string shapeError(const Value& v, const std::string& type) {
  if (type == "num") return v.kind == Value::Kind::Num ? "" : "expected a num";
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

struct Param {
  std::string type;  // "" = switch; "any" = any value
};
struct Signature {
  std::vector<std::string> positional;
  std::map<std::string, Param> optional;  // lower-case names
  bool motion = false;
};

const std::map<std::string, Signature>& instructions() {
  static const std::map<std::string, Signature> sig = [] {
    std::map<std::string, Signature> m;
    const std::map<std::string, Param> move_opts = {
        {"conc", {""}}, {"id", {"num"}}, {"v", {"num"}}, {"t", {"num"}}, {"z", {"num"}},
        {"inpos", {"any"}}, {"wobj", {"wobjdata"}}, {"corr", {""}}, {"tload", {"loaddata"}}};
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
    m["triggequip"] = {{"triggdata", "num", "num", "num"},
                       {{"start", {""}}, {"dop", {"signaldo"}}}};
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
    return m;
  }();
  return sig;
}

// Predefined data of the controller's base modules (RAPID units).
const std::map<std::string, std::pair<std::string, Value>>& predefined() {
  static const std::map<std::string, std::pair<std::string, Value>> p = [] {
    std::map<std::string, std::pair<std::string, Value>> m;
    auto agg = [](std::vector<Value> items) { Value v; v.kind = Value::Kind::Aggregate; v.items = std::move(items); return v; };
    auto nums = [&](std::vector<double> xs) { std::vector<Value> items; for (double x : xs) items.push_back(Value::ofNum(x)); return agg(items); };
    auto zone = [&](bool fine, double tcp, double ori, double eax, double zori, double leax, double reax) {
      return agg({Value::ofBool(fine), Value::ofNum(tcp), Value::ofNum(ori), Value::ofNum(eax), Value::ofNum(zori), Value::ofNum(leax), Value::ofNum(reax)});
    };
    m["fine"] = {"zonedata", zone(true, 0, 0, 0, 0, 0, 0)};
    m["z0"] = {"zonedata", zone(false, 0.3, 0.3, 0.3, 0.03, 0.3, 0.03)};
    for (int z : {1, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150, 200})
      m["z" + std::to_string(z)] = {"zonedata", zone(false, z, 1.5 * z, 1.5 * z, 0.15 * z, 1.5 * z, 0.15 * z)};
    for (int v : {5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800, 1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000})
      m["v" + std::to_string(v)] = {"speeddata", nums({double(v), 500, 5000, 1000})};
    m["vmax"] = {"speeddata", nums({7000, 500, 5000, 1000})};
    const Value pose0 = agg({nums({0, 0, 0}), nums({1, 0, 0, 0})});
    const Value load0 = agg({Value::ofNum(0.001), nums({0, 0, 0.001}), nums({1, 0, 0, 0}), Value::ofNum(0), Value::ofNum(0), Value::ofNum(0)});
    m["load0"] = {"loaddata", load0};
    m["tool0"] = {"tooldata", agg({Value::ofBool(true), pose0, load0})};
    m["wobj0"] = {"wobjdata", agg({Value::ofBool(false), Value::ofBool(true), Value::ofString(""), pose0, pose0})};
    return m;
  }();
  return p;
}

// ---------------------------------------------------------------------------------------
// Parser
// ---------------------------------------------------------------------------------------
class Parser {
 public:
  Parser(const std::string& text, std::string label) : label_(std::move(label)), toks_(lex(text, label_)) {}

  Module parse() {
    Module m;
    expectKeyword("MODULE");
    m.name = identifier("module name");
    label_ = m.name;
    if (acceptPunct("(")) {
      static const std::set<std::string> attrs = {"SYSMODULE", "NOVIEW", "NOSTEPIN", "VIEWONLY", "READONLY"};
      do {
        const Token t = next();
        if (t.t != Token::T::Ident || !attrs.count(upper(t.text))) fail(t.line, "unknown module attribute '" + t.text + "'");
        m.attributes.push_back(upper(t.text));
      } while (acceptPunct(","));
      expectPunct(")");
    }
    std::set<std::string> names;
    auto claim = [&](const std::string& n, int line) {
      if (!names.insert(lower(n)).second) fail(line, "name '" + n + "' declared twice in the module");
    };
    bool seen_routine = false;
    for (;;) {
      const Token& t = peek();
      if (t.t == Token::T::End) fail(t.line, "missing ENDMODULE");
      if (isKeyword(t, "ENDMODULE")) { next(); break; }
      bool local = false;
      std::size_t save = pos_;
      if (isKeyword(t, "LOCAL") || isKeyword(t, "TASK")) { local = isKeyword(t, "LOCAL"); next(); }
      const Token& k = peek();
      if (isKeyword(k, "PROC")) {
        Routine r = routine(local);
        claim(r.name, r.line);
        m.routines.push_back(std::move(r));
        seen_routine = true;
      } else if (isKeyword(k, "FUNC") || isKeyword(k, "TRAP") || isKeyword(k, "RECORD") || isKeyword(k, "ALIAS")) {
        fail(k.line, upper(k.text) + " declarations are not supported by the emulator");
      } else if (isKeyword(k, "CONST") || isKeyword(k, "VAR") || isKeyword(k, "PERS")) {
        if (seen_routine) fail(k.line, "data declaration after a routine (declarations come first)");
        pos_ = save;
        DataDecl d = declaration();
        claim(d.name, d.line);
        m.data.push_back(std::move(d));
      } else {
        fail(k.line, "expected a declaration, PROC or ENDMODULE, found '" + k.text + "'");
      }
    }
    if (peek().t != Token::T::End) fail(peek().line, "text after ENDMODULE");
    return m;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& why) { throw RapidError(label_, line, why); }
  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  Token next() { Token t = peek(); if (pos_ < toks_.size() - 1) ++pos_; return t; }
  static bool isKeyword(const Token& t, const char* kw) { return t.t == Token::T::Ident && upper(t.text) == kw; }
  static bool isPunct(const Token& t, const char* p) { return t.t == Token::T::Punct && t.text == p; }
  bool acceptPunct(const char* p) { if (isPunct(peek(), p)) { next(); return true; } return false; }
  bool acceptKeyword(const char* kw) { if (isKeyword(peek(), kw)) { next(); return true; } return false; }
  void expectPunct(const char* p) {
    if (!acceptPunct(p)) fail(peek().line, std::string("expected '") + p + "', found '" + describe(peek()) + "'");
  }
  void expectKeyword(const char* kw) {
    if (!acceptKeyword(kw)) fail(peek().line, std::string("expected ") + kw + ", found '" + describe(peek()) + "'");
  }
  static std::string describe(const Token& t) { return t.t == Token::T::End ? "end of file" : t.text; }

  std::string identifier(const char* what) {
    const Token t = next();
    if (t.t != Token::T::Ident) fail(t.line, std::string("expected ") + what + ", found '" + describe(t) + "'");
    if (t.text.size() > 32) fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
    if (reservedWords().count(upper(t.text))) fail(t.line, "'" + t.text + "' is a reserved word");
    return t.text;
  }

  DataDecl declaration() {
    DataDecl d;
    if (acceptKeyword("LOCAL")) d.local = true;
    else acceptKeyword("TASK");
    d.line = peek().line;
    const Token s = next();
    d.storage = isKeyword(s, "CONST") ? DataDecl::Storage::Const
                : isKeyword(s, "PERS") ? DataDecl::Storage::Pers : DataDecl::Storage::Var;
    const Token type = next();
    if (type.t != Token::T::Ident) fail(type.line, "expected a data type");
    d.type = lower(type.text);
    if (!isKnownType(d.type)) fail(type.line, "unknown data type '" + type.text + "'");
    d.name = identifier("data name");
    if (isPunct(peek(), "{")) fail(peek().line, "arrays are not supported by the emulator");
    if (acceptPunct(":=")) d.init = expression();
    expectPunct(";");
    if (d.type == "triggdata") {
      if (d.storage != DataDecl::Storage::Var) fail(d.line, "triggdata '" + d.name + "' must be declared VAR");
      if (d.init) fail(d.line, "triggdata '" + d.name + "' cannot have an initial value");
    } else if (!d.init && d.storage != DataDecl::Storage::Var) {
      fail(d.line, std::string(d.storage == DataDecl::Storage::Const ? "CONST" : "PERS") + " '" + d.name + "' needs an initial value");
    }
    return d;
  }

  Routine routine(bool local) {
    Routine r;
    r.local = local;
    r.line = peek().line;
    expectKeyword("PROC");
    r.name = identifier("routine name");
    expectPunct("(");
    if (!isPunct(peek(), ")")) fail(peek().line, "routine parameters are not supported by the emulator");
    expectPunct(")");
    r.body = statements({"ENDPROC"});
    if (isKeyword(peek(), "ERROR") || isKeyword(peek(), "UNDO") || isKeyword(peek(), "BACKWARD"))
      fail(peek().line, "ERROR / UNDO / BACKWARD handlers are not supported by the emulator");
    r.end_line = peek().line;
    expectKeyword("ENDPROC");
    return r;
  }

  std::vector<Statement> statements(const std::set<std::string>& terminators) {
    std::vector<Statement> out;
    for (;;) {
      const Token& t = peek();
      if (t.t == Token::T::End) fail(t.line, "unexpected end of file inside a routine");
      if (t.t == Token::T::Ident && terminators.count(upper(t.text))) return out;
      if (t.t == Token::T::Ident && (upper(t.text) == "ERROR" || upper(t.text) == "UNDO" || upper(t.text) == "BACKWARD")) return out;
      out.push_back(statement());
    }
  }

  Statement statement() {
    Statement s;
    const Token t = next();
    s.line = t.line;
    if (t.t != Token::T::Ident) fail(t.line, "expected an instruction, found '" + describe(t) + "'");
    const std::string kw = upper(t.text);
    if (kw == "IF") {
      s.kind = Statement::Kind::If;
      s.condition = expression();
      expectKeyword("THEN");
      s.body = statements({"ELSEIF", "ELSE", "ENDIF"});
      while (acceptKeyword("ELSEIF")) {
        ExprPtr c = expression();
        expectKeyword("THEN");
        s.elseifs.emplace_back(c, statements({"ELSEIF", "ELSE", "ENDIF"}));
      }
      if (acceptKeyword("ELSE")) s.else_body = statements({"ENDIF"});
      expectKeyword("ENDIF");
      return s;
    }
    if (kw == "FOR") {
      s.kind = Statement::Kind::For;
      s.loop_var = identifier("loop variable");
      expectKeyword("FROM");
      s.condition = expression();
      expectKeyword("TO");
      s.to = expression();
      if (acceptKeyword("STEP")) s.step = expression();
      expectKeyword("DO");
      s.body = statements({"ENDFOR"});
      expectKeyword("ENDFOR");
      return s;
    }
    if (kw == "WHILE") {
      s.kind = Statement::Kind::While;
      s.condition = expression();
      expectKeyword("DO");
      s.body = statements({"ENDWHILE"});
      expectKeyword("ENDWHILE");
      return s;
    }
    if (kw == "RETURN") {
      s.kind = Statement::Kind::Return;
      if (!isPunct(peek(), ";")) fail(peek().line, "RETURN with a value is only allowed in functions");
      expectPunct(";");
      return s;
    }
    if (reservedWords().count(kw) && kw != "EXIT") fail(t.line, "unexpected '" + t.text + "'");
    if (t.text.size() > 32) fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
    s.name = t.text;
    if (acceptPunct(":=")) {
      s.kind = Statement::Kind::Assign;
      s.condition = expression();
      expectPunct(";");
      return s;
    }
    s.kind = Statement::Kind::Call;
    bool first = true;
    while (!isPunct(peek(), ";")) {
      if (peek().t == Token::T::End) fail(peek().line, "missing ';'");
      Argument a;
      a.line = peek().line;
      if (acceptPunct("\\")) {
        a.name = identifier("optional argument name");
        if (acceptPunct(":=")) a.value = expression();
      } else {
        if (!first) {
          if (!acceptPunct(",")) fail(peek().line, "expected ',' or ';', found '" + describe(peek()) + "'");
          if (isPunct(peek(), "\\")) fail(peek().line, "',' before an optional argument");
        }
        a.value = expression();
      }
      // An optional argument written first is followed by ',' before the next positional one.
      if (!a.name.empty() && isPunct(peek(), ",") && !isPunct(peek(1), "\\")) {
        next();
        Argument b;
        b.line = peek().line;
        b.value = expression();
        s.args.push_back(std::move(a));
        s.args.push_back(std::move(b));
        first = false;
        continue;
      }
      s.args.push_back(std::move(a));
      first = false;
    }
    expectPunct(";");
    checkSignature(s);
    return s;
  }

  void checkSignature(const Statement& s) {
    const auto it = instructions().find(lower(s.name));
    if (it == instructions().end()) {
      if (!s.args.empty()) fail(s.line, "'" + s.name + "' is not a known instruction (procedure calls with arguments are not supported)");
      return;  // a procedure call, resolved when linking
    }
    const Signature& sig = it->second;
    std::size_t npos = 0;
    std::set<std::string> seen;
    for (const auto& a : s.args) {
      if (a.name.empty()) { ++npos; continue; }
      const std::string n = lower(a.name);
      const auto o = sig.optional.find(n);
      if (o == sig.optional.end()) fail(a.line, s.name + " has no optional argument \\" + a.name);
      if (!seen.insert(n).second) fail(a.line, "optional argument \\" + a.name + " given twice");
      if (o->second.type.empty() && a.value) fail(a.line, "\\" + a.name + " is a switch and takes no value");
      if (!o->second.type.empty() && !a.value) fail(a.line, "\\" + a.name + " needs a value (\\" + a.name + ":=...)");
    }
    if (npos != sig.positional.size())
      fail(s.line, s.name + " takes " + std::to_string(sig.positional.size()) + " required arguments, got " + std::to_string(npos));
    const std::string n = lower(s.name);
    if ((n == "confj" || n == "confl") && seen.size() != 1) fail(s.line, s.name + " needs exactly one of \\On or \\Off");
    if ((n == "triggio" || n == "triggequip") && !seen.count("dop"))
      fail(s.line, s.name + " without \\DOp (only digital-output events are supported by the emulator)");
  }

  // Expressions: OR < AND < NOT < comparison < + - < * / DIV MOD < unary < primary.
  ExprPtr expression() { return orExpr(); }
  ExprPtr binary(const std::string& op, ExprPtr a, ExprPtr b, int line) {
    auto e = std::make_shared<Expr>();
    e->kind = Expr::Kind::Binary;
    e->name = op;
    e->items = {std::move(a), std::move(b)};
    e->line = line;
    return e;
  }
  ExprPtr orExpr() {
    ExprPtr a = andExpr();
    while (isKeyword(peek(), "OR") || isKeyword(peek(), "XOR")) { const Token t = next(); a = binary(upper(t.text), a, andExpr(), t.line); }
    return a;
  }
  ExprPtr andExpr() {
    ExprPtr a = notExpr();
    while (isKeyword(peek(), "AND")) { const Token t = next(); a = binary("AND", a, notExpr(), t.line); }
    return a;
  }
  ExprPtr notExpr() {
    if (isKeyword(peek(), "NOT")) {
      const Token t = next();
      auto e = std::make_shared<Expr>();
      e->kind = Expr::Kind::Unary;
      e->name = "NOT";
      e->items = {notExpr()};
      e->line = t.line;
      return e;
    }
    return comparison();
  }
  ExprPtr comparison() {
    ExprPtr a = additive();
    for (const char* op : {"=", "<>", "<", ">", "<=", ">="}) {
      if (isPunct(peek(), op)) { const Token t = next(); return binary(op, a, additive(), t.line); }
    }
    return a;
  }
  ExprPtr additive() {
    ExprPtr a = term();
    while (isPunct(peek(), "+") || isPunct(peek(), "-")) { const Token t = next(); a = binary(t.text, a, term(), t.line); }
    return a;
  }
  ExprPtr term() {
    ExprPtr a = unary();
    while (isPunct(peek(), "*") || isPunct(peek(), "/") || isKeyword(peek(), "DIV") || isKeyword(peek(), "MOD")) {
      const Token t = next();
      a = binary(t.t == Token::T::Punct ? t.text : upper(t.text), a, unary(), t.line);
    }
    return a;
  }
  ExprPtr unary() {
    if (isPunct(peek(), "-") || isPunct(peek(), "+")) {
      const Token t = next();
      auto e = std::make_shared<Expr>();
      e->kind = Expr::Kind::Unary;
      e->name = t.text;
      e->items = {unary()};
      e->line = t.line;
      return e;
    }
    return primary();
  }
  ExprPtr primary() {
    const Token t = next();
    auto e = std::make_shared<Expr>();
    e->line = t.line;
    if (t.t == Token::T::Num) { e->literal = Value::ofNum(t.num); return e; }
    if (t.t == Token::T::Str) { e->literal = Value::ofString(t.text); return e; }
    if (isPunct(t, "(")) { ExprPtr inner = expression(); expectPunct(")"); return inner; }
    if (isPunct(t, "[")) {
      e->kind = Expr::Kind::Aggregate;
      if (!isPunct(peek(), "]")) {
        do { e->items.push_back(expression()); } while (acceptPunct(","));
      }
      expectPunct("]");
      return e;
    }
    if (t.t == Token::T::Ident) {
      if (upper(t.text) == "TRUE" || upper(t.text) == "FALSE") { e->literal = Value::ofBool(upper(t.text) == "TRUE"); return e; }
      if (reservedWords().count(upper(t.text))) fail(t.line, "unexpected '" + t.text + "' in an expression");
      if (t.text.size() > 32) fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
      e->name = t.text;
      if (acceptPunct("(")) {
        e->kind = Expr::Kind::Call;
        const std::string f = lower(t.text);
        if (f != "offs" && f != "abs" && f != "sqrt") fail(t.line, "function '" + t.text + "' is not supported by the emulator");
        if (!isPunct(peek(), ")")) { do { e->items.push_back(expression()); } while (acceptPunct(",")); }
        expectPunct(")");
        if ((f == "offs" && e->items.size() != 4) || (f != "offs" && e->items.size() != 1))
          fail(t.line, "wrong number of arguments to " + t.text);
        return e;
      }
      e->kind = Expr::Kind::Name;
      return e;
    }
    fail(t.line, "expected a value, found '" + describe(t) + "'");
  }

  std::string label_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------
// Static checking (types and references), shared by loadModule and link
// ---------------------------------------------------------------------------------------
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
    if (auto it = predefined().find(n); it != predefined().end()) return Symbol{it->second.first, true, &it->second.second};
    if (signals_.count(n)) return Symbol{"signaldo", true, nullptr};
    return std::nullopt;
  }

  bool routineExists(const std::string& name) const {
    const std::string n = lower(name);
    for (const auto& r : modules_[index_].routines) if (lower(r.name) == n) return true;
    for (std::size_t k = 0; k < modules_.size(); ++k)
      if (k != index_) for (const auto& r : modules_[k].routines) if (!r.local && lower(r.name) == n) return true;
    return false;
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
          for (int k = 1; k < 4; ++k) if (!compatible(t[k], "num")) fail(e.line, "Offs offsets must be num");
          return "robtarget";
        }
        if (!compatible(t[0], "num")) fail(e.line, e.name + " needs a num");
        return "num";
      }
      case Expr::Kind::Unary: {
        const std::string t = typeOf(*e.items[0], locals);
        if (e.name == "NOT") { if (!compatible(t, "bool")) fail(e.line, "NOT needs a bool"); return "bool"; }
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
      case Expr::Kind::Literal: *out = e.literal; return true;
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
      default: return false;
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
    if (type == "wobjdata") { unitQuat(v.items[3].items[1]); unitQuat(v.items[4].items[1]); }
    if (type == "speeddata")
      for (const auto& c : v.items) if (c.num <= 0.0) fail(line, "speeddata '" + name + "' must have positive speeds");
  }

  void block(const std::vector<Statement>& body, std::map<std::string, std::string> locals) {
    for (const auto& s : body) {
      switch (s.kind) {
        case Statement::Kind::Return: break;
        case Statement::Kind::Assign: {
          const auto sym = resolve(s.name, locals);
          const std::string t = typeOf(*s.condition, locals);
          if (!sym) { if (strict_) fail(s.line, "assignment to unknown data '" + s.name + "'"); break; }
          if (sym->constant || locals.count(lower(s.name))) fail(s.line, "'" + s.name + "' is not assignable (CONST, loop variable or predefined)");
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
        case Statement::Kind::Call: call(s, locals); break;
      }
    }
  }

  void call(const Statement& s, const std::map<std::string, std::string>& locals) {
    const auto it = instructions().find(lower(s.name));
    if (it == instructions().end()) {
      if (!routineExists(s.name)) {
        if (resolve(s.name, locals)) fail(s.line, "'" + s.name + "' is data, not a procedure");
        if (strict_) fail(s.line, "reference to unknown procedure '" + s.name + "'");
      }
      return;
    }
    const Signature& sig = it->second;
    std::size_t k = 0;
    for (const auto& a : s.args) {
      std::string wanted;
      if (a.name.empty()) wanted = sig.positional[k++];
      else if (a.value) wanted = sig.optional.at(lower(a.name)).type;
      else continue;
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

Module parseModule(const std::string& text, const std::string& file_name) {
  return Parser(text, file_name).parse();
}

// ---------------------------------------------------------------------------------------
// RapidProgram
// ---------------------------------------------------------------------------------------
RapidProgram::RapidProgram(std::vector<std::string> signals) : signals_(std::move(signals)) {}

std::string RapidProgram::loadModule(const std::string& text, const std::string& file_name, bool replace) {
  Module m = parseModule(text, file_name);
  std::vector<Module> next = modules_;
  const auto same = std::find_if(next.begin(), next.end(), [&](const Module& x) { return lower(x.name) == lower(m.name); });
  std::size_t index = static_cast<std::size_t>(same - next.begin());
  if (same != next.end()) {
    if (!replace) throw RapidError(m.name, 0, "module " + m.name + " is already loaded (load with replace to overwrite)");
    next[index] = m;
  } else {
    index = next.size();
    next.push_back(m);
  }
  // Global names must be unique across the task.
  for (std::size_t k = 0; k < next.size(); ++k) {
    if (k == index) continue;
    std::set<std::string> globals;
    for (const auto& d : next[k].data) if (!d.local) globals.insert(lower(d.name));
    for (const auto& r : next[k].routines) if (!r.local) globals.insert(lower(r.name));
    for (const auto& d : m.data)
      if (!d.local && globals.count(lower(d.name)))
        throw RapidError(m.name, d.line, "global name '" + d.name + "' is already declared in module " + next[k].name);
    for (const auto& r : m.routines)
      if (!r.local && globals.count(lower(r.name)))
        throw RapidError(m.name, r.line, "global routine '" + r.name + "' is already declared in module " + next[k].name);
  }
  Checker(next, index, signals_, false).run();
  modules_ = std::move(next);
  return m.name;
}

void RapidProgram::unloadModule(const std::string& name) {
  auto it = std::find_if(modules_.begin(), modules_.end(), [&](const Module& x) { return lower(x.name) == lower(name); });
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
      if (!r.local && lower(r.name) == "main") ++mains;
  if (mains == 0) throw RapidError("", 0, "no global PROC main() in the task (entry routine not found)");
  for (std::size_t k = 0; k < modules_.size(); ++k) Checker(modules_, k, signals_, true).run();
}

// ---------------------------------------------------------------------------------------
// RapidTask
// ---------------------------------------------------------------------------------------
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
  double length = 0;   // path units: m (TCP), rad (reorientation) or s (joint moves)
  double v_max = 0;    // path units / s
  double accel = 0;    // path units / s^2
  double v_end = 0;    // path units / s at the end point (0 at fine points)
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
};

RapidTask::RapidTask(MotionConfig config, std::vector<std::string> signals)
    : config_(std::move(config)), signal_names_(std::move(signals)) {
  for (const auto& s : signal_names_) outputs_[s] = 0;
  joints_ = config_.initial_joints;
}

RapidTask::~RapidTask() = default;

namespace {
double num(const Value& v, std::size_t i) { return v.items.at(i).num; }
Eigen::Isometry3d poseFromValue(const Value& pose) {  // [[x,y,z] mm, [q1..q4]]
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Value& p = pose.items.at(0);
  const Value& q = pose.items.at(1);
  t.translation() = Eigen::Vector3d(num(p, 0), num(p, 1), num(p, 2)) * 1e-3;
  t.linear() = Eigen::Quaterniond(num(q, 0), num(q, 1), num(q, 2), num(q, 3)).normalized().toRotationMatrix();
  return t;
}
}  // namespace

void RapidTask::resetProgramPointer(const RapidProgram& program) {
  program.link();
  modules_ = program.modules();
  module_data_.assign(modules_.size(), {});
  frames_.clear();
  queue_.clear();
  program_done_ = false;
  stop_requested_ = false;
  acc_factor_ = 1.0;
  vel_override_ = 1.0;
  vel_max_ = 1e9;
  state_ = State::Stopped;
  // Data values: initialisers are evaluated in declaration order (they may use earlier CONSTs).
  for (std::size_t k = 0; k < modules_.size(); ++k) {
    frames_.push_back(Frame{k, nullptr, 0, nullptr, "", 0, 0, 1, true, ""});
    for (const auto& d : modules_[k].data) {
      Value v;
      if (d.type == "triggdata") {
        v.kind = Value::Kind::Aggregate;  // [distance mm, start, lag s, signal, value, defined]
        v.items = {Value::ofNum(0), Value::ofBool(false), Value::ofNum(0), Value::ofString(""), Value::ofNum(0), Value::ofBool(false)};
      } else if (d.init) {
        v = eval(*d.init);
      } else if (d.type == "num") {
        v = Value::ofNum(0);
      } else if (d.type == "bool") {
        v = Value::ofBool(false);
      } else if (d.type == "string") {
        v = Value::ofString("");
      } else {
        v.kind = Value::Kind::Aggregate;
      }
      module_data_[k][lower(d.name)] = v;
    }
    frames_.clear();
  }
  for (std::size_t k = 0; k < modules_.size(); ++k) {
    for (const auto& r : modules_[k].routines) {
      if (!r.local && lower(r.name) == "main") {
        frames_.push_back(Frame{k, &r.body, 0, nullptr, "", 0, 0, 1, true, r.name});
      }
    }
  }
  frames_ready_ = true;
}

void RapidTask::clearProgramPointer() {
  frames_.clear();
  queue_.clear();
  frames_ready_ = false;
  program_done_ = false;
  stop_requested_ = false;
  state_ = State::Stopped;
}

void RapidTask::start() {
  if (!frames_ready_) throw std::logic_error("no program pointer: reset it to main first");
  stop_requested_ = false;
  state_ = State::Running;
}

void RapidTask::stop() {
  if (state_ == State::Running) stop_requested_ = true;
}

void RapidTask::emergencyStop() {
  if (!queue_.empty()) queue_.front()->v = 0;
  stop_requested_ = false;
  state_ = State::Stopped;
}

int RapidTask::output(const std::string& signal) const {
  for (const auto& [name, value] : outputs_) if (lower(name) == lower(signal)) return value;
  return -1;
}

bool RapidTask::setOutput(const std::string& signal, int value) {
  for (auto& [name, v] : outputs_) {
    if (lower(name) == lower(signal)) {
      if (v != value) setOutputEvent(name, value);
      return true;
    }
  }
  return false;
}

void RapidTask::setOutputEvent(const std::string& signal, int value) {
  std::string canonical = signal;
  for (auto& [name, v] : outputs_) {
    if (lower(name) == lower(signal)) { v = value; canonical = name; }
  }
  if (on_io) {
    IoEvent e;
    e.time = time_;
    e.signal = canonical;
    e.value = value;
    e.tcp_in_wobj = tcpInWobj().translation();
    on_io(e);
  }
}

Eigen::Isometry3d RapidTask::tcpInWorld() const {
  return irb4400Forward(joints_) * rapidTool0InUrdfTool0() * active_tool_;
}

Eigen::Isometry3d RapidTask::tcpInWobj() const {
  const Eigen::Isometry3d wobj = active_wobj_value_ ? wobjFrame(*active_wobj_value_, positioner_) : Eigen::Isometry3d::Identity();
  return wobj.inverse() * tcpInWorld();
}

std::string RapidTask::pointerModule() const {
  if (frames_.empty()) return "";
  return modules_[frames_.back().module].name;
}
std::string RapidTask::pointerRoutine() const {
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) if (it->routine_top) return it->routine;
  return "";
}
int RapidTask::pointerLine() const {
  if (frames_.empty()) return 0;
  const Frame& f = frames_.back();
  if (f.body && f.pc < f.body->size()) return (*f.body)[f.pc].line;
  return 0;
}

void RapidTask::fail(int line, const std::string& reason) {
  const std::string module = pointerModule();
  // An execution error stops motion at once, switches every output off (process safety:
  // the laser never stays on after a fault) and needs a new program pointer.
  queue_.clear();
  state_ = State::Stopped;
  stop_requested_ = false;
  frames_ready_ = false;
  frames_.clear();
  for (auto& [name, v] : outputs_) if (v != 0) setOutputEvent(name, 0);
  if (on_error) on_error(line, module, reason);
}

Value* RapidTask::lookup(const std::string& name) {
  const std::string n = lower(name);
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    if (!it->loop_var.empty() && lower(it->loop_var) == n) { loop_value_ = Value::ofNum(it->loop_value); return &loop_value_; }
    if (it->routine_top) break;
  }
  const std::size_t cur = frames_.empty() ? 0 : frames_.back().module;
  if (cur < module_data_.size()) {
    if (auto it = module_data_[cur].find(n); it != module_data_[cur].end()) return &it->second;
  }
  for (std::size_t k = 0; k < modules_.size(); ++k) {
    if (k == cur) continue;
    for (const auto& d : modules_[k].data)
      if (!d.local && lower(d.name) == n) return &module_data_[k][n];
  }
  if (auto it = predefined().find(n); it != predefined().end()) return const_cast<Value*>(&it->second.second);
  return nullptr;
}

Value RapidTask::eval(const Expr& e) {
  switch (e.kind) {
    case Expr::Kind::Literal: return e.literal;
    case Expr::Kind::Aggregate: {
      Value v;
      v.kind = Value::Kind::Aggregate;
      for (const auto& i : e.items) v.items.push_back(eval(*i));
      return v;
    }
    case Expr::Kind::Name: {
      const Value* v = lookup(e.name);
      if (!v) throw RapidError("", e.line, "unknown data '" + e.name + "'");
      return *v;
    }
    case Expr::Kind::Call: {
      const std::string f = lower(e.name);
      if (f == "offs") {
        Value p = eval(*e.items[0]);
        for (int k = 0; k < 3; ++k) p.items[0].items[k].num += eval(*e.items[k + 1]).num;
        return p;
      }
      const double x = eval(*e.items[0]).num;
      if (f == "sqrt") {
        if (x < 0) throw RapidError("", e.line, "Sqrt of a negative number");
        return Value::ofNum(std::sqrt(x));
      }
      return Value::ofNum(std::abs(x));
    }
    case Expr::Kind::Unary: {
      const Value a = eval(*e.items[0]);
      if (e.name == "NOT") return Value::ofBool(!a.boolean);
      return Value::ofNum(e.name == "-" ? -a.num : a.num);
    }
    case Expr::Kind::Binary: {
      const Value a = eval(*e.items[0]);
      const Value b = eval(*e.items[1]);
      const std::string& op = e.name;
      if (op == "AND") return Value::ofBool(a.boolean && b.boolean);
      if (op == "OR") return Value::ofBool(a.boolean || b.boolean);
      if (op == "XOR") return Value::ofBool(a.boolean != b.boolean);
      if (op == "=" || op == "<>") {
        bool eq = a.kind == b.kind && (a.kind == Value::Kind::Num ? a.num == b.num : a.kind == Value::Kind::Bool ? a.boolean == b.boolean : a.str == b.str);
        return Value::ofBool(op == "=" ? eq : !eq);
      }
      if (op == "+" && a.kind == Value::Kind::String) return Value::ofString(a.str + b.str);
      if (op == "+") return Value::ofNum(a.num + b.num);
      if (op == "-") return Value::ofNum(a.num - b.num);
      if (op == "*") return Value::ofNum(a.num * b.num);
      if (op == "/" || op == "DIV" || op == "MOD") {
        if (b.num == 0) throw RapidError("", e.line, "division by zero");
        if (op == "/") return Value::ofNum(a.num / b.num);
        if (op == "DIV") return Value::ofNum(std::trunc(a.num / b.num));
        return Value::ofNum(std::fmod(a.num, b.num));
      }
      if (op == "<") return Value::ofBool(a.num < b.num);
      if (op == ">") return Value::ofBool(a.num > b.num);
      if (op == "<=") return Value::ofBool(a.num <= b.num);
      return Value::ofBool(a.num >= b.num);
    }
  }
  return Value();
}

Eigen::Isometry3d RapidTask::wobjFrame(const Value& wobj, const std::array<double, 2>& pos) const {
  // wobjdata [robhold, ufprog, ufmec, uframe, oframe]
  Eigen::Isometry3d uf;
  if (wobj.items.at(1).boolean) {
    uf = poseFromValue(wobj.items.at(3));
  } else {
    // Movable user frame coordinated with the positioner: the controller computes uframe
    // from STN1's axes (the turntable frame of the cell model).
    uf = positionerTurntablePose(pos[0], pos[1]);
  }
  return uf * poseFromValue(wobj.items.at(4));
}

void RapidTask::step(double dt) {
  if (dt <= 0) return;
  const double t_end = time_ + dt;
  // Process in small slices so that events inside dt land at the right time and position.
  while (time_ < t_end - 1e-12) {
    const double h = std::min(0.004, t_end - time_);
    if (state_ == State::Running) {
      try {
        prefetch();
      } catch (const RapidError& e) {
        fail(e.line(), e.reason());
      }
    }
    if (state_ == State::Running) {
      advanceMotion(h);
    }
    time_ += h;
    if (state_ == State::Running && program_done_ && queue_.empty()) {
      state_ = State::Stopped;
      frames_ready_ = false;
      if (on_program_end) on_program_end();
    }
  }
}

bool RapidTask::prefetch() {
  // Run ahead until two motions are queued (lets a zone point know its successor), or the
  // program blocks on a wait, ends, or stops.
  auto pendingMoves = [&] {
    int n = 0;
    for (const auto& m : queue_) {
      if (m->type == Motion::Type::Wait) return 99;  // do not run past a wait
      if (m->type == Motion::Type::Linear || m->type == Motion::Type::Joint) ++n;
    }
    return n;
  };
  int guard = 0;
  while (!program_done_ && state_ == State::Running && pendingMoves() < 2) {
    if (++guard > 100000) { fail(pointerLine(), "program does not reach a motion instruction (endless loop?)"); return false; }
    if (frames_.empty()) { program_done_ = true; break; }
    Frame& f = frames_.back();
    if (f.pc >= f.body->size()) {
      if (f.loop) {
        const Statement& ls = *f.loop;
        if (ls.kind == Statement::Kind::For) {
          f.loop_value += f.loop_step;
          if ((f.loop_step > 0 && f.loop_value <= f.loop_to + 1e-9) || (f.loop_step < 0 && f.loop_value >= f.loop_to - 1e-9)) { f.pc = 0; continue; }
        } else if (eval(*ls.condition).boolean) {
          f.pc = 0;
          continue;
        }
      }
      frames_.pop_back();
      continue;
    }
    const Statement& s = (*f.body)[f.pc++];
    if (!executeStatement(s)) break;
  }
  return true;
}

bool RapidTask::executeStatement(const Statement& s) {
  const std::size_t mod = frames_.back().module;
  switch (s.kind) {
    case Statement::Kind::Return:
      while (!frames_.empty() && !frames_.back().routine_top) frames_.pop_back();
      if (!frames_.empty()) frames_.pop_back();
      return true;
    case Statement::Kind::Assign: {
      Value* v = lookup(s.name);
      if (!v) throw RapidError("", s.line, "unknown data '" + s.name + "'");
      *v = eval(*s.condition);
      return true;
    }
    case Statement::Kind::If: {
      const std::vector<Statement>* body = nullptr;
      if (eval(*s.condition).boolean) body = &s.body;
      else {
        for (const auto& ei : s.elseifs) if (eval(*ei.first).boolean) { body = &ei.second; break; }
        if (!body) body = &s.else_body;
      }
      frames_.push_back(Frame{mod, body, 0, nullptr, "", 0, 0, 1, false, ""});
      return true;
    }
    case Statement::Kind::For: {
      Frame f{mod, &s.body, 0, &s, s.loop_var, eval(*s.condition).num, eval(*s.to).num, s.step ? eval(*s.step).num : 1.0, false, ""};
      if (f.loop_step == 0) throw RapidError("", s.line, "FOR with STEP 0");
      if ((f.loop_step > 0 && f.loop_value > f.loop_to) || (f.loop_step < 0 && f.loop_value < f.loop_to)) return true;
      frames_.push_back(f);
      return true;
    }
    case Statement::Kind::While:
      if (eval(*s.condition).boolean) frames_.push_back(Frame{mod, &s.body, 0, &s, "", 0, 0, 1, false, ""});
      return true;
    case Statement::Kind::Call: break;
  }
  const std::string n = lower(s.name);
  auto positional = [&](std::size_t i) -> const Expr& {
    std::size_t k = 0;
    for (const auto& a : s.args) if (a.name.empty() && k++ == i) return *a.value;
    throw RapidError("", s.line, "missing argument");
  };
  auto optional = [&](const char* name) -> const Argument* {
    for (const auto& a : s.args) if (lower(a.name) == name) return &a;
    return nullptr;
  };
  if (n == "movel" || n == "movej" || n == "moveabsj" || n == "triggl" || n == "triggj") {
    queueMove(s);
    return true;
  }
  if (n == "setdo" || n == "set" || n == "reset") {
    auto m = std::make_shared<Motion>();
    m->type = Motion::Type::Io;
    m->line = s.line;
    m->signal = positional(0).name;
    m->value = n == "set" ? 1 : n == "reset" ? 0 : static_cast<int>(eval(positional(1)).num);
    if (m->value != 0 && m->value != 1) throw RapidError("", s.line, "digital output value must be 0 or 1");
    if (const Argument* d = optional("sdelay")) {
      // Delayed set: queue a wait-free delay by splitting into a wait and the set.
      const double delay = eval(*d->value).num;
      if (delay < 0 || delay > 32) throw RapidError("", s.line, "\\SDelay must be 0..32 s");
      auto w = std::make_shared<Motion>();
      w->type = Motion::Type::Wait;
      w->duration = delay;
      w->line = s.line;
      queue_.push_back(w);
    }
    queue_.push_back(m);
    return true;
  }
  if (n == "waittime") {
    const double t = eval(positional(0)).num;
    if (t < 0) throw RapidError("", s.line, "WaitTime with a negative time");
    auto m = std::make_shared<Motion>();
    m->type = Motion::Type::Wait;
    m->duration = t;
    m->line = s.line;
    queue_.push_back(m);
    return true;
  }
  if (n == "triggio" || n == "triggequip") {
    Value* td = lookup(positional(0).name);
    if (!td) throw RapidError("", s.line, "unknown triggdata");
    const double distance = eval(positional(1)).num;
    const bool eq = n == "triggequip";
    const double lag = eq ? eval(positional(2)).num : 0.0;
    const double value = eval(positional(eq ? 3 : 2)).num;
    if (distance < 0) throw RapidError("", s.line, "trigger distance must not be negative");
    if (value != 0 && value != 1) throw RapidError("", s.line, "digital output value must be 0 or 1");
    if (optional("time")) throw RapidError("", s.line, "TriggIO \\Time is not supported by the emulator");
    td->items = {Value::ofNum(distance), Value::ofBool(optional("start") != nullptr), Value::ofNum(lag),
                 Value::ofString(optional("dop")->value->name), Value::ofNum(value), Value::ofBool(true)};
    return true;
  }
  if (n == "confj" || n == "confl" || n == "singarea" || n == "tpwrite" || n == "tperase") return true;
  if (n == "accset") {
    const double acc = eval(positional(0)).num;
    const double ramp = eval(positional(1)).num;
    if (acc < 20 || acc > 100 || ramp < 10 || ramp > 100) throw RapidError("", s.line, "AccSet needs Acc 20..100 % and Ramp 10..100 %");
    acc_factor_ = acc / 100.0;  // the ramp (jerk) is not modelled
    return true;
  }
  if (n == "velset") {
    const double over = eval(positional(0)).num;
    const double vmax = eval(positional(1)).num;
    if (over <= 0 || over > 100 || vmax <= 0) throw RapidError("", s.line, "VelSet needs Override 0..100 % and Max > 0 mm/s");
    vel_override_ = over / 100.0;
    vel_max_ = vmax * 1e-3;
    return true;
  }
  if (n == "stop") {
    auto m = std::make_shared<Motion>();
    m->type = Motion::Type::Wait;
    m->duration = -1;  // marker: stop the program when reached
    m->line = s.line;
    queue_.push_back(m);
    return false;
  }
  if (n == "exit") {
    frames_.clear();
    program_done_ = true;
    return false;
  }
  // Procedure call: local routine of this module first, then global routines.
  const Routine* target = nullptr;
  std::size_t target_mod = 0;
  for (const auto& r : modules_[mod].routines) if (lower(r.name) == n) { target = &r; target_mod = mod; }
  if (!target) {
    for (std::size_t k = 0; k < modules_.size() && !target; ++k)
      for (const auto& r : modules_[k].routines) if (!r.local && lower(r.name) == n) { target = &r; target_mod = k; }
  }
  if (!target) throw RapidError("", s.line, "unknown procedure '" + s.name + "'");
  if (frames_.size() > 200) throw RapidError("", s.line, "call stack too deep (recursion?)");
  frames_.push_back(Frame{target_mod, &target->body, 0, nullptr, "", 0, 0, 1, true, target->name});
  return true;
}

void RapidTask::queueMove(const Statement& s) {
  const std::string n = lower(s.name);
  std::vector<const Argument*> pos;
  for (const auto& a : s.args) if (a.name.empty()) pos.push_back(&a);
  auto optional = [&](const std::string& name) -> const Argument* {
    for (const auto& a : s.args) if (lower(a.name) == name) return &a;
    return nullptr;
  };
  const bool trigg = n == "triggl" || n == "triggj";
  const Value target = eval(*pos[0]->value);
  const Value speed = eval(*pos[1]->value);
  const Value zone = eval(*pos[trigg ? 3 : 2]->value);
  const Value tool = eval(*pos[trigg ? 4 : 3]->value);
  Value wobj = predefined().at("wobj0").second;
  if (const Argument* w = optional("wobj")) wobj = eval(*w->value);

  auto m = std::make_shared<Motion>();
  m->line = s.line;
  m->module = modules_[frames_.back().module].name;
  if (!tool.items.at(0).boolean) throw RapidError("", s.line, "stationary tools (robhold FALSE) are not supported by the emulator");
  if (wobj.items.at(0).boolean) throw RapidError("", s.line, "work objects held by the robot are not supported by the emulator");
  if (!wobj.items.at(1).boolean && upper(wobj.items.at(2).str) != "STN1")
    throw RapidError("", s.line, "work object coordinated with unknown mechanical unit '" + wobj.items.at(2).str + "'");
  if (tool.items.at(2).items.at(0).num <= 0) throw RapidError("", s.line, "tool load mass must be > 0 kg");
  m->tool = poseFromValue(tool.items.at(1));
  m->wobj = wobj;

  // Start state = end of the last queued motion.
  Irb4400Joints q0 = joints_;
  std::array<double, 2> p0 = positioner_;
  for (auto it = queue_.rbegin(); it != queue_.rend(); ++it) {
    if ((*it)->type == Motion::Type::Linear || (*it)->type == Motion::Type::Joint) { q0 = (*it)->q_end; p0 = (*it)->pos_end; break; }
  }
  m->q_start = q0;
  m->pos_start = p0;
  m->pos_end = p0;
  const Value& ext = n == "moveabsj" ? target.items.at(1) : target.items.at(3);
  for (int k = 0; k < 2; ++k)
    if (std::abs(num(ext, k)) < kUnusedAxis) m->pos_end[k] = num(ext, k) * kDeg;
  const Eigen::Isometry3d rapid0 = rapidTool0InUrdfTool0();

  double v_tcp = num(speed, 0) * 1e-3, v_ori = num(speed, 1) * kDeg, v_reax = num(speed, 3) * kDeg;
  if (const Argument* v = optional("v")) v_tcp = eval(*v->value).num * 1e-3;
  double t_forced = -1;
  if (const Argument* t = optional("t")) t_forced = eval(*t->value).num;
  if (v_tcp <= 0 || v_ori <= 0 || v_reax <= 0) throw RapidError("", s.line, "speeds must be positive");
  v_tcp = std::min(v_tcp * vel_override_, vel_max_);
  m->fine = zone.items.at(0).boolean;
  m->zone_radius = num(zone, 1) * 1e-3;
  if (const Argument* z = optional("z")) m->zone_radius = eval(*z->value).num * 1e-3;
  if (optional("inpos")) m->fine = true;

  const double dpos = std::max(std::abs(m->pos_end[0] - p0[0]), std::abs(m->pos_end[1] - p0[1]));
  const Eigen::Isometry3d wobj_start = wobjFrame(wobj, p0);
  const Eigen::Isometry3d wobj_end = wobjFrame(wobj, m->pos_end);
  const Eigen::Isometry3d tcp_start_world = irb4400Forward(q0) * rapid0 * m->tool;
  m->start_obj = wobj_start.inverse() * tcp_start_world;

  if (n == "moveabsj") {
    const Value& rj = target.items.at(0);
    for (int k = 0; k < 6; ++k) m->q_end[k] = num(rj, k) * kDeg;
    std::string why;
    if (!irb4400WithinLimits(m->q_end, &why)) throw RapidError("", s.line, "joint target outside the working range: " + why);
    m->end_obj = wobj_end.inverse() * (irb4400Forward(m->q_end) * rapid0 * m->tool);
  } else {
    m->end_obj = poseFromValue(Value{Value::Kind::Aggregate, 0, false, "", {target.items.at(0), target.items.at(1)}});
    const Eigen::Isometry3d tcp_world = wobj_end * m->end_obj;
    const Eigen::Isometry3d flange = tcp_world * m->tool.inverse() * rapid0.inverse();
    const Irb4400IkResult ik = irb4400Inverse(flange, q0);
    if (!ik.ok) throw RapidError("", s.line, "50050 Position outside reach: " + ik.reason);
    m->q_end = ik.joints;
  }

  const Eigen::Vector3d d = m->end_obj.translation() - m->start_obj.translation();
  const double chord = d.norm();
  const double angle = Eigen::Quaterniond(m->start_obj.linear()).angularDistance(Eigen::Quaterniond(m->end_obj.linear()));
  const bool joint_move = n == "movej" || n == "moveabsj" || n == "triggj";
  if (joint_move) {
    m->type = Motion::Type::Joint;
    double tmin = chord / v_tcp;
    for (int k = 0; k < 6; ++k) tmin = std::max(tmin, std::abs(m->q_end[k] - q0[k]) / config_.joint_speed_limits[k]);
    for (int k = 0; k < 2; ++k) tmin = std::max(tmin, std::abs(m->pos_end[k] - p0[k]) / std::min(v_reax, config_.positioner_speed_limits[k]));
    if (t_forced > 0) tmin = std::max(tmin, t_forced);
    m->length = tmin;
    m->v_max = 1.0;
    m->accel = acc_factor_ / config_.joint_ramp_time;
    m->fine = true;  // the emulator stops after every joint move (no blending in joint space)
  } else {
    m->type = Motion::Type::Linear;
    double tmin = std::max({chord / v_tcp, angle / v_ori, dpos / v_reax});
    if (t_forced > 0) tmin = std::max(tmin, t_forced);
    if (chord > 1e-6) {
      m->length = chord;
      m->v_max = tmin > 0 ? chord / tmin : v_tcp;
      m->accel = config_.tcp_acceleration * acc_factor_;
      m->dir_start = m->dir_end = d / chord;
    } else {
      m->length = tmin;  // pure reorientation / positioner move: time-normalised parameter
      m->v_max = 1.0;
      m->accel = config_.tcp_acceleration * acc_factor_ / v_tcp;
    }
  }
  if (m->length <= 0) m->length = 0;

  if (trigg) {
    std::vector<Value> tds = {eval(*pos[2]->value)};
    for (int k = 2; k <= 8; ++k)
      if (const Argument* t = optional("t" + std::to_string(k))) tds.push_back(eval(*t->value));
    const double scale = (m->type == Motion::Type::Linear && chord > 1e-6) ? 1.0 : (chord > 1e-9 ? m->length / chord : 0.0);
    for (const Value& td : tds) {
      if (!td.items.at(5).boolean) throw RapidError("", s.line, "triggdata used before TriggIO / TriggEquip defined it");
      Trigger tr;
      const double dist = td.items[0].num * 1e-3 * scale;
      tr.s_fire = td.items[1].boolean ? std::min(dist, m->length) : std::max(0.0, m->length - dist);
      tr.lag = td.items[2].num;
      tr.signal = td.items[3].str;
      tr.value = static_cast<int>(td.items[4].num);
      m->triggers.push_back(tr);
    }
  }
  queue_.push_back(m);
}

void RapidTask::advanceMotion(double dt) {
  double left = dt;
  int guard = 0;
  while (left > 1e-12 && !queue_.empty() && state_ == State::Running && ++guard < 1000) {
    Motion& m = *queue_.front();
    if (m.type == Motion::Type::Io) {
      setOutputEvent(m.signal, m.value);
      queue_.pop_front();
      continue;
    }
    if (m.type == Motion::Type::Wait) {
      if (m.duration < 0) {  // Stop instruction reached
        queue_.pop_front();
        state_ = State::Stopped;
        stop_requested_ = false;
        return;
      }
      if (stop_requested_) { state_ = State::Stopped; stop_requested_ = false; return; }
      const double h = std::min(left, m.duration);
      m.duration -= h;
      left -= h;
      if (m.duration <= 1e-12) queue_.pop_front();
      continue;
    }
    if (!m.started) {
      m.started = true;
      active_tool_ = m.tool;
      active_wobj_value_ = m.wobj;
    }
    // End speed: blend into the next motion at a zone point when it is a compatible linear move.
    m.v_end = 0;
    if (!m.fine && m.type == Motion::Type::Linear && m.dir_end.norm() > 0) {
      for (std::size_t k = 1; k < queue_.size(); ++k) {
        const Motion& nx = *queue_[k];
        if (nx.type == Motion::Type::Io) continue;
        if (nx.type == Motion::Type::Linear && nx.dir_start.norm() > 0) {
          const double cosang = m.dir_end.dot(nx.dir_start);
          double v = std::min(m.v_max, nx.v_max);
          if (cosang < 0.9998) v = std::min(v, std::sqrt(m.accel * std::max(m.zone_radius, 1e-4)));
          m.v_end = cosang > 0 ? v : 0.0;
        }
        break;
      }
    }
    if (m.settle >= 0) {  // settling at a fine point
      const double h = std::min(left, m.settle);
      m.settle -= h;
      left -= h;
      if (m.settle <= 1e-12) queue_.pop_front();
      continue;
    }
    // Online acceleration-limited profile: accelerate towards v_max, never faster than the
    // speed from which the end speed (or a stop) is still reachable.
    const double target = stop_requested_ ? 0.0 : m.v_max;
    const double h = std::min(left, 0.004);
    const double rem = m.length - m.s;
    // Largest speed after this slice from which v_end is still reachable within the distance
    // left *after* the slice (trapezoidal integration): v'^2 <= v_end^2 + 2a(rem - (v+v')h/2).
    const double ah = m.accel * h;
    const double c = std::max(0.0, m.v_end * m.v_end + 2.0 * m.accel * rem - ah * m.v);
    const double v_brake = 0.5 * (-ah + std::sqrt(ah * ah + 4.0 * c));
    double v_cmd = std::min(target, v_brake);
    double v_new = m.v < v_cmd ? std::min(v_cmd, m.v + m.accel * h) : std::max(v_cmd, m.v - m.accel * h);
    double ds = 0.5 * (m.v + v_new) * h;
    double used = h;
    bool arrived = false;
    if (rem <= 1e-12 || ds >= rem - 1e-12) {
      ds = std::max(0.0, rem);
      const double vavg = 0.5 * (m.v + v_new);
      used = vavg > 1e-12 ? std::min(h, ds / vavg) : h;
      if (rem <= 1e-12) used = 0;
      arrived = true;
      v_new = m.v_end;
    } else if (v_new < 1e-9 && m.v < 1e-9 && rem > 1e-12 && !stop_requested_) {
      // Creep the last nanometres so rounding never leaves the profile stuck.
      v_new = std::min(target, m.accel * h);
      ds = std::min(rem, 0.5 * v_new * h);
    }
    const double s_prev = m.s;
    m.s += ds;
    m.v = v_new;
    left -= used;
    // Pose at the new path position.
    const double u = m.length > 0 ? std::min(1.0, m.s / m.length) : 1.0;
    std::array<double, 2> p{m.pos_start[0] + u * (m.pos_end[0] - m.pos_start[0]), m.pos_start[1] + u * (m.pos_end[1] - m.pos_start[1])};
    Irb4400Joints q;
    if (m.type == Motion::Type::Joint) {
      for (int k = 0; k < 6; ++k) q[k] = m.q_start[k] + u * (m.q_end[k] - m.q_start[k]);
    } else {
      Eigen::Isometry3d obj = Eigen::Isometry3d::Identity();
      obj.translation() = m.start_obj.translation() + u * (m.end_obj.translation() - m.start_obj.translation());
      obj.linear() = Eigen::Quaterniond(m.start_obj.linear()).slerp(u, Eigen::Quaterniond(m.end_obj.linear())).toRotationMatrix();
      const Eigen::Isometry3d flange = wobjFrame(m.wobj, p) * obj * m.tool.inverse() * rapidTool0InUrdfTool0().inverse();
      const Irb4400IkResult ik = irb4400Inverse(flange, joints_);
      if (!ik.ok) { fail(m.line, "50050 Position outside reach on the path: " + ik.reason); return; }
      q = ik.joints;
      if (used > 1e-6) {
        for (int k = 0; k < 6; ++k) {
          if (std::abs(q[k] - joints_[k]) / used > 1.5 * config_.joint_speed_limits[k]) {
            fail(m.line, "50065 Kinematics limitation: axis " + std::to_string(k + 1) + " would exceed its speed limit (singularity on the path)");
            return;
          }
        }
      }
    }
    // Triggers passed in this slice. TriggIO fires at its path position (the robot is placed
    // there for the event record); TriggEquip fires when the TCP is `lag` seconds away at the
    // current speed; anything left fires on arrival.
    for (auto& tr : m.triggers) {
      if (tr.fired) continue;
      const bool due = arrived || m.s >= tr.s_fire - 1e-12 || (tr.lag > 0 && m.s + m.v * tr.lag >= tr.s_fire);
      if (!due) continue;
      if (tr.lag <= 0 && tr.s_fire > s_prev && tr.s_fire < m.s && m.length > 0) {
        const double uf = tr.s_fire / m.length;
        const std::array<double, 2> pe{m.pos_start[0] + uf * (m.pos_end[0] - m.pos_start[0]), m.pos_start[1] + uf * (m.pos_end[1] - m.pos_start[1])};
        if (m.type == Motion::Type::Joint) {
          for (int k = 0; k < 6; ++k) joints_[k] = m.q_start[k] + uf * (m.q_end[k] - m.q_start[k]);
        } else {
          Eigen::Isometry3d obj = Eigen::Isometry3d::Identity();
          obj.translation() = m.start_obj.translation() + uf * (m.end_obj.translation() - m.start_obj.translation());
          obj.linear() = Eigen::Quaterniond(m.start_obj.linear()).slerp(uf, Eigen::Quaterniond(m.end_obj.linear())).toRotationMatrix();
          const Irb4400IkResult ik = irb4400Inverse(wobjFrame(m.wobj, pe) * obj * m.tool.inverse() * rapidTool0InUrdfTool0().inverse(), joints_);
          if (ik.ok) joints_ = ik.joints;
        }
        positioner_ = pe;
      }
      tr.fired = true;
      setOutputEvent(tr.signal, tr.value);
    }
    joints_ = q;
    positioner_ = p;
    if (arrived) {
      if (m.fine || m.v_end <= 0) {
        m.v = 0;
        m.settle = m.fine ? config_.settle_time : 0.0;
        if (m.settle <= 0) queue_.pop_front();
      } else {
        const double carry = m.v_end;
        queue_.pop_front();
        // Carry the speed into the next linear motion.
        for (auto& nx : queue_) {
          if (nx->type == Motion::Type::Io) continue;
          if (nx->type == Motion::Type::Linear) nx->v = std::min(carry, nx->v_max);
          break;
        }
      }
      continue;
    }
    if (stop_requested_ && m.v <= 1e-12) {
      m.v = 0;
      state_ = State::Stopped;
      stop_requested_ = false;
      return;
    }
  }
  if (stop_requested_ && (queue_.empty() || queue_.front()->type == Motion::Type::Io)) {
    state_ = State::Stopped;
    stop_requested_ = false;
  }
}

}  // namespace rapid
}  // namespace laam
