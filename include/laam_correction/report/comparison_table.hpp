// The comparison table of builds (build_folder.hpp) beside the paper's values (Sec. 4.1), as
// laam_report prints and writes it. Millimetres only in the formatted values (the rows say so).
#pragma once

#include <string>
#include <vector>

#include "laam_correction/report/build_folder.hpp"

namespace laam {

/// The comparison table: one column per build and the paper's; values already formatted.
struct ComparisonTable {
  std::vector<std::string> columns;  // build labels, then "paper"
  /// One quantity over all columns.
  struct Row {
    std::string name;
    std::vector<std::string> values;  // one per column (the paper's last)
  };
  std::vector<Row> rows;
};

/// The paper's (Sec. 4.1) integrated absolute volume error uncorrected, 1767.6 mm^3.
constexpr double kPaperVolumeErrorOpen = 1767.6e-9;  // m^3
/// The paper's integrated absolute volume error corrected, 334.1 mm^3.
constexpr double kPaperVolumeErrorCorrected = 334.1e-9;  // m^3
/// The paper's planning time per correction layer.
constexpr double kPaperPlanTimePerLayer = 3.06;  // s

/// Rows: status, the paper's measure (the final scan inside the recorded section,
/// report/scan_volume_error.hpp; complete builds only), the twin's whole-map volume error (mm^3), final height error
/// (mm), delta h per cycle (mm), correction layers, planning time per correction layer (s). An incomplete build reports
/// what its cycles hold (the last cycle's height and volume error) and says "incomplete".
ComparisonTable compareBuilds(const std::vector<BuildFolder>& builds);
/// The table fixed-width, for the terminal.
std::string formatTableText(const ComparisonTable& table);
/// The table as a GitHub Markdown table ('|' in cells escaped).
std::string formatTableMarkdown(const ComparisonTable& table);

}  // namespace laam
