// The scripted IRC5 of test/support/fake_abb_controller.hpp as a process, for the bridge's rostest
// when the real controller emulator is not used:  fake_abb_controller <rws_port> <egm_port>
#include <csignal>
#include <iostream>

#include "fake_abb_controller.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: fake_abb_controller <rws_port> <egm_port> [run_time_s]\n";
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  laam_test::FakeAbbController controller(argc > 3 ? std::stod(argv[3]) : 1.0, std::stoi(argv[1]));
  controller.startEgm(std::stoi(argv[2]));
  std::cout << "fake_abb_controller: RWS 127.0.0.1:" << controller.rwsPort() << ", EGM to 127.0.0.1:" << argv[2]
            << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return 0;
}
