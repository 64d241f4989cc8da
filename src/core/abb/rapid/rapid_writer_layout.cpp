// RAPID writer: how a program is laid out -- laser runs and the fine rule, routines of at most
// max_targets_per_routine moves, modules of at most max_targets_per_module robtargets, group
// routines when main would call too many, and unique names; see writer_internal.hpp.
#include <algorithm>
#include <map>
#include <string>

#include "writer_internal.hpp"

namespace laam {
namespace rapid {
namespace writer {

Layout planLayout(Program& prog) {
  const RapidCommonOptions& o = *prog.options;
  std::vector<Move>& moves = prog.moves;
  const std::size_t n = moves.size();
  Layout layout;

  // Runs: a run ends where the next move is off or starts a new run.
  for (std::size_t i = 0; i < n; ++i) {
    moves[i].run_end = moves[i].on && (i + 1 == n || !moves[i + 1].on || moves[i + 1].run_start);
  }
  // Fine rule: the last move of the path and every move right before a switch-on.
  std::vector<bool>& fine = layout.fine;
  fine.assign(n, false);
  for (std::size_t i = 0; i < n; ++i)
    fine[i] = (i + 1 == n) || moves[i + 1].run_start || (prog.fine_point_switching && moves[i].run_end);

  // Routines of at most L moves; modules of at most M robtargets (the first module also holds
  // the approach and retract targets).
  const std::size_t L = o.max_targets_per_routine;
  const std::size_t M = o.max_targets_per_module;
  std::vector<RoutinePlan>& routines = layout.routines;
  const std::size_t routine_count = (n + L - 1) / L;
  const std::size_t width = std::max<std::size_t>(4, std::to_string(routine_count).size());
  for (std::size_t r = 0; r < routine_count; ++r) {
    RoutinePlan rt;
    rt.name = o.routine_prefix + "_" + padded(r + 1, width);
    requireIdentifier(rt.name, "generated routine name (from routine_prefix)");
    rt.first = r * L;
    rt.last = std::min(n, rt.first + L);
    routines.push_back(rt);
  }
  std::vector<ModulePlan>& modules = layout.modules;
  modules.resize(1);
  modules[0].name = o.module_name;
  std::size_t used = 2;  // approach + retract
  for (std::size_t r = 0; r < routines.size(); ++r) {
    const std::size_t size = routines[r].last - routines[r].first;
    if (used + size > M) {
      modules.emplace_back();
      used = 0;
    }
    modules.back().routines.push_back(r);
    used += size;
  }
  const std::size_t mwidth = std::max<std::size_t>(3, std::to_string(modules.size()).size());
  for (std::size_t m = 1; m < modules.size(); ++m) {
    modules[m].name = o.module_name + "_M" + padded(m + 1, mwidth);
    requireIdentifier(modules[m].name, "generated module name (from module_name)");
  }
  // main calls at most L routines: beyond that, group routines (in the first module) do.
  std::vector<GroupPlan>& groups = layout.groups;
  if (routines.size() > L) {
    const std::size_t group_count = (routines.size() + L - 1) / L;
    if (group_count > L) {
      fail("path too long: " + std::to_string(n) + " moves need more than " + std::to_string(L) + "x" +
           std::to_string(L) + " routines; raise max_targets_per_routine");
    }
    const std::size_t gwidth = std::max<std::size_t>(3, std::to_string(group_count).size());
    for (std::size_t g = 0; g < group_count; ++g) {
      GroupPlan grp;
      grp.name = o.routine_prefix + "_G" + padded(g + 1, gwidth);
      requireIdentifier(grp.name, "generated group routine name (from routine_prefix)");
      for (std::size_t r = g * L; r < std::min(routines.size(), (g + 1) * L); ++r) {
        grp.calls.push_back(routines[r].name);
      }
      groups.push_back(grp);
    }
  }

  // Names: unique, case-insensitively (RAPID is case-insensitive).
  const std::string approach_name = kApproachName;
  const std::string retract_name = kRetractName;
  layout.target_width = std::max<std::size_t>(6, std::to_string(n).size());
  {
    std::map<std::string, std::string> seen;
    auto claim = [&](const std::string& name, const std::string& what) {
      auto res = seen.emplace(upper(name), what);
      if (!res.second) fail("name clash: " + what + " and " + res.first->second + " are both '" + name + "'");
    };
    claim("main", "routine main");
    for (const auto& m : modules) claim(m.name, "module " + m.name);
    for (const auto& r : routines) claim(r.name, "routine " + r.name);
    for (const auto& g : groups) claim(g.name, "routine " + g.name);
    claim(o.tool.name, "tool.name");
    claim(o.wobj.name, "wobj.name");
    for (const auto& s : prog.speeds) claim(s.first, "speeddata " + s.first);
    claim(prog.trig_on, "triggdata " + prog.trig_on);
    claim(prog.trig_off, "triggdata " + prog.trig_off);
    claim(approach_name, "robtarget " + approach_name);
    claim(retract_name, "robtarget " + retract_name);
    for (const auto& s : prog.off_outputs) claim(s, "output " + s);
    if (upper(o.zone) != "FINE") claim(o.zone, "zone");
    // Generated targets are "pT" + digits; only a user name of that shape can clash.
    auto notTargetShaped = [](const std::string& name) {
      const std::string u = upper(name);
      if (u.size() > 2 && u.compare(0, 2, "PT") == 0 &&
          std::all_of(u.begin() + 2, u.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        fail("name clash: '" + name + "' looks like a generated robtarget name (pT<digits>)");
      }
    };
    for (const std::string* user : {&o.tool.name, &o.wobj.name, &o.zone}) notTargetShaped(*user);
    for (const auto& s : prog.off_outputs) notTargetShaped(s);
  }
  return layout;
}

}  // namespace writer
}  // namespace rapid
}  // namespace laam
