// A minimal scripted IRC5 for the bridge's tests: the RWS 1.0 resources the bridge uses (on
// FakeRwsServer: digest, cookies, recorded requests), mastership enforced for loadmod / unloadmod
// / resetpp, a program that "runs" for a set wall time with the laser output on (as if a TriggIO
// had fired), and an EGM EgmRobot stream to the bridge. It is deliberately not the emulator: it
// models only what the bridge's safety logic reacts to. Faults: EGM pause, HTTP black hole, a
// program that the controller stops with an error (failNextProgram).
// Test control (through the same digest-protected server):
//   POST /fake/egm?pause=1|0        stop / resume the EGM stream
//   POST /fake/blackhole?seconds=s  requests in the next s seconds get no reply (then 503)
//   POST /fake/run_time?seconds=s   how long the next started program runs
//   GET  /fake/status               JSON: laser, running, starts, stops, loaded, files, requests
#pragma once

#include <arpa/inet.h>
#include <egm.pb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "fake_rws_server.hpp"

namespace laam_test {

class FakeAbbController {
 public:
  explicit FakeAbbController(double run_time, int rws_port = 0)
      : server_("Default User", "robotics", rws_port), run_time_(run_time) {
    server_.setHandler([this](const httplib::Request& req, httplib::Response& res) { handle(req, res); });
  }
  ~FakeAbbController() {
    stopEgm();
    server_.stop();
  }

  int rwsPort() const { return server_.port(); }
  FakeRwsServer& server() { return server_; }

  // EgmRobot every 4 ms to 127.0.0.1:port; joints advance slowly so a test can see motion.
  void startEgm(int port) {
    egm_port_ = port;
    egm_run_ = true;
    egm_thread_ = std::thread([this] { egmLoop(); });
  }
  void stopEgm() {
    egm_run_ = false;
    if (egm_thread_.joinable()) egm_thread_.join();
  }
  void pauseEgm(bool pause) { egm_paused_ = pause; }
  // Requests arriving in the next `seconds` get no reply before the client's timeout.
  void blackHole(double seconds) {
    std::lock_guard<std::mutex> lock(mutex_);
    black_hole_until_ =
        std::chrono::steady_clock::now() +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  }

  // The next started program ends after its run time with an error in the event log (msgtype 3,
  // `title`), as a RAPID or motion error would.
  void failNextProgram(const std::string& title) {
    std::lock_guard<std::mutex> lock(mutex_);
    fail_title_ = title;
  }

  bool laserOn() {
    std::lock_guard<std::mutex> lock(mutex_);
    return signals_["doLaserOn"];
  }
  // A digital signal as someone else (the FlexPendant, another client) set it.
  void setSignal(const std::string& name, bool value) {
    std::lock_guard<std::mutex> lock(mutex_);
    signals_[name] = value;
  }
  // How often the signal was written over RWS (the bridge's heartbeat toggles).
  int signalWrites(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    return signal_writes_[name];
  }
  bool running() {
    std::lock_guard<std::mutex> lock(mutex_);
    updateExecution();
    return running_;
  }
  std::set<std::string> loadedModules() {
    std::lock_guard<std::mutex> lock(mutex_);
    return loaded_;
  }
  std::map<std::string, std::string> files() {
    std::lock_guard<std::mutex> lock(mutex_);
    return files_;
  }
  int starts() {
    std::lock_guard<std::mutex> lock(mutex_);
    return starts_;
  }
  int stops() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stops_;
  }
  // Controller clock of the EGM stream: starts at 5000 s, advances with wall time.
  static constexpr std::uint64_t kClockStart = 5000;
  static constexpr double kJoint1Deg = 30.0;

 private:
  static std::string state(const std::string& type, const std::string& field, const std::string& value) {
    return R"({"_embedded":{"_state":[{"_type":")" + type + R"(",")" + field + R"(":")" + value + R"("}]}})";
  }

  void updateExecution() {  // mutex_ held
    if (running_ && std::chrono::steady_clock::now() >= run_until_) {
      running_ = false;
      signals_["doLaserOn"] = false;  // the program's own TriggIO off at the end of the track
      if (failing_) errors_.push_back(failing_title_);
      failing_ = false;
    }
  }

  void handle(const httplib::Request& req, httplib::Response& res) {
    if (req.path.rfind("/fake/", 0) == 0) {  // test control is never black-holed
      control(req, res);
      return;
    }
    std::chrono::steady_clock::time_point hole;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      hole = black_hole_until_;
    }
    if (std::chrono::steady_clock::now() < hole) {
      std::this_thread::sleep_until(hole);
      res.status = 503;
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    updateExecution();
    const std::string& path = req.path;
    const std::string action = req.get_param_value("action");
    res.status = 204;
    if (path.rfind("/fileservice/$HOME/", 0) == 0) {
      const std::string name = path.substr(std::string("/fileservice/$HOME/").size());
      if (req.method == "PUT") {
        files_[name] = req.body;
        res.status = 201;
      } else if (req.method == "DELETE") {
        res.status = files_.erase(name) ? 204 : 404;
      }
    } else if (path == "/rw/mastership/rapid") {
      mastership_ = action == "request";
    } else if (path == "/rw/rapid/tasks/T_ROB1" && action == "loadmod") {
      if (!mastership_) {
        res.status = 403;
        return;
      }
      const std::string file = req.get_param_value("modulepath").substr(std::string("$HOME/").size());
      if (!files_.count(file)) {
        res.status = 400;
        res.set_content(R"({"status":{"code":-1073445859,"msg":"File not found"}})", "application/json");
        return;
      }
      loaded_.insert(file.substr(0, file.size() - 4));
    } else if (path == "/rw/rapid/tasks/T_ROB1" && action == "unloadmod") {
      if (!mastership_) {
        res.status = 403;
        return;
      }
      loaded_.erase(req.get_param_value("module"));
    } else if (path == "/rw/rapid/execution") {
      if (req.method == "GET") {
        res.status = 200;
        res.set_content(state("rap-execution", "ctrlexecstate", running_ ? "running" : "stopped"), "application/json");
      } else if (action == "resetpp") {
        res.status = mastership_ ? 204 : 403;
      } else if (action == "start") {
        if (loaded_.empty()) {
          res.status = 400;
          return;
        }
        ++starts_;
        running_ = true;
        failing_ = !fail_title_.empty();
        failing_title_ = fail_title_;
        fail_title_.clear();
        signals_["doLaserOn"] = true;
        run_until_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(run_time_));
      } else if (action == "stop") {
        ++stops_;
        running_ = false;  // a stop leaves the outputs as they are, as on a real controller
      }
    } else if (path.rfind("/rw/iosystem/signals/", 0) == 0) {
      const std::string name = path.substr(std::string("/rw/iosystem/signals/").size());
      if (req.method == "GET") {
        res.status = 200;
        res.set_content(state("ios-signal-li", "lvalue", signals_[name] ? "1" : "0"), "application/json");
      } else if (action == "set") {
        signals_[name] = req.get_param_value("lvalue") == "1";
        ++signal_writes_[name];
      }
    } else if (path == "/rw/panel/ctrlstate") {
      res.status = 200;
      res.set_content(state("pnl-ctrlstate", "ctrlstate", "motoron"), "application/json");
    } else if (path == "/rw/panel/opmode") {
      res.status = 200;
      res.set_content(state("pnl-opmode", "opmode", "AUTO"), "application/json");
    } else if (path == "/rw/elog/0") {
      res.status = 200;
      std::string errors;  // newest first, after the first entry (sequence 1)
      for (std::size_t i = errors_.size(); i-- > 0;)
        errors += R"({"_type":"elog-message-li","_title":"/rw/elog/0/)" + std::to_string(i + 2) +
                  R"(","msgtype":"3","code":"40020","title":")" + errors_[i] + R"(","desc":"line 12"},)";
      res.set_content(R"({"_embedded":{"_state":[)" + errors +
                          R"({"_type":"elog-message-li","_title":"/rw/elog/0/1",)"
                          R"("msgtype":"1","code":"10002","title":"Program pointer reset","desc":""}]}})",
                      "application/json");
    } else if (path == "/logout") {
      res.status = 200;
    } else {
      res.status = 404;
    }
  }

  void control(const httplib::Request& req, httplib::Response& res) {
    res.status = 204;
    if (req.path == "/fake/egm") {
      pauseEgm(req.get_param_value("pause") == "1");
    } else if (req.path == "/fake/blackhole") {
      blackHole(std::stod(req.get_param_value("seconds")));
    } else if (req.path == "/fake/run_time") {
      std::lock_guard<std::mutex> lock(mutex_);
      run_time_ = std::stod(req.get_param_value("seconds"));
    } else if (req.path == "/fake/status") {
      std::lock_guard<std::mutex> lock(mutex_);
      updateExecution();
      std::string json = std::string("{\"laser\":") + (signals_["doLaserOn"] ? "true" : "false") +
                         ",\"scan\":" + (signals_["doScanTrigger"] ? "true" : "false") +
                         ",\"running\":" + (running_ ? "true" : "false") + ",\"starts\":" + std::to_string(starts_) +
                         ",\"stops\":" + std::to_string(stops_) + ",\"loaded\":[";
      bool first = true;
      for (const auto& m : loaded_) json += (first ? "\"" : ",\"") + m + "\"", first = false;
      json += "],\"files\":[";
      first = true;
      for (const auto& f : files_) json += (first ? "\"" : ",\"") + f.first + "\"", first = false;
      json += "],\"requests\":[";
      first = true;
      for (const auto& r : server_.served()) {
        if (r.target.rfind("/fake/", 0) == 0) continue;
        json += std::string(first ? "" : ",") + "\"" + r.method + " " + r.target + "\"";
        first = false;
      }
      json += "]}";
      res.status = 200;
      res.set_content(json, "application/json");
    } else {
      res.status = 404;
    }
  }

  void egmLoop() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(egm_port_));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const auto t0 = std::chrono::steady_clock::now();
    unsigned seq = 0;
    while (egm_run_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
      if (egm_paused_) continue;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      abb::egm::EgmRobot m;
      m.mutable_header()->set_seqno(++seq);
      m.mutable_header()->set_tm(static_cast<unsigned>(t * 1000));
      m.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
      auto* fb = m.mutable_feedback();
      fb->mutable_joints()->add_joints(kJoint1Deg);
      for (int i = 0; i < 5; ++i) fb->mutable_joints()->add_joints(10.0 * i);
      fb->mutable_externaljoints()->add_joints(-90.0);
      fb->mutable_externaljoints()->add_joints(180.0);
      const double clock = double(kClockStart) + t;
      fb->mutable_time()->set_sec(static_cast<std::uint64_t>(clock));
      fb->mutable_time()->set_usec(static_cast<std::uint64_t>((clock - std::floor(clock)) * 1e6));
      m.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_ON);
      const std::string data = m.SerializeAsString();
      ::sendto(fd, data.data(), data.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    }
    ::close(fd);
  }

  FakeRwsServer server_;
  double run_time_;
  std::mutex mutex_;
  std::map<std::string, std::string> files_;
  std::set<std::string> loaded_;
  std::map<std::string, bool> signals_;
  std::map<std::string, int> signal_writes_;
  bool mastership_ = false;
  bool running_ = false;
  int starts_ = 0, stops_ = 0;
  std::string fail_title_, failing_title_;  // failNextProgram: armed / for the running program
  bool failing_ = false;
  std::vector<std::string> errors_;  // error titles in the event log, oldest first
  std::chrono::steady_clock::time_point run_until_, black_hole_until_;
  int egm_port_ = 0;
  std::atomic<bool> egm_run_{false}, egm_paused_{false};
  std::thread egm_thread_;
};

}  // namespace laam_test
