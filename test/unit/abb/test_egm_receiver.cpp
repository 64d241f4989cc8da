// EGM receiver: EgmRobot datagrams over loopback UDP, degrees -> radians, lost stream, and every
// datagram checked at the door (foreign sender, malformed, bad time, joint count, NaN).
#include <arpa/inet.h>
#include <egm.pb.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <thread>

#include "laam_correction/abb/egm_receiver.hpp"

using laam::EgmReceiver;

namespace {

std::string robotMessage(unsigned seq, double j1_deg, double ext1_deg) {
  abb::egm::EgmRobot m;
  m.mutable_header()->set_seqno(seq);
  m.mutable_header()->set_tm(seq * 4);
  m.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
  auto* fb = m.mutable_feedback();
  fb->mutable_joints()->add_joints(j1_deg);
  for (double d : {10.0, -20.0, 30.0, -45.0, 90.0}) fb->mutable_joints()->add_joints(d);
  fb->mutable_externaljoints()->add_joints(ext1_deg);
  fb->mutable_externaljoints()->add_joints(-180.0);
  fb->mutable_time()->set_sec(1000 + seq);
  fb->mutable_time()->set_usec(250000);
  auto* pose = fb->mutable_cartesian();
  pose->mutable_pos()->set_x(1200.0);
  pose->mutable_pos()->set_y(-50.0);
  pose->mutable_pos()->set_z(800.0);
  pose->mutable_orient()->set_u0(0.0);
  pose->mutable_orient()->set_u1(0.0);
  pose->mutable_orient()->set_u2(1.0);
  pose->mutable_orient()->set_u3(0.0);
  m.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_ON);
  m.mutable_rapidexecstate()->set_state(abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING);
  m.mutable_testsignals()->add_signals(1.0);  // the emulator's doLaserOn
  m.mutable_testsignals()->add_signals(0.0);  // doScanTrigger
  return m.SerializeAsString();
}

// A UDP socket bound to 127.0.0.1 on a port from the OS: a sender whose source port is known.
struct Sender {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  int port = 0;
  Sender() {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    socklen_t len = sizeof(a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~Sender() { ::close(fd); }
  void send(int to_port, const std::string& data) const {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(to_port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::sendto(fd, data.data(), data.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  }
};

void sendTo(int port, const std::string& data) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::sendto(fd, data.data(), data.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  ::close(fd);
}

}  // namespace

TEST(EgmReceiver, ParsesDegreesToRadiansAndClock) {
  const laam::EgmState s = laam::parseEgmRobot(robotMessage(7, 45.0, 90.0));
  EXPECT_EQ(s.seqno, 7u);
  EXPECT_EQ(s.tm, 28u);
  ASSERT_EQ(s.joints.size(), 6u);
  EXPECT_NEAR(s.joints[0], M_PI / 4, 1e-12);
  EXPECT_NEAR(s.joints[5], M_PI / 2, 1e-12);
  ASSERT_EQ(s.external_joints.size(), 2u);
  EXPECT_NEAR(s.external_joints[0], M_PI / 2, 1e-12);
  EXPECT_NEAR(s.external_joints[1], -M_PI, 1e-12);
  EXPECT_TRUE(s.has_clock);
  EXPECT_DOUBLE_EQ(s.controllerTime(), 1007.25);
  EXPECT_TRUE(s.has_pose);
  EXPECT_NEAR(s.position[0], 1.2, 1e-12);
  EXPECT_NEAR(s.position[2], 0.8, 1e-12);
  EXPECT_TRUE(s.motors_on);
  EXPECT_TRUE(s.rapid_running);
  ASSERT_EQ(s.test_signals.size(), 2u);
  EXPECT_EQ(s.test_signals[0], 1.0);
  EXPECT_EQ(s.test_signals[1], 0.0);
}

TEST(EgmReceiver, RejectsBadDatagrams) {
  EXPECT_THROW(laam::parseEgmRobot("\xff\xff\xff not protobuf"), std::invalid_argument);
  abb::egm::EgmRobot m;
  m.mutable_header()->set_seqno(1);
  EXPECT_THROW(laam::parseEgmRobot(m.SerializeAsString()), std::invalid_argument);  // no joints
  m.mutable_feedback()->mutable_joints()->add_joints(1.0);
  EXPECT_THROW(laam::parseEgmRobot(m.SerializeAsString()), std::invalid_argument);  // 1 of 6
  for (int i = 0; i < 5; ++i) m.mutable_feedback()->mutable_joints()->add_joints(NAN);
  EXPECT_THROW(laam::parseEgmRobot(m.SerializeAsString()), std::invalid_argument);  // NaN
}

TEST(EgmReceiver, ReceivesOverUdpSkipsGarbageAndDetectsLoss) {
  EgmReceiver receiver(0, "127.0.0.1");
  ASSERT_GT(receiver.port(), 0);
  EXPECT_FALSE(receiver.streamAlive(1.0));  // nothing yet
  EXPECT_FALSE(receiver.receive(0.05).has_value());

  sendTo(receiver.port(), "garbage");
  sendTo(receiver.port(), robotMessage(3, 30.0, 0.0));
  const auto s = receiver.receive(1.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->seqno, 3u);
  EXPECT_NEAR(s->joints[0], M_PI / 6, 1e-12);
  EXPECT_EQ(receiver.invalidCount(), 1u);
  EXPECT_FALSE(receiver.lastError().empty());
  EXPECT_TRUE(receiver.streamAlive(1.0));

  // No message for longer than the timeout: the stream counts as lost.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_FALSE(receiver.streamAlive(0.1));
  EXPECT_FALSE(receiver.receive(0.05).has_value());
}

TEST(EgmReceiver, BindFailureIsClear) {
  EgmReceiver first(0, "127.0.0.1");
  EXPECT_THROW(EgmReceiver(0, "not-an-address"), std::invalid_argument);
  EXPECT_THROW(EgmReceiver(70000), std::invalid_argument);
  EXPECT_THROW(EgmReceiver(0, "127.0.0.1", {"controller", 0}), std::invalid_argument);
  EXPECT_THROW(EgmReceiver(0, "127.0.0.1", {"127.0.0.1", 70000}), std::invalid_argument);
}

laam::EgmReject rejectionOf(const std::string& datagram) {
  try {
    laam::parseEgmRobot(datagram);
  } catch (const laam::EgmDatagramError& e) {
    return e.reason();
  }
  ADD_FAILURE() << "datagram accepted";
  return laam::EgmReject::ForeignSender;
}

TEST(EgmReceiver, RefusesEachBadFieldWithItsReason) {
  using laam::EgmReject;
  abb::egm::EgmRobot m;
  ASSERT_TRUE(m.ParseFromString(robotMessage(1, 0.0, 0.0)));
  auto with = [&](auto change) {
    abb::egm::EgmRobot c = m;
    change(c);
    return c.SerializeAsString();
  };
  EXPECT_EQ(rejectionOf("\x08"), EgmReject::Malformed);  // truncated varint
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_joints()->add_joints(1.0); })),
            EgmReject::JointCount);  // 7 robot joints
  EXPECT_EQ(rejectionOf(with([](auto& c) {
              for (int i = 0; i < 7; ++i) c.mutable_feedback()->mutable_externaljoints()->add_joints(0.0);
            })),
            EgmReject::JointCount);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_joints()->set_joints(2, NAN); })),
            EgmReject::NonFinite);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_externaljoints()->set_joints(0, INFINITY); })),
            EgmReject::NonFinite);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_cartesian()->mutable_pos()->set_y(NAN); })),
            EgmReject::NonFinite);
  EXPECT_EQ(
      rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_cartesian()->mutable_orient()->set_u3(NAN); })),
      EgmReject::NonFinite);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_testsignals()->set_signals(0, NAN); })), EgmReject::NonFinite);
  // Times a ros::Time cannot hold (it threw in the bridge's receiver thread).
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_time()->set_usec(1000000); })),
            EgmReject::BadTime);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_time()->set_usec(~0ull); })),
            EgmReject::BadTime);
  EXPECT_EQ(rejectionOf(with([](auto& c) { c.mutable_feedback()->mutable_time()->set_sec(1ull << 32); })),
            EgmReject::BadTime);
  // The largest valid time is accepted.
  const auto edge = laam::parseEgmRobot(with([](auto& c) {
    c.mutable_feedback()->mutable_time()->set_sec(0xffffffffull);
    c.mutable_feedback()->mutable_time()->set_usec(999999);
  }));
  EXPECT_EQ(edge.clock_sec, 0xffffffffull);
  EXPECT_EQ(edge.clock_usec, 999999u);
}

TEST(EgmReceiver, CountsEveryBadDatagramAndKeepsReceiving) {
  EgmReceiver receiver(0, "127.0.0.1");
  abb::egm::EgmRobot bad_time, nan, seven;
  ASSERT_TRUE(bad_time.ParseFromString(robotMessage(1, 0.0, 0.0)));
  nan = seven = bad_time;
  bad_time.mutable_feedback()->mutable_time()->set_usec(5000000);
  nan.mutable_feedback()->mutable_joints()->set_joints(0, NAN);
  seven.mutable_feedback()->mutable_joints()->add_joints(0.0);
  sendTo(receiver.port(), "");
  sendTo(receiver.port(), bad_time.SerializeAsString());
  sendTo(receiver.port(), nan.SerializeAsString());
  sendTo(receiver.port(), seven.SerializeAsString());
  sendTo(receiver.port(), robotMessage(9, 0.0, 0.0));
  const auto s = receiver.receive(1.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->seqno, 9u);
  const auto& n = receiver.rejectCounts();
  EXPECT_EQ(n.malformed, 1u);
  EXPECT_EQ(n.bad_time, 1u);
  EXPECT_EQ(n.non_finite, 1u);
  EXPECT_EQ(n.joint_count, 1u);
  EXPECT_EQ(n.foreign_sender, 0u);
  EXPECT_EQ(receiver.invalidCount(), 4u);
}

TEST(EgmReceiver, DropsASpoofedStreamFromAnotherPortWithoutCountingItAlive) {
  const Sender controller, spoofer;
  EgmReceiver receiver(0, "127.0.0.1", {"127.0.0.1", controller.port});
  // A valid stream from the wrong port: dropped, and the stream still counts as lost.
  for (unsigned i = 0; i < 5; ++i) spoofer.send(receiver.port(), robotMessage(100 + i, 0.0, 0.0));
  EXPECT_FALSE(receiver.receive(0.2).has_value());
  EXPECT_FALSE(receiver.streamAlive(10.0));
  EXPECT_GE(receiver.rejectCounts().foreign_sender, 1u);
  EXPECT_NE(receiver.lastError().find("not the controller"), std::string::npos) << receiver.lastError();
  // The controller's own datagrams still come through between the spoofed ones (in order: by
  // the time seqno 7 is returned, all six spoofed ones have been read).
  spoofer.send(receiver.port(), robotMessage(200, 0.0, 0.0));
  controller.send(receiver.port(), robotMessage(7, 0.0, 0.0));
  const auto s = receiver.receive(1.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->seqno, 7u);
  EXPECT_TRUE(receiver.streamAlive(10.0));
  EXPECT_EQ(receiver.rejectCounts().foreign_sender, 6u);
}

TEST(EgmReceiver, DropsASpoofedStreamFromAnotherAddress) {
  // 127.0.0.2 is the controller; the datagrams come from 127.0.0.1.
  EgmReceiver receiver(0, "127.0.0.1", {"127.0.0.2", 0});
  sendTo(receiver.port(), robotMessage(1, 0.0, 0.0));
  EXPECT_FALSE(receiver.receive(0.2).has_value());
  EXPECT_EQ(receiver.rejectCounts().foreign_sender, 1u);
  EXPECT_FALSE(receiver.streamAlive(10.0));
}
