// ABB RAPID program generation; see include/laam_correction/abb/rapid/rapid_writer.hpp and docs/rapid.md.
// The generators here turn a tool path / scan passes into the program model; the layout, the
// module text and the data text are in rapid_writer_layout.cpp, rapid_writer_emit.cpp and
// rapid_writer_data.cpp (writer_internal.hpp).
#include "laam_correction/abb/rapid/rapid_writer.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "writer_internal.hpp"

namespace laam {

using namespace rapid::writer;  // the writer's private helpers (writer_internal.hpp)
using rapid::kLaserOffTrigger;
using rapid::kLaserOnTrigger;
using rapid::kMinMoveLength;

RapidScanOptions::RapidScanOptions() {
  module_name = "LAAM_SCAN";
  routine_prefix = "laamScan";
  tool.name = "tLaamScanner";
  tool.standoff = 0.0;  // calibrate the sensor TCP into head_offset
}

// --- print program ------------------------------------------------------------------------------
std::vector<RapidModule> generateRapidPrintProgram(const ToolPath& path, const RapidPrintOptions& options) {
  if (path.segments.empty()) fail("tool path is empty");
  validateCommon(options);
  requireOutputs([&] {
    std::vector<std::string> all{options.laser_output};
    all.insert(all.end(), options.process_outputs.begin(), options.process_outputs.end());
    return all;
  }());
  if (!std::isfinite(options.laser_on_lag) || std::fabs(options.laser_on_lag) > kMaxLag) {
    fail("laser_on_lag must be finite and within +-1 s");
  }
  if (!std::isfinite(options.laser_off_lag) || std::fabs(options.laser_off_lag) > kMaxLag) {
    fail("laser_off_lag must be finite and within +-1 s");
  }
  requireNonNegative(options.process_settle_time, kMaxSettleTime, "process_settle_time", "s");
  requireNonNegative(options.fine_point_dwell, kMaxSettleTime, "fine_point_dwell", "s");
  const bool fine_points = options.laser_switching == RapidPrintOptions::LaserSwitching::FinePoints;
  if (fine_points && (options.laser_on_lag != 0.0 || options.laser_off_lag != 0.0)) {
    fail("laser_on_lag / laser_off_lag need laser_switching Trigger (SetDO at a fine point has no lag)");
  }

  Program prog;
  prog.options = &options;
  prog.kind = "print";
  prog.switched_output = options.laser_output;
  prog.trig_on = kLaserOnTrigger;
  prog.trig_off = kLaserOffTrigger;
  prog.on_lag = options.laser_on_lag;
  prog.off_lag = options.laser_off_lag;
  prog.off_outputs.push_back(options.laser_output);
  prog.off_outputs.insert(prog.off_outputs.end(), options.process_outputs.begin(), options.process_outputs.end());
  validateInterlock(options, prog.off_outputs);
  prog.process_outputs = options.process_outputs;
  prog.settle_time = options.process_settle_time;
  prog.fine_point_switching = fine_points;
  prog.fine_point_dwell = options.fine_point_dwell;

  std::map<long long, std::string> print_speeds, travel_speeds;
  // vLaamTravel first so that it is declared first.
  prog.speeds.emplace_back(kTravelSpeedName, options.travel_speed);
  std::size_t on_count = 0, off_count = 0, dropped = 0, tracks = 0;
  double on_length = 0.0, off_length = 0.0;
  bool have_position = false;
  bool pending_break = false;  // a dropped zero-length laser-off segment separates two tracks
  Point3 position = Point3::Zero();
  for (std::size_t k = 0; k < path.segments.size(); ++k) {
    const ToolSegment& s = path.segments[k];
    const std::string where = "segment " + std::to_string(k);
    requirePoint(s.start, where + " start");
    requirePoint(s.end, where + " end");
    requireSpeed(s.speed, where + " speed");
    const double length = (s.end - s.start).norm();
    if (length < kMinMoveLength) {
      ++dropped;
      if (!s.laser_on) pending_break = true;
      continue;
    }
    (s.laser_on ? on_count : off_count) += 1;
    (s.laser_on ? on_length : off_length) += length;
    if (!have_position || (s.start - position).norm() >= kMinMoveLength) {
      Move travel;  // connect to the segment start, laser off
      travel.target = s.start;
      travel.speed = kTravelSpeedName;
      prog.moves.push_back(travel);
      pending_break = false;
    }
    Move mv;
    mv.target = s.end;
    mv.on = s.laser_on;
    if (s.laser_on) {
      mv.speed = speedNameFor(prog.speeds, print_speeds, s.speed, "vLaamPrint", true);
      mv.run_start = prog.moves.empty() || !prog.moves.back().on || pending_break;
      if (mv.run_start) {
        ++tracks;
        mv.comment = "Track " + std::to_string(tracks) + ", layer " + std::to_string(s.layer) + ".";
      }
    } else {
      mv.speed = options.travel_uses_segment_speed
                     ? speedNameFor(prog.speeds, travel_speeds, s.speed, kTravelSpeedName, true)
                     : std::string(kTravelSpeedName);
    }
    pending_break = false;
    prog.moves.push_back(mv);
    position = s.end;
    have_position = true;
  }
  if (prog.moves.empty()) fail("tool path has no segment longer than 1 um");
  prog.header.push_back("Segments: " + std::to_string(path.segments.size()) + " (laser on " + std::to_string(on_count) +
                        ", off " + std::to_string(off_count) + ", dropped < 1 um " + std::to_string(dropped) +
                        "); tracks: " + std::to_string(tracks) + "; moves: " + std::to_string(prog.moves.size()) + ".");
  prog.header.push_back("Laser-on length " + mm(on_length) + " mm, travel length " + mm(off_length) +
                        " mm (segments only).");
  if (prog.fine_point_switching) {
    prog.header.push_back("Laser output " + options.laser_output + " switched by SetDO at fine points (dwell " +
                          formatRapidFixed(options.fine_point_dwell, 3) + " s after switching on).");
  } else {
    std::string laser = options.laser_on_lag == 0.0 && options.laser_off_lag == 0.0
                            ? "TriggIO"
                            : "TriggEquip (lag on " + formatRapidFixed(options.laser_on_lag, 3) + " s, off " +
                                  formatRapidFixed(options.laser_off_lag, 3) + " s)";
    prog.header.push_back("Laser output " + options.laser_output + " switched on path positions by " + laser +
                          " + TriggL.");
  }
  return emit(prog);
}

// --- scan program -------------------------------------------------------------------------------
std::vector<RapidModule> generateRapidScanProgram(const std::vector<ScanPass>& passes,
                                                  const RapidScanOptions& options) {
  if (passes.empty()) fail("scan pass list is empty");
  validateCommon(options);
  requireSpeed(options.scan_speed, "scan_speed");
  requireOutputs({options.laser_output, options.scan_trigger_output});

  Program prog;
  prog.options = &options;
  prog.kind = "scan";
  prog.switched_output = options.scan_trigger_output;
  prog.trig_on = "trScanOn";
  prog.trig_off = "trScanOff";
  prog.off_outputs = {options.laser_output, options.scan_trigger_output};
  validateInterlock(options, prog.off_outputs);
  prog.speeds.emplace_back(kTravelSpeedName, options.travel_speed);
  prog.speeds.emplace_back("vLaamScan", options.scan_speed);
  double length = 0.0;
  for (std::size_t k = 0; k < passes.size(); ++k) {
    const ScanPass& p = passes[k];
    const std::string where = "scan pass " + std::to_string(k);
    requirePoint(p.start, where + " start");
    requirePoint(p.end, where + " end");
    const double l = (p.end - p.start).norm();
    if (l < kMinMoveLength) fail(where + " is shorter than 1 um");
    length += l;
    if (prog.moves.empty() || (p.start - prog.moves.back().target).norm() >= kMinMoveLength) {
      Move travel;
      travel.target = p.start;
      travel.speed = kTravelSpeedName;
      prog.moves.push_back(travel);
    }
    Move mv;
    mv.target = p.end;
    mv.on = true;
    mv.run_start = true;  // every pass is its own trigger window
    mv.speed = "vLaamScan";
    mv.comment = "Pass " + std::to_string(k + 1) + ".";
    prog.moves.push_back(mv);
  }
  prog.header.push_back("Passes: " + std::to_string(passes.size()) + ", scanned length " + mm(length) +
                        " mm; moves: " + std::to_string(prog.moves.size()) + ".");
  prog.header.push_back("Scan trigger " + options.scan_trigger_output +
                        " is 1 during each pass "
                        "(TriggIO + TriggL); laser output " +
                        options.laser_output + " stays 0 throughout.");
  return emit(prog);
}

// --- program file -------------------------------------------------------------------------------
std::string makeRapidProgramFile(const std::vector<RapidModule>& modules) {
  if (modules.empty()) fail("no modules for the program file");
  std::string text = "<?xml version=\"1.0\" encoding=\"ISO-8859-1\" ?>\n<Program>\n";
  for (const auto& m : modules) {
    requireIdentifier(m.name, "module name");
    text += "\t<Module>" + m.name + ".mod</Module>\n";
  }
  text += "</Program>\n";
  return text;
}

std::vector<std::string> writeRapidProgram(const std::vector<RapidModule>& modules, const std::string& directory,
                                           const std::string& program_name) {
  requireIdentifier(program_name, "program_name");
  const std::string pgf = makeRapidProgramFile(modules);
  const std::string dir = directory.empty() ? std::string(".") : directory;
  std::vector<std::string> written;
  auto write = [&](const std::string& file, const std::string& text) {
    const std::string full = dir + "/" + file;
    std::ofstream out(full, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("RAPID writer: cannot open '" + full + "' for writing");
    out << text;
    out.close();
    if (!out) throw std::runtime_error("RAPID writer: failed writing '" + full + "'");
    written.push_back(full);
  };
  for (const auto& m : modules) write(m.name + ".mod", m.text);
  write(program_name + ".pgf", pgf);
  return written;
}

}  // namespace laam
