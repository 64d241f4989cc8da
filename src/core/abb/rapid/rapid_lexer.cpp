// RAPID lexer, errors and values (see rapid_interpreter.hpp).
#include <cctype>
#include <locale>
#include <sstream>

#include "interpreter_internal.hpp"

namespace laam {
namespace rapid {

RapidError::RapidError(std::string module, int line, const std::string& reason)
    : std::runtime_error((module.empty() ? std::string("RAPID") : module) +
                         (line > 0 ? " line " + std::to_string(line) : std::string()) + ": " + reason),
      module_(std::move(module)),
      line_(line),
      reason_(reason) {}

Value Value::ofNum(double v) {
  Value x;
  x.kind = Kind::Num;
  x.num = v;
  return x;
}
Value Value::ofBool(bool v) {
  Value x;
  x.kind = Kind::Bool;
  x.boolean = v;
  return x;
}
Value Value::ofString(std::string s) {
  Value x;
  x.kind = Kind::String;
  x.str = std::move(s);
  return x;
}

namespace detail {

std::vector<Token> lex(const std::string& src, const std::string& module_label) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  auto err = [&](const std::string& why) { throw RapidError(module_label, line, why); };
  while (i < src.size()) {
    const unsigned char c = static_cast<unsigned char>(src[i]);
    if (c >= 128)
      err("non-ASCII character (byte 0x" +
          [&] {
            std::ostringstream s;
            s << std::hex << int(c);
            return s.str();
          }() +
          ")");
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c < 32) err("control character in program text");
    if (c == '!') {
      while (i < src.size() && src[i] != '\n') {
        if (static_cast<unsigned char>(src[i]) >= 128) err("non-ASCII character in comment");
        ++i;
      }
      continue;
    }
    Token tok;
    tok.line = line;
    if (std::isalpha(c)) {
      std::size_t j = i;
      while (j < src.size() && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '_')) ++j;
      tok.t = Token::T::Ident;
      tok.text = src.substr(i, j - i);
      i = j;
    } else if (std::isdigit(c) ||
               (c == '.' && i + 1 < src.size() && std::isdigit(static_cast<unsigned char>(src[i + 1])))) {
      std::size_t j = i;
      while (j < src.size() && std::isdigit(static_cast<unsigned char>(src[j]))) ++j;
      if (j < src.size() && src[j] == '.') {
        ++j;
        while (j < src.size() && std::isdigit(static_cast<unsigned char>(src[j]))) ++j;
      }
      if (j < src.size() && (src[j] == 'E' || src[j] == 'e')) {
        std::size_t k = j + 1;
        if (k < src.size() && (src[k] == '+' || src[k] == '-')) ++k;
        if (k >= src.size() || !std::isdigit(static_cast<unsigned char>(src[k]))) err("malformed number exponent");
        while (k < src.size() && std::isdigit(static_cast<unsigned char>(src[k]))) ++k;
        j = k;
      }
      if (j < src.size() && (std::isalpha(static_cast<unsigned char>(src[j])) || src[j] == '_'))
        err("malformed number '" + src.substr(i, j - i + 1) + "'");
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
          if (j + 1 < src.size() && src[j + 1] == '"') {
            s += '"';
            j += 2;
            continue;
          }
          break;
        }
        s += src[j++];
      }
      if (s.size() > kMaxStringLength) err("string longer than 80 characters");
      tok.t = Token::T::Str;
      tok.text = s;
      i = j + 1;
    } else {
      static const char* two[] = {":=", "<>", "<=", ">="};
      tok.t = Token::T::Punct;
      bool done = false;
      for (const char* t : two) {
        if (src.compare(i, 2, t) == 0) {
          tok.text = t;
          i += 2;
          done = true;
          break;
        }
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
}  // namespace detail
}  // namespace rapid
}  // namespace laam
