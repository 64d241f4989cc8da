// EGM EgmRobot receiver; see include/laam_correction/abb/egm_receiver.hpp.
#include "laam_correction/abb/egm_receiver.hpp"

#include <arpa/inet.h>
#include <egm.pb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "laam_correction/geometry/geometry_types.hpp"  // kDeg

namespace laam {
namespace {

std::vector<double> degreesToRadians(const google::protobuf::RepeatedField<double>& degrees, const char* what) {
  std::vector<double> out;
  out.reserve(degrees.size());
  for (double d : degrees) {
    if (!std::isfinite(d)) throw std::invalid_argument(std::string("EGM: non-finite ") + what);
    out.push_back(d * kDeg);
  }
  return out;
}

}  // namespace

EgmState parseEgmRobot(const std::string& datagram) {
  abb::egm::EgmRobot robot;
  if (!robot.ParseFromString(datagram)) {
    throw std::invalid_argument("EGM: datagram of " + std::to_string(datagram.size()) +
                                " bytes is not an EgmRobot message");
  }
  if (!robot.has_feedback() || !robot.feedback().has_joints()) {
    throw std::invalid_argument("EGM: EgmRobot without feedBack.joints");
  }
  EgmState s;
  if (robot.has_header()) {
    s.seqno = robot.header().seqno();
    s.tm = robot.header().tm();
  }
  const auto& fb = robot.feedback();
  s.joints = degreesToRadians(fb.joints().joints(), "robot joint");
  if (s.joints.size() != 6) {
    throw std::invalid_argument("EGM: feedBack.joints has " + std::to_string(s.joints.size()) + " values, expected 6");
  }
  if (fb.has_externaljoints()) {
    s.external_joints = degreesToRadians(fb.externaljoints().joints(), "external joint");
  }
  if (fb.has_time()) {
    s.has_clock = true;
    s.clock_sec = fb.time().sec();
    s.clock_usec = static_cast<std::uint32_t>(fb.time().usec());
  }
  if (fb.has_cartesian() && fb.cartesian().has_pos()) {
    s.has_pose = true;
    s.position[0] = fb.cartesian().pos().x() * 1e-3;
    s.position[1] = fb.cartesian().pos().y() * 1e-3;
    s.position[2] = fb.cartesian().pos().z() * 1e-3;
    if (fb.cartesian().has_orient()) {
      s.orientation[0] = fb.cartesian().orient().u0();
      s.orientation[1] = fb.cartesian().orient().u1();
      s.orientation[2] = fb.cartesian().orient().u2();
      s.orientation[3] = fb.cartesian().orient().u3();
    }
  }
  s.motors_on = robot.has_motorstate() && robot.motorstate().state() == abb::egm::EgmMotorState::MOTORS_ON;
  s.rapid_running =
      robot.has_rapidexecstate() && robot.rapidexecstate().state() == abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING;
  if (robot.has_testsignals())
    for (double v : robot.testsignals().signals()) s.test_signals.push_back(v);
  return s;
}

EgmReceiver::EgmReceiver(int port, const std::string& bind_address) {
  if (port < 0 || port > 65535) throw std::invalid_argument("EGM: port out of 0..65535");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("EGM: socket: ") + std::strerror(errno));
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    ::close(fd_);
    throw std::invalid_argument("EGM: bad bind address '" + bind_address + "'");
  }
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("EGM: cannot bind UDP " + bind_address + ":" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof(addr);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

EgmReceiver::~EgmReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<EgmState> EgmReceiver::receive(double wait) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long long>(std::max(0.0, wait) * 1e6));
  char buffer[65536];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return std::nullopt;
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw std::runtime_error(std::string("EGM: recv: ") + std::strerror(errno));
    }
    try {
      EgmState s = parseEgmRobot(std::string(buffer, static_cast<std::size_t>(n)));
      last_valid_ = std::chrono::steady_clock::now();
      return s;
    } catch (const std::invalid_argument& e) {
      ++invalid_;
      last_error_ = e.what();
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
  }
}

bool EgmReceiver::streamAlive(double timeout) const {
  return last_valid_ &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - *last_valid_).count() <= timeout;
}

}  // namespace laam
