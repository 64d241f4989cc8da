// printf-style formatting into std::string for the reports' tables and figure labels, so that
// the text a report returns is the text the tools used to print.
#pragma once

#include <string>

namespace laam {

/// printf into a std::string of any length (format checked by the compiler).
std::string formatText(const char* printf_format, ...) __attribute__((format(printf, 1, 2)));

/// Metres printed as millimetres with a printf format, e.g. formatMm(0.0123) = "12.30".
std::string formatMm(double metres, const char* printf_format = "%.2f");

}  // namespace laam
