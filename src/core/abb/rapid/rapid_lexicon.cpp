// The RAPID lexicon (see rapid_lexicon.hpp).
#include "laam_correction/abb/rapid/rapid_lexicon.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

namespace laam {
namespace rapid {

std::string upper(std::string s) {
  for (char& c : s) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return s;
}

std::string lower(std::string s) {
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

bool isReservedWord(const std::string& word) {
  static const std::set<std::string> kReserved = {
      "ALIAS",   "AND",      "BACKWARD", "CASE",     "CONNECT", "CONST",     "DEFAULT", "DIV",       "DO",
      "ELSE",    "ELSEIF",   "ENDFOR",   "ENDFUNC",  "ENDIF",   "ENDMODULE", "ENDPROC", "ENDRECORD", "ENDTEST",
      "ENDTRAP", "ENDWHILE", "ERROR",    "EXIT",     "FALSE",   "FOR",       "FROM",    "FUNC",      "GOTO",
      "IF",      "INOUT",    "LOCAL",    "MOD",      "MODULE",  "NOSTEPIN",  "NOT",     "NOVIEW",    "OR",
      "PERS",    "PROC",     "RAISE",    "READONLY", "RECORD",  "RETRY",     "RETURN",  "STEP",      "SYSMODULE",
      "TEST",    "THEN",     "TO",       "TRAP",     "TRUE",    "TRYNEXT",   "UNDO",    "VAR",       "VIEWONLY",
      "WHILE",   "WITH",     "XOR"};
  return kReserved.count(upper(word)) > 0;
}

}  // namespace rapid

namespace {

// The writer's message prefix: formatting errors surface through the writer's API and its
// callers match "RAPID writer: ".
[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("RAPID writer: " + message); }

// n / 10^decimals as text, without going through floating point again.
std::string formatScaledInteger(long long n, int decimals) {
  const bool negative = n < 0;
  unsigned long long a = negative ? 0ULL - static_cast<unsigned long long>(n) : static_cast<unsigned long long>(n);
  std::string digits;
  do {
    digits.insert(digits.begin(), static_cast<char>('0' + a % 10));
    a /= 10;
  } while (a > 0);
  if (decimals > 0) {
    while (digits.size() < static_cast<std::size_t>(decimals) + 1) digits.insert(0, "0");
    digits.insert(digits.size() - static_cast<std::size_t>(decimals), ".");
  }
  return (negative ? "-" : "") + digits;
}

}  // namespace

bool isValidRapidIdentifier(const std::string& name) {
  if (name.empty() || name.size() > rapid::kMaxIdentifierLength) return false;
  auto letter = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!letter(name[0])) return false;
  for (char c : name) {
    if (!letter(c) && !digit(c) && c != '_') return false;
  }
  return !rapid::isReservedWord(name);
}

std::string formatRapidFixed(double value, int decimals) {
  if (decimals < 0 || decimals > 9) fail("formatRapidFixed: decimals must be in [0, 9]");
  if (!std::isfinite(value)) fail("cannot format a non-finite number");
  double scale = 1.0;
  for (int i = 0; i < decimals; ++i) scale *= 10.0;
  const double scaled = value * scale;
  if (std::fabs(scaled) > 9.0e15) fail("number too large to format");
  return formatScaledInteger(std::llround(scaled), decimals);
}

std::string formatRapidMillimetres(double metres) {
  if (!std::isfinite(metres)) fail("cannot format a non-finite coordinate");
  const double um = metres * 1e6;  // one multiplication: 0.0125 m -> 12500 um
  if (std::fabs(um) > 9.0e15) fail("coordinate too large to format");
  return formatScaledInteger(std::llround(um), 3);
}

}  // namespace laam
