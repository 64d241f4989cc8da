#include "laam_correction/twin/rapid_twin.hpp"

#include <stdexcept>

#include "laam_correction/twin/twin_follower.hpp"

namespace laam {

RapidMotion::RapidMotion() {
  // config/bridge.yaml: the laser TCP 0.350 m along ABB tool0 z, the head's payload, the
  // workpiece frame 10 mm above the turntable (ufprog FALSE, coordinated with STN1).
  program.tool.head_offset = Point3(0.0, 0.0, 0.338);
  program.tool.standoff = 0.012;
  program.tool.mass = 8.38;
  program.tool.centre_of_gravity = Point3(0.0, 0.00363, 0.15338);
  program.tool.inertia = Eigen::Vector3d(0.07065, 0.06858, 0.01475);
  program.wobj.oframe.position = Point3(0.0, 0.0, 0.010);
  // config/bridge.yaml: SetDO at fine points with a 25 ms dwell.
  program.laser_switching = RapidPrintOptions::LaserSwitching::FinePoints;
  program.fine_point_dwell = 0.025;
  // Offline: no PC link to supervise (the interlock's TRAPs never move the robot, so the motion
  // is the same with it).
  program.interlock = false;
  // cell.launch: abb_controller_emulator --acceleration 0.5 --settle-time 0.025.
  controller.tcp_acceleration = 0.5;
  controller.settle_time = 0.025;
}

std::vector<std::string> rapidSignals(const RapidMotion& motion) {
  std::vector<std::string> s{motion.program.laser_output};
  s.insert(s.end(), motion.program.process_outputs.begin(), motion.program.process_outputs.end());
  return s;
}

std::unique_ptr<rapid::RapidTask> makeRapidTask(const RapidMotion& motion) {
  return std::make_unique<rapid::RapidTask>(motion.controller, rapidSignals(motion));
}

double executeToolPathThroughRapid(DepositionTwin& twin, rapid::RapidTask& task, const ToolPath& path,
                                   const RapidMotion& motion, double t) {
  if (!(motion.sample_period > 0.0))
    throw std::invalid_argument("executeToolPathThroughRapid: sample_period must be > 0 s");
  const std::vector<RapidModule> modules = generateRapidPrintProgram(path, motion.program);
  rapid::RapidProgram program(rapidSignals(motion));
  for (const RapidModule& m : modules) program.loadModule(m.text, m.name + ".mod", false);
  task.resetProgramPointer(program);

  // Twin time = t + (controller time - controller time at the start).
  const double t0 = task.time();
  TwinFollower follower(&twin, 10.0 * motion.sample_period);
  bool done = false;
  std::string error;
  task.on_program_end = [&] { done = true; };
  task.on_error = [&](int line, const std::string& module, const std::string& reason) {
    error = module + " line " + std::to_string(line) + ": " + reason;
  };
  task.on_io = [&](const rapid::IoEvent& e) {
    if (e.signal == motion.program.laser_output) follower.laserEvent(t + e.time - t0, e.value != 0);
  };
  follower.laserEvent(t, task.output(motion.program.laser_output) > 0);
  auto feed = [&] {
    const Eigen::Vector3d p = task.tcpInWobj().translation();
    follower.sample(t + task.time() - t0, Point3(p.x(), p.y(), p.z()));
  };
  task.start();
  feed();
  double next_sample = task.time() + motion.sample_period;
  const double dt = 0.004;  // s, the IRC5 motion cycle (as the emulator)
  while (!done && error.empty()) {
    task.step(dt);
    if (task.time() + 1e-9 >= next_sample) {
      feed();
      next_sample += motion.sample_period;
    }
    if (task.time() - t0 > motion.max_program_time)
      error = "program still running after " + std::to_string(motion.max_program_time) + " s";
  }
  feed();
  follower.flush();
  task.on_io = nullptr;
  task.on_error = nullptr;
  task.on_program_end = nullptr;
  if (!error.empty()) {
    // A timeout leaves the program running: stop it and switch the laser off as a fault would.
    task.emergencyStop();
    task.setOutput(motion.program.laser_output, 0);
    throw std::runtime_error("executeToolPathThroughRapid: " + error);
  }
  return t + task.time() - t0;
}

}  // namespace laam
