// RAPID writer: the module text -- header, data declarations, main, group and track routines
// with their moves and laser switching (triggers or SetDO at fine points); see writer_internal.hpp.
#include <algorithm>
#include <map>
#include <string>

#include "writer_internal.hpp"

namespace laam {
namespace rapid {
namespace writer {

std::vector<RapidModule> emit(Program& prog) {
  const RapidCommonOptions& o = *prog.options;
  std::vector<Move>& moves = prog.moves;
  const std::size_t n = moves.size();
  if (n == 0) fail("nothing to move to");
  const Layout layout = planLayout(prog);
  const std::vector<bool>& fine = layout.fine;
  const std::vector<RoutinePlan>& routines = layout.routines;
  const std::vector<ModulePlan>& modules = layout.modules;
  const std::vector<GroupPlan>& groups = layout.groups;
  const std::string approach_name = kApproachName;
  const std::string retract_name = kRetractName;
  auto targetName = [&](std::size_t i) { return layout.targetName(i); };

  const std::string tool_wobj = o.tool.name + " \\WObj:=" + o.wobj.name + ";";
  const std::string travel_speed = kTravelSpeedName;
  std::map<std::string, double> speed_value(prog.speeds.begin(), prog.speeds.end());
  const Point3 up = Point3::UnitZ();
  const Point3 approach = moves.front().target + o.approach_height * up;
  const Point3 retract = moves.back().target + o.retract_height * up;
  requirePoint(approach, "approach point");
  requirePoint(retract, "retract point");

  std::vector<RapidModule> result;
  for (std::size_t m = 0; m < modules.size(); ++m) {
    const ModulePlan& plan = modules[m];
    std::string text;
    text += "MODULE " + plan.name + "\n";
    if (m == 0) {
      appendComment(text, "  ", "laam_correction RAPID " + prog.kind + " program, generated; do not edit by hand.",
                    "header");
      if (!o.comment.empty()) appendComment(text, "  ", o.comment, "comment");
      for (const auto& h : prog.header) appendComment(text, "  ", h, "header");
      appendComment(text, "  ", "Units: mm, mm/s, deg, kg; orientations [q1,q2,q3,q4] = [w,x,y,z].", "header");
      if (modules.size() > 1) {
        std::string list;
        for (std::size_t k = 1; k < modules.size(); ++k) list += (k > 1 ? ", " : "") + modules[k].name;
        appendComment(text, "  ",
                      "Modules: " + std::to_string(modules.size()) +
                          ". Load all into "
                          "the same task before starting main (program file .pgf): " +
                          list + ".",
                      "header");
      }
    } else {
      appendComment(text, "  ",
                    "laam_correction RAPID " + prog.kind + " program, module " + std::to_string(m + 1) + " of " +
                        std::to_string(modules.size()) + "; generated. Routines called from main() in module " +
                        modules[0].name + ".",
                    "header");
    }

    // Which speeds, triggdata and targets this module uses.
    std::vector<std::string> speeds_used;
    auto useSpeed = [&](const std::string& s) {
      if (std::find(speeds_used.begin(), speeds_used.end(), s) == speeds_used.end()) speeds_used.push_back(s);
    };
    bool uses_on = false, uses_off = false;
    if (m == 0) useSpeed(travel_speed);
    for (std::size_t r : plan.routines) {
      for (std::size_t i = routines[r].first; i < routines[r].last; ++i) {
        useSpeed(moves[i].speed);
        uses_on = uses_on || moves[i].run_start;
        uses_off = uses_off || moves[i].run_end;
      }
    }
    // Declare in the global order of first use.
    std::vector<std::string> ordered;
    for (const auto& s : prog.speeds) {
      if (std::find(speeds_used.begin(), speeds_used.end(), s.first) != speeds_used.end()) ordered.push_back(s.first);
    }

    if (m == 0) {
      appendComment(text, "  ",
                    std::string(prog.kind == "print" ? "Laser head: TCP at the nozzle focus"
                                                     : "Line scanner: TCP at the sensor TCP") +
                        ", stand-off " + mm(o.tool.standoff) + " mm along tool z.",
                    "header");
      text += "  PERS tooldata " + o.tool.name + ":=" + toolText(o.tool) + ";\n";
      appendComment(text, "  ", "Work object on the positioner (ufprog FALSE: coordinated with ufmec).", "header");
      text += "  PERS wobjdata " + o.wobj.name + ":=" + wobjText(o.wobj) + ";\n";
      text += interlockData(prog);
    }
    for (const auto& s : ordered) {
      text += "  LOCAL CONST speeddata " + s + ":=" + speedText(speed_value[s]) + ";\n";
    }
    if (uses_on && !prog.fine_point_switching) text += "  LOCAL VAR triggdata " + prog.trig_on + ";\n";
    if (uses_off && !prog.fine_point_switching) text += "  LOCAL VAR triggdata " + prog.trig_off + ";\n";
    if (m == 0) {
      text += "  LOCAL CONST robtarget " + approach_name + ":=" + robtargetText(approach, o.target) + ";\n";
      text += "  LOCAL CONST robtarget " + retract_name + ":=" + robtargetText(retract, o.target) + ";\n";
    }
    for (std::size_t r : plan.routines) {
      for (std::size_t i = routines[r].first; i < routines[r].last; ++i) {
        text += "  LOCAL CONST robtarget " + targetName(i) + ":=" + robtargetText(moves[i].target, o.target) + ";\n";
      }
    }

    if (m == 0) {
      text += "\n  PROC main()\n";
      appendComment(text, "    ", "Outputs off before any motion: a restart never begins with the laser on.", "main");
      for (const auto& s : prog.off_outputs) text += "    SetDO " + s + ", 0;\n";
      text += interlockSetup(prog);
      const std::string conf = o.conf_monitoring ? "\\On" : "\\Off";
      text += "    ConfJ " + conf + ";\n";
      text += "    ConfL " + conf + ";\n";
      text += "    MoveJ " + approach_name + ", " + travel_speed + ", fine, " + tool_wobj + "\n";
      for (const auto& s : prog.process_outputs) text += "    SetDO " + s + ", 1;\n";
      if (!prog.process_outputs.empty() && prog.settle_time > 0.0) {
        text += "    WaitTime " + formatRapidFixed(prog.settle_time, 3) + ";\n";
      }
      if (groups.empty()) {
        for (const auto& r : routines) text += "    " + r.name + ";\n";
      } else {
        for (const auto& g : groups) text += "    " + g.name + ";\n";
      }
      appendComment(text, "    ", "End of path: outputs off, then retract.", "main");
      for (const auto& s : prog.off_outputs) text += "    SetDO " + s + ", 0;\n";
      text += "    MoveL " + retract_name + ", " + travel_speed + ", fine, " + tool_wobj + "\n";
      text += "  ENDPROC\n";
      for (const auto& g : groups) {
        text += "\n  PROC " + g.name + "()\n";
        for (const auto& c : g.calls) text += "    " + c + ";\n";
        text += "  ENDPROC\n";
      }
      text += interlockRoutines(prog);
    }

    for (std::size_t r : plan.routines) {
      const RoutinePlan& rt = routines[r];
      text += "\n  PROC " + rt.name + "()\n";
      appendComment(
          text, "    ",
          "Moves " + std::to_string(rt.first + 1) + "-" + std::to_string(rt.last) + " of " + std::to_string(n) + ".",
          "routine");
      bool r_on = false, r_off = false;
      for (std::size_t i = rt.first; i < rt.last; ++i) {
        r_on = r_on || moves[i].run_start;
        r_off = r_off || moves[i].run_end;
      }
      // Trigger set-up in every routine that uses it, so each routine is self-contained.
      if (r_on && !prog.fine_point_switching)
        text += "    " + triggText(prog.trig_on, true, prog.on_lag, prog.switched_output, 1) + "\n";
      if (r_off && !prog.fine_point_switching)
        text += "    " + triggText(prog.trig_off, false, prog.off_lag, prog.switched_output, 0) + "\n";
      for (std::size_t i = rt.first; i < rt.last; ++i) {
        const Move& mv = moves[i];
        if (!mv.comment.empty()) appendComment(text, "    ", mv.comment, "move comment");
        const std::string zone = fine[i] ? "fine" : o.zone;
        if (prog.fine_point_switching && mv.on) {
          // The previous move ended in a fine point: switch on at standstill, dwell, move; the
          // run's last move ends in a fine point, then switch off.
          if (mv.run_start) {
            text += "    SetDO " + prog.switched_output + ", 1;\n";
            if (prog.fine_point_dwell > 0.0)
              text += "    WaitTime " + formatRapidFixed(prog.fine_point_dwell, 3) + ";\n";
          }
          text += "    MoveL " + targetName(i) + ", " + mv.speed + ", " + zone + ", " + tool_wobj + "\n";
          if (mv.run_end) text += "    SetDO " + prog.switched_output + ", 0;\n";
        } else if (mv.on && (mv.run_start || mv.run_end)) {
          std::string trig = mv.run_start ? prog.trig_on : prog.trig_off;
          if (mv.run_start && mv.run_end) trig += " \\T2:=" + prog.trig_off;
          text += "    TriggL " + targetName(i) + ", " + mv.speed + ", " + trig + ", " + zone + ", " + tool_wobj + "\n";
        } else {
          text += "    MoveL " + targetName(i) + ", " + mv.speed + ", " + zone + ", " + tool_wobj + "\n";
        }
      }
      text += "  ENDPROC\n";
    }
    text += "ENDMODULE\n";
    if (!std::all_of(text.begin(), text.end(), [](char c) {
          const unsigned char u = static_cast<unsigned char>(c);
          return u == '\n' || (u >= 0x20 && u <= 0x7E);
        })) {
      fail("internal error: generated text is not ASCII");
    }
    result.push_back({plan.name, std::move(text)});
  }
  return result;
}

}  // namespace writer
}  // namespace rapid
}  // namespace laam
