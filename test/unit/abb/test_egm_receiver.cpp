// EGM receiver: EgmRobot datagrams over loopback UDP, degrees -> radians, lost stream.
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
}
