#include "laam_correction/report/text_format.hpp"

#include <cstdarg>
#include <cstdio>
#include <vector>

namespace laam {

std::string formatText(const char* f, ...) {
  va_list a, b;
  va_start(a, f);
  va_copy(b, a);
  const int n = std::vsnprintf(nullptr, 0, f, a);
  va_end(a);
  std::string out;
  if (n > 0) {
    std::vector<char> buf(std::size_t(n) + 1);
    std::vsnprintf(buf.data(), buf.size(), f, b);
    out.assign(buf.data(), std::size_t(n));
  }
  va_end(b);
  return out;
}

std::string formatMm(double metres, const char* f) { return formatText(f, metres * 1e3); }

}  // namespace laam
