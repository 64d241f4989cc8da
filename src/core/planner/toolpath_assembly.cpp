#include "laam_correction/planner/toolpath_assembly.hpp"

namespace laam {

ToolPath assembleToolPath(const ZigzagGrid& grid, const std::vector<PolygonWithHoles>& region,
                          const AssemblyParams& params) {
  ToolPath path;
  bool forward = params.first_forward;
  bool have_last = false;
  Point2 last = Point2::Zero();
  auto push = [&](const Point2& s, const Point2& e, bool on) {
    ToolSegment seg;
    seg.start = Point3(s.x(), s.y(), params.z);
    seg.end = Point3(e.x(), e.y(), params.z);
    seg.laser_on = on;
    seg.layer = params.layer;
    seg.speed = on ? params.print_speed : params.travel_speed;
    path.segments.push_back(seg);
  };

  for (const GridLine& line : grid.lines) {
    std::vector<LinePiece> pieces;
    for (LinePiece p : segmentLine(line.a, line.b, region)) {
      if (p.laser_on && (p.b - p.a).norm() < params.min_on_length) p.laser_on = false;
      if (!pieces.empty() && pieces.back().laser_on == p.laser_on)
        pieces.back().b = p.b;
      else
        pieces.push_back(p);
    }
    // Only the span from the first to the last laser-on piece is travelled on this line.
    auto first = std::find_if(pieces.begin(), pieces.end(), [](const LinePiece& p) { return p.laser_on; });
    if (first == pieces.end()) continue;
    auto last_on = std::find_if(pieces.rbegin(), pieces.rend(), [](const LinePiece& p) { return p.laser_on; });
    std::vector<LinePiece> span(first, last_on.base());
    if (!forward) {
      std::reverse(span.begin(), span.end());
      for (auto& p : span) std::swap(p.a, p.b);
    }
    if (have_last && last != span.front().a) push(last, span.front().a, false);  // travel between lines
    for (const auto& p : span) push(p.a, p.b, p.laser_on);
    last = span.back().b;
    have_last = true;
    forward = !forward;
  }
  return path;
}

}  // namespace laam
