// Display formatting shared by the panel's widgets and its log lines: SI in, millimetres out.
#pragma once

#include <QString>

namespace laam_correction {

/// A length in metres as "x.xx mm" with the given decimals.
inline QString mmText(double metres, int decimals = 2) {
  return QString::number(metres * 1000.0, 'f', decimals) + " mm";
}

/// A volume in cubic metres as "x.x mm³".
inline QString mm3Text(double cubic_metres) { return QString::number(cubic_metres * 1e9, 'f', 1) + " mm³"; }

}  // namespace laam_correction
