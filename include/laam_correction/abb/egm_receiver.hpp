// Receiver for ABB Externally Guided Motion (EGM) state messages: the controller streams
// `EgmRobot` (protobuf, ABB's egm.proto) over UDP, about every 4 ms. ROS-free.
//
// Units: EGM sends joints in degrees (robot axes and rotational external axes, here the two
// positioner axes of the IRBP A), positions in mm; EgmState holds radians and metres. The
// controller clock (feedBack.time, seconds + microseconds) is kept as seconds.
//
// A lost stream is a stream with no valid message for longer than the timeout given to
// streamAlive(); the receiver itself never blocks longer than the wait given to receive().
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace laam {

/// One EgmRobot message in SI units (radians, metres) with the controller clock.
struct EgmState {
  std::uint32_t seqno = 0;              // header.seqno (wraps)
  std::uint32_t tm = 0;                 // header.tm, ms (controller send time stamp)
  bool has_clock = false;               // feedBack.time present
  std::uint64_t clock_sec = 0;          // controller clock, s since 1970 ...
  std::uint32_t clock_usec = 0;         // ... plus microseconds
  std::vector<double> joints;           // rad, robot axes 1..6 (feedBack.joints)
  std::vector<double> external_joints;  // rad, feedBack.externalJoints (rotational axes)
  bool has_pose = false;
  double position[3] = {0, 0, 0};        // m, feedBack.cartesian.pos
  double orientation[4] = {1, 0, 0, 0};  // feedBack.cartesian.orient u0..u3 (w, x, y, z)
  bool motors_on = false;                // motorState == MOTORS_ON
  bool rapid_running = false;            // rapidExecState == RAPID_RUNNING
  std::vector<double> test_signals;      // testSignals.signals (the emulator: its digital outputs)
  /// Controller clock, s.
  double controllerTime() const { return double(clock_sec) + 1e-6 * double(clock_usec); }  // s
};

/// Parses one EgmRobot datagram. Throws std::invalid_argument for anything that is not a valid
/// EgmRobot with 6 finite robot joints (and finite external joints, if any).
EgmState parseEgmRobot(const std::string& datagram);

/// A UDP socket receiving the controller's EgmRobot stream.
class EgmReceiver {
 public:
  /// Binds a UDP socket on bind_address:port (port 0: an ephemeral port, see port()).
  /// Throws std::runtime_error if the socket cannot be bound.
  explicit EgmReceiver(int port, const std::string& bind_address = "0.0.0.0");
  /// Closes the socket.
  ~EgmReceiver();
  EgmReceiver(const EgmReceiver&) = delete;
  EgmReceiver& operator=(const EgmReceiver&) = delete;

  /// The bound UDP port.
  int port() const { return port_; }

  /// Waits at most `wait` seconds for one valid message (invalid datagrams are counted and
  /// skipped). Returns nullopt on timeout.
  std::optional<EgmState> receive(double wait);

  /// True if a valid message arrived within the last `timeout` seconds.
  bool streamAlive(double timeout) const;
  /// Datagrams skipped as invalid so far.
  std::size_t invalidCount() const { return invalid_; }
  /// Why the last invalid datagram was skipped.
  const std::string& lastError() const { return last_error_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  std::size_t invalid_ = 0;
  std::string last_error_;
  std::optional<std::chrono::steady_clock::time_point> last_valid_;
};

}  // namespace laam
