// The controller-side interlock of every generated program (RapidCommonOptions::interlock,
// docs/controller_setup.md): the event routine that switches the program's outputs off, and the
// PC heartbeat watchdog. Integer counting in the TRAPs (no clock data): the check TRAP counts
// its own periods without a heartbeat edge, so that the limit holds on the controller clock
// whatever the program does (moves, waits) and needs no ClkRead.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "writer_internal.hpp"

namespace laam {
namespace rapid {
namespace writer {

namespace {
constexpr double kMinCyclicTimer = 0.1;  // s, RAPID ITimer: shortest cyclic interrupt
constexpr double kMaxHeartbeatLimit = 60.0;

// Missed check periods that trip the watchdog: with K, the true age of the last edge at the trip
// lies in [K p, (K + 1) p), so K = floor(limit / p) - 1 keeps it below the limit.
int missedPeriods(const RapidCommonOptions& o) {
  return static_cast<int>(std::floor(o.heartbeat_limit / o.heartbeat_check_period + 1e-9)) - 1;
}
}  // namespace

void validateInterlock(const RapidCommonOptions& o, const std::vector<std::string>& program_outputs) {
  if (!o.interlock) return;
  requireIdentifier(o.heartbeat_output, "heartbeat_output");
  for (const auto& s : o.interlock_outputs) requireIdentifier(s, "interlock_outputs");
  if (!std::isfinite(o.heartbeat_check_period) || o.heartbeat_check_period < kMinCyclicTimer ||
      o.heartbeat_check_period > kMaxHeartbeatLimit)
    fail("heartbeat_check_period must be within [0.1, 60] s (RAPID cyclic ITimer minimum 0.1 s)");
  if (!std::isfinite(o.heartbeat_limit) || o.heartbeat_limit > kMaxHeartbeatLimit || missedPeriods(o) < 1)
    fail("heartbeat_limit must be finite, <= 60 s and at least twice heartbeat_check_period");
  std::vector<std::string> all = program_outputs;
  all.push_back(o.heartbeat_output);
  requireOutputs(all);  // the heartbeat is none of the process outputs
}

std::vector<std::string> interlockOutputs(const Program& prog) {
  std::vector<std::string> out;
  auto add = [&](const std::string& s) {
    const std::string l = lower(s);
    if (std::none_of(out.begin(), out.end(), [&](const std::string& x) { return lower(x) == l; })) out.push_back(s);
  };
  for (const auto& s : prog.off_outputs) add(s);
  for (const auto& s : prog.options->interlock_outputs) add(s);
  return out;
}

std::string interlockData(const Program& prog) {
  if (!prog.options->interlock) return "";
  std::string t;
  appendComment(t, "  ", "Interlock: PC heartbeat watchdog (docs/controller_setup.md).", "interlock");
  t += "  LOCAL VAR intnum irLaamHbEdge;\n";
  t += "  LOCAL VAR intnum irLaamHbCheck;\n";
  t += "  LOCAL VAR num nLaamHbEdges:=0;\n";
  t += "  LOCAL VAR num nLaamHbSeen:=0;\n";
  t += "  LOCAL VAR num nLaamHbMissed:=0;\n";
  return t;
}

std::string interlockSetup(const Program& prog) {
  const RapidCommonOptions& o = *prog.options;
  if (!o.interlock) return "";
  std::string t;
  // Comment lines under 72 characters: the 80-column rule counts the indent too.
  appendComment(t, "    ", "Interlock: count the edges of " + o.heartbeat_output + " (the PC toggles it);",
                "interlock");
  appendComment(t, "    ", "laamHbCheck looks for one every " + formatRapidFixed(o.heartbeat_check_period, 3) + " s.",
                "interlock");
  t += "    IDelete irLaamHbEdge;\n";
  t += "    IDelete irLaamHbCheck;\n";
  t += "    CONNECT irLaamHbEdge WITH laamHbEdge;\n";
  t += "    ISignalDO " + o.heartbeat_output + ", 2, irLaamHbEdge;\n";
  t += "    CONNECT irLaamHbCheck WITH laamHbCheck;\n";
  t += "    ITimer " + formatRapidFixed(o.heartbeat_check_period, 3) + ", irLaamHbCheck;\n";
  return t;
}

std::string interlockRoutines(const Program& prog) {
  const RapidCommonOptions& o = *prog.options;
  if (!o.interlock) return "";
  const std::vector<std::string> off = interlockOutputs(prog);
  const std::string limit = formatRapidFixed(o.heartbeat_limit, 3);
  std::string t;
  t += "\n  PROC " + std::string(kEventRoutineName) + "()\n";
  appendComment(t, "    ", "Event routine for STOP, QSTOP, RESTART, RESET, POWER_ON", "interlock");
  appendComment(t, "    ", "(SYS / Event Routine): outputs keep their values at a stop.", "interlock");
  for (const auto& s : off) t += "    SetDO " + s + ", 0;\n";
  t += "  ENDPROC\n";
  t += "\n  LOCAL TRAP laamHbEdge\n";
  t += "    nLaamHbEdges:=(nLaamHbEdges + 1) MOD 1000000;\n";
  t += "  ENDTRAP\n";
  t += "\n  LOCAL TRAP laamHbCheck\n";
  appendComment(t, "    ", "No heartbeat edge for " + limit + " s: outputs off, robot stopped,", "interlock");
  appendComment(t, "    ", "program ended (EXIT: restart from main only).", "interlock");
  t += "    IF nLaamHbEdges <> nLaamHbSeen THEN\n";
  t += "      nLaamHbSeen:=nLaamHbEdges;\n";
  t += "      nLaamHbMissed:=0;\n";
  t += "    ELSE\n";
  t += "      nLaamHbMissed:=nLaamHbMissed + 1;\n";
  t += "      IF nLaamHbMissed >= " + std::to_string(missedPeriods(o)) + " THEN\n";
  for (const auto& s : off) t += "        SetDO " + s + ", 0;\n";
  t += "        StopMove;\n";
  t += "        ErrWrite \"LAAM PC heartbeat lost\", \"No edge of " + o.heartbeat_output + " for " + limit +
       " s\"\\RL2:=\"laser off, program ended\";\n";
  t += "        EXIT;\n";
  t += "      ENDIF\n";
  t += "    ENDIF\n";
  t += "  ENDTRAP\n";
  return t;
}

}  // namespace writer
}  // namespace rapid
}  // namespace laam
