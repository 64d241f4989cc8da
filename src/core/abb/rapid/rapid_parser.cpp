// RAPID parser: one module's text to its syntax tree (see rapid_interpreter.hpp).
#include <algorithm>
#include <set>

#include "interpreter_internal.hpp"

namespace laam {
namespace rapid {

using namespace detail;

namespace {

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
        if (t.t != Token::T::Ident || !attrs.count(upper(t.text)))
          fail(t.line, "unknown module attribute '" + t.text + "'");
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
      if (isKeyword(t, "ENDMODULE")) {
        next();
        break;
      }
      bool local = false;
      std::size_t save = pos_;
      if (isKeyword(t, "LOCAL") || isKeyword(t, "TASK")) {
        local = isKeyword(t, "LOCAL");
        next();
      }
      const Token& k = peek();
      if (isKeyword(k, "PROC") || isKeyword(k, "TRAP")) {
        Routine r = routine(local);
        claim(r.name, r.line);
        m.routines.push_back(std::move(r));
        seen_routine = true;
      } else if (isKeyword(k, "FUNC") || isKeyword(k, "RECORD") || isKeyword(k, "ALIAS")) {
        fail(k.line, upper(k.text) + " declarations are not supported by the emulator");
      } else if (isKeyword(k, "CONST") || isKeyword(k, "VAR") || isKeyword(k, "PERS")) {
        if (seen_routine) fail(k.line, "data declaration after a routine (declarations come first)");
        pos_ = save;
        DataDecl d = declaration();
        claim(d.name, d.line);
        m.data.push_back(std::move(d));
      } else {
        fail(k.line, "expected a declaration, PROC, TRAP or ENDMODULE, found '" + k.text + "'");
      }
    }
    if (peek().t != Token::T::End) fail(peek().line, "text after ENDMODULE");
    return m;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& why) { throw RapidError(label_, line, why); }
  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  Token next() {
    Token t = peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }
  static bool isKeyword(const Token& t, const char* kw) { return t.t == Token::T::Ident && upper(t.text) == kw; }
  static bool isPunct(const Token& t, const char* p) { return t.t == Token::T::Punct && t.text == p; }
  bool acceptPunct(const char* p) {
    if (isPunct(peek(), p)) {
      next();
      return true;
    }
    return false;
  }
  bool acceptKeyword(const char* kw) {
    if (isKeyword(peek(), kw)) {
      next();
      return true;
    }
    return false;
  }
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
    if (t.text.size() > kMaxIdentifierLength) fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
    if (isReservedWord(t.text)) fail(t.line, "'" + t.text + "' is a reserved word");
    return t.text;
  }

  DataDecl declaration() {
    DataDecl d;
    if (acceptKeyword("LOCAL"))
      d.local = true;
    else
      acceptKeyword("TASK");
    d.line = peek().line;
    const Token s = next();
    d.storage = isKeyword(s, "CONST")  ? DataDecl::Storage::Const
                : isKeyword(s, "PERS") ? DataDecl::Storage::Pers
                                       : DataDecl::Storage::Var;
    const Token type = next();
    if (type.t != Token::T::Ident) fail(type.line, "expected a data type");
    d.type = lower(type.text);
    if (!isKnownType(d.type)) fail(type.line, "unknown data type '" + type.text + "'");
    d.name = identifier("data name");
    if (isPunct(peek(), "{")) fail(peek().line, "arrays are not supported by the emulator");
    if (acceptPunct(":=")) d.init = expression();
    expectPunct(";");
    if (d.type == "intnum") {  // an interrupt identity: only CONNECT / IDelete give it a value
      if (d.storage != DataDecl::Storage::Var) fail(d.line, "intnum '" + d.name + "' must be declared VAR");
      if (d.init) fail(d.line, "intnum '" + d.name + "' cannot have an initial value");
    } else if (d.type == "triggdata") {
      if (d.storage != DataDecl::Storage::Var) fail(d.line, "triggdata '" + d.name + "' must be declared VAR");
      if (d.init) fail(d.line, "triggdata '" + d.name + "' cannot have an initial value");
    } else if (!d.init && d.storage != DataDecl::Storage::Var) {
      fail(d.line, std::string(d.storage == DataDecl::Storage::Const ? "CONST" : "PERS") + " '" + d.name +
                       "' needs an initial value");
    }
    return d;
  }

  Routine routine(bool local) {
    Routine r;
    r.local = local;
    r.line = peek().line;
    // TRAP <name> ... ENDTRAP: an interrupt routine, no parameter list (CONNECT ... WITH).
    r.trap = acceptKeyword("TRAP");
    if (!r.trap) expectKeyword("PROC");
    r.name = identifier("routine name");
    if (!r.trap) {
      expectPunct("(");
      if (!isPunct(peek(), ")")) fail(peek().line, "routine parameters are not supported by the emulator");
      expectPunct(")");
    }
    const char* end = r.trap ? "ENDTRAP" : "ENDPROC";
    r.body = statements({end});
    if (isKeyword(peek(), "ERROR") || isKeyword(peek(), "UNDO") || isKeyword(peek(), "BACKWARD"))
      fail(peek().line, "ERROR / UNDO / BACKWARD handlers are not supported by the emulator");
    r.end_line = peek().line;
    expectKeyword(end);
    return r;
  }

  std::vector<Statement> statements(const std::set<std::string>& terminators) {
    std::vector<Statement> out;
    for (;;) {
      const Token& t = peek();
      if (t.t == Token::T::End) fail(t.line, "unexpected end of file inside a routine");
      if (t.t == Token::T::Ident && terminators.count(upper(t.text))) return out;
      if (t.t == Token::T::Ident &&
          (upper(t.text) == "ERROR" || upper(t.text) == "UNDO" || upper(t.text) == "BACKWARD"))
        return out;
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
    if (kw == "CONNECT") {  // CONNECT <intnum VAR> WITH <trap routine>;
      s.kind = Statement::Kind::Call;
      s.name = "CONNECT";
      for (int k = 0; k < 2; ++k) {
        if (k == 1) expectKeyword("WITH");
        Argument a;
        a.line = peek().line;
        auto e = std::make_shared<Expr>();
        e->kind = Expr::Kind::Name;
        e->line = a.line;
        e->name = identifier(k == 0 ? "interrupt number (intnum)" : "trap routine name");
        a.value = e;
        s.args.push_back(std::move(a));
      }
      expectPunct(";");
      return s;
    }
    if (isReservedWord(kw) && kw != "EXIT") fail(t.line, "unexpected '" + t.text + "'");
    if (t.text.size() > kMaxIdentifierLength) fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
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
      if (!s.args.empty())
        fail(s.line, "'" + s.name + "' is not a known instruction (procedure calls with arguments are not supported)");
      return;  // a procedure call, resolved when linking
    }
    const Signature& sig = it->second;
    std::size_t npos = 0;
    std::set<std::string> seen;
    for (const auto& a : s.args) {
      if (a.name.empty()) {
        ++npos;
        continue;
      }
      const std::string n = lower(a.name);
      const auto o = sig.optional.find(n);
      if (o == sig.optional.end()) fail(a.line, s.name + " has no optional argument \\" + a.name);
      if (!seen.insert(n).second) fail(a.line, "optional argument \\" + a.name + " given twice");
      if (o->second.type.empty() && a.value) fail(a.line, "\\" + a.name + " is a switch and takes no value");
      if (!o->second.type.empty() && !a.value) fail(a.line, "\\" + a.name + " needs a value (\\" + a.name + ":=...)");
    }
    if (npos != sig.positional.size())
      fail(s.line, s.name + " takes " + std::to_string(sig.positional.size()) + " required arguments, got " +
                       std::to_string(npos));
    const std::string n = lower(s.name);
    if ((n == "confj" || n == "confl") && seen.size() != 1)
      fail(s.line, s.name + " needs exactly one of \\On or \\Off");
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
    while (isKeyword(peek(), "OR") || isKeyword(peek(), "XOR")) {
      const Token t = next();
      a = binary(upper(t.text), a, andExpr(), t.line);
    }
    return a;
  }
  ExprPtr andExpr() {
    ExprPtr a = notExpr();
    while (isKeyword(peek(), "AND")) {
      const Token t = next();
      a = binary("AND", a, notExpr(), t.line);
    }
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
      if (isPunct(peek(), op)) {
        const Token t = next();
        return binary(op, a, additive(), t.line);
      }
    }
    return a;
  }
  ExprPtr additive() {
    ExprPtr a = term();
    while (isPunct(peek(), "+") || isPunct(peek(), "-")) {
      const Token t = next();
      a = binary(t.text, a, term(), t.line);
    }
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
    if (t.t == Token::T::Num) {
      e->literal = Value::ofNum(t.num);
      return e;
    }
    if (t.t == Token::T::Str) {
      e->literal = Value::ofString(t.text);
      return e;
    }
    if (isPunct(t, "(")) {
      ExprPtr inner = expression();
      expectPunct(")");
      return inner;
    }
    if (isPunct(t, "[")) {
      e->kind = Expr::Kind::Aggregate;
      if (!isPunct(peek(), "]")) {
        do {
          e->items.push_back(expression());
        } while (acceptPunct(","));
      }
      expectPunct("]");
      return e;
    }
    if (t.t == Token::T::Ident) {
      if (upper(t.text) == "TRUE" || upper(t.text) == "FALSE") {
        e->literal = Value::ofBool(upper(t.text) == "TRUE");
        return e;
      }
      if (isReservedWord(t.text)) fail(t.line, "unexpected '" + t.text + "' in an expression");
      if (t.text.size() > kMaxIdentifierLength)
        fail(t.line, "identifier '" + t.text + "' is longer than 32 characters");
      e->name = t.text;
      if (acceptPunct("(")) {
        e->kind = Expr::Kind::Call;
        const std::string f = lower(t.text);
        if (f != "offs" && f != "abs" && f != "sqrt")
          fail(t.line, "function '" + t.text + "' is not supported by the emulator");
        if (!isPunct(peek(), ")")) {
          do {
            e->items.push_back(expression());
          } while (acceptPunct(","));
        }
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

}  // namespace

Module parseModule(const std::string& text, const std::string& file_name) { return Parser(text, file_name).parse(); }

}  // namespace rapid
}  // namespace laam
