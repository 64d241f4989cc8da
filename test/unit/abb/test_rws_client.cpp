// RwsClient against an in-test RWS 1.0 fake (digest challenge, cookies, recorded requests), and
// against replies no controller should send: lost, delayed, truncated, 10 MB, wrong content.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "fake_rws_server.hpp"
#include "laam_correction/abb/rws_client.hpp"

using laam::RwsClient;
using laam::RwsError;
using laam::RwsOptions;
using laam_test::FakeRwsServer;

namespace {

RwsOptions optionsFor(const FakeRwsServer& server) {
  RwsOptions o;
  o.port = server.port();
  o.request_timeout = 2.0;
  return o;
}

// What an IRC5 answers to a GET with ?json=1 (RWS 1.0 layout).
std::string jsonState(const std::string& type, const std::string& field, const std::string& value) {
  return R"({"_links":{"base":{"href":"http://127.0.0.1/rw/"}},"_embedded":{"_state":[{"_type":")" + type +
         R"(","_title":"x",")" + field + R"(":")" + value + R"("}]}})";
}

}  // namespace

TEST(RwsClient, DigestHandshakeThenSessionCookies) {
  FakeRwsServer server;
  server.setHandler([](const httplib::Request&, httplib::Response& res) {
    res.set_content(jsonState("pnl-ctrlstate", "ctrlstate", "motoron"), "application/json");
  });
  RwsClient client(optionsFor(server));
  EXPECT_EQ(client.controllerState(), "motoron");
  EXPECT_EQ(client.controllerState(), "motoron");
  const auto all = server.requests();
  ASSERT_GE(all.size(), 3u);
  EXPECT_FALSE(all[0].authenticated);  // challenge first
  EXPECT_EQ(all[0].target, "/rw/panel/ctrlstate?json=1");
  EXPECT_TRUE(all[1].authenticated);
  EXPECT_EQ(all[1].authorization.rfind("Digest ", 0), 0u);
  EXPECT_NE(all[1].authorization.find("username=\"Default User\""), std::string::npos);
  // The second read rides on the session: both cookies are sent back.
  EXPECT_TRUE(all.back().authenticated);
  EXPECT_NE(all.back().cookie.find("-http-session-=ABC123"), std::string::npos);
  EXPECT_NE(all.back().cookie.find("ABBCX=987654"), std::string::npos);
}

TEST(RwsClient, NewSessionAfterControllerRestart) {
  FakeRwsServer server;
  server.setHandler([](const httplib::Request&, httplib::Response& res) {
    res.set_content(jsonState("pnl-opmode", "opmode", "AUTO"), "application/json");
  });
  RwsClient client(optionsFor(server));
  EXPECT_EQ(client.operationMode(), "AUTO");
  server.restartSession();  // old cookies and nonce are void now
  server.clear();
  EXPECT_EQ(client.operationMode(), "AUTO");
  EXPECT_EQ(client.operationMode(), "AUTO");
  const auto s = server.served();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NE(s[0].authorization.find("nonce=\"77aa55cc33ee\""), std::string::npos) << s[0].authorization;
  EXPECT_NE(s[1].cookie.find("-http-session-=DEF456"), std::string::npos) << s[1].cookie;
  EXPECT_EQ(s[1].cookie.find("ABC123"), std::string::npos) << s[1].cookie;
}

TEST(RwsClient, WrongPasswordIs401WithStatus) {
  FakeRwsServer server("Default User", "robotics");
  RwsOptions o = optionsFor(server);
  o.password = "wrong";
  RwsClient client(o);
  try {
    client.controllerState();
    FAIL() << "no error";
  } catch (const RwsError& e) {
    EXPECT_EQ(e.httpStatus(), 401);
    EXPECT_FALSE(e.connectionLost());
    EXPECT_NE(std::string(e.what()).find("/rw/panel/ctrlstate"), std::string::npos);
  }
}

TEST(RwsClient, ProgramLifecycleRequestsAreRws10) {
  FakeRwsServer server;
  server.setHandler(
      [](const httplib::Request& req, httplib::Response& res) { res.status = req.method == "PUT" ? 201 : 204; });
  RwsClient client(optionsFor(server));
  const std::string module = "MODULE LAAM_PRINT\nENDMODULE\n";
  client.uploadFile("LAAM_PRINT.mod", module);
  client.requestMastership();
  client.loadModule("LAAM_PRINT.mod", true);
  client.resetProgramPointer();
  client.releaseMastership();
  client.start();
  client.stop();
  client.setDigitalSignal("doLaserOn", false);
  client.requestMastership();
  client.unloadModule("LAAM_PRINT");
  client.releaseMastership();
  client.deleteFile("LAAM_PRINT.mod");

  const auto s = server.served();
  ASSERT_EQ(s.size(), 12u);
  EXPECT_EQ(s[0].method, "PUT");
  EXPECT_EQ(s[0].target, "/fileservice/$HOME/LAAM_PRINT.mod");
  EXPECT_EQ(s[0].body, module);
  EXPECT_EQ(s[0].content_type, "text/plain");
  EXPECT_EQ(s[1].target, "/rw/mastership/rapid?action=request");
  EXPECT_EQ(s[1].method, "POST");
  EXPECT_EQ(s[2].target, "/rw/rapid/tasks/T_ROB1?action=loadmod");
  EXPECT_EQ(s[2].body, "modulepath=$HOME/LAAM_PRINT.mod&replace=true");
  EXPECT_EQ(s[2].content_type, "application/x-www-form-urlencoded");
  EXPECT_EQ(s[3].target, "/rw/rapid/execution?action=resetpp");
  EXPECT_EQ(s[4].target, "/rw/mastership/rapid?action=release");
  EXPECT_EQ(s[5].target, "/rw/rapid/execution?action=start");
  EXPECT_EQ(s[5].body,
            "regain=continue&execmode=continue&cycle=once&condition=none&stopatbp=disabled"
            "&alltaskbytsp=false");
  EXPECT_EQ(s[6].target, "/rw/rapid/execution?action=stop");
  EXPECT_EQ(s[6].body.rfind("stopmode=stop", 0), 0u);
  EXPECT_EQ(s[7].target, "/rw/iosystem/signals/doLaserOn?action=set");
  EXPECT_EQ(s[7].body, "lvalue=0");
  EXPECT_EQ(s[9].target, "/rw/rapid/tasks/T_ROB1?action=unloadmod");
  EXPECT_EQ(s[9].body, "module=LAAM_PRINT");
  EXPECT_EQ(s[11].method, "DELETE");
  EXPECT_EQ(s[11].target, "/fileservice/$HOME/LAAM_PRINT.mod");
}

TEST(RwsClient, MastershipFallsBackToAllDomainsOn404) {
  FakeRwsServer server;
  server.setHandler([](const httplib::Request& req, httplib::Response& res) {
    res.status = req.path == "/rw/mastership" ? 204 : 404;
  });
  RwsClient client(optionsFor(server));
  client.requestMastership();
  client.releaseMastership();
  const auto s = server.served();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].target, "/rw/mastership/rapid?action=request");
  EXPECT_EQ(s[1].target, "/rw/mastership?action=request");
  EXPECT_EQ(s[2].target, "/rw/mastership?action=release");  // remembered
}

TEST(RwsClient, ReadsJsonAndXhtmlReplies) {
  FakeRwsServer server;
  bool xhtml = false;
  server.setHandler([&xhtml](const httplib::Request& req, httplib::Response& res) {
    if (req.path == "/rw/rapid/execution") {
      if (xhtml)
        res.set_content(
            "<html><body><div class=\"state\"><ul><li class=\"rap-execution\" title=\"execution\">"
            "<span class=\"ctrlexecstate\">stopped</span><span class=\"cycle\">once</span>"
            "</li></ul></div></body></html>",
            "application/xhtml+xml");
      else
        res.set_content(jsonState("rap-execution", "ctrlexecstate", "running"), "application/json");
    } else if (req.path == "/rw/iosystem/signals/doLaserOn") {
      res.set_content(jsonState("ios-signal-li", "lvalue", "1"), "application/json");
    } else if (req.path == "/rw/iosystem/signals/doScanTrigger") {
      res.set_content(jsonState("ios-signal-li", "lvalue", "0"), "application/json");
    } else if (req.path == "/rw/panel/opmode") {
      res.set_content(jsonState("pnl-opmode", "opmode", "AUTO"), "application/json");
    } else {
      res.status = 404;
    }
  });
  RwsClient client(optionsFor(server));
  EXPECT_EQ(client.executionState(), "running");
  xhtml = true;
  EXPECT_EQ(client.executionState(), "stopped");
  EXPECT_TRUE(client.digitalSignal("doLaserOn"));
  EXPECT_FALSE(client.digitalSignal("doScanTrigger"));
  EXPECT_EQ(client.operationMode(), "AUTO");
  EXPECT_THROW(client.controllerState(), RwsError);  // 404
}

TEST(RwsClient, ErrorCarriesStatusAndControllerText) {
  FakeRwsServer server;
  server.setHandler([](const httplib::Request& req, httplib::Response& res) {
    if (req.path == "/rw/rapid/tasks/T_ROB1") {
      res.status = 400;
      res.set_content(R"({"_links":{},"status":{"code":-1073445879,"msg":"Syntax error line 12"}})",
                      "application/json");
    } else {
      res.status = 403;
      res.set_content(
          "<html><body><div class=\"status\"><span class=\"code\">-1073445865</span>"
          "<span class=\"msg\">Mastership is held by another client</span></div></body></html>",
          "application/xhtml+xml");
    }
  });
  RwsClient client(optionsFor(server));
  try {
    client.loadModule("LAAM_PRINT.mod");
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_EQ(e.httpStatus(), 400);
    EXPECT_NE(e.detail().find("Syntax error line 12"), std::string::npos) << e.detail();
  }
  try {
    client.requestMastership();
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_EQ(e.httpStatus(), 403);
    EXPECT_NE(e.detail().find("Mastership is held by another client"), std::string::npos);
    EXPECT_NE(e.detail().find("-1073445865"), std::string::npos);
  }
}

TEST(RwsClient, EventLogParsed) {
  FakeRwsServer server;
  server.setHandler([](const httplib::Request& req, httplib::Response& res) {
    if (req.path != "/rw/elog/0") return;  // the logout at destruction
    EXPECT_EQ(req.get_param_value("lang"), "en");
    res.set_content(R"({"_embedded":{"_state":[)"
                    R"({"_type":"elog-message-li","_title":"/rw/elog/0/12","msgtype":"3","code":"40192",)"
                    R"("tstamp":"2026-12-12 T 23:00:00","title":"Load error","desc":"line 7: unknown"},)"
                    R"({"_type":"elog-message-li","_title":"/rw/elog/0/11","msgtype":"1","code":"10002",)"
                    R"("tstamp":"2026-12-12 T 22:59:00","title":"Program pointer reset","desc":""}]}})",
                    "application/json");
  });
  RwsClient client(optionsFor(server));
  const auto log = client.eventLog(0);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].sequence, 12);
  EXPECT_EQ(log[0].msgtype, "3");
  EXPECT_EQ(log[0].code, "40192");
  EXPECT_EQ(log[0].title, "Load error");
  EXPECT_EQ(log[0].description, "line 7: unknown");
  EXPECT_EQ(log[1].sequence, 11);
}

TEST(RwsClient, LostConnectionAndTimeoutAreStatusZero) {
  int port = 0;
  {
    FakeRwsServer server;
    port = server.port();
  }  // closed: nobody listens on the port any more
  RwsOptions o;
  o.port = port;
  o.connect_timeout = 0.5;
  o.request_timeout = 0.5;
  RwsClient refused(o);
  try {
    refused.executionState();
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_TRUE(e.connectionLost());
  }

  FakeRwsServer slow;
  slow.setHandler([](const httplib::Request&, httplib::Response& res) {
    std::this_thread::sleep_for(std::chrono::milliseconds(3000));
    res.set_content(jsonState("rap-execution", "ctrlexecstate", "running"), "application/json");
  });
  o.port = slow.port();
  RwsClient client(o);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    client.executionState();
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_TRUE(e.connectionLost());
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(2500));
}

TEST(RwsClient, RejectsUnsafeNamesBeforeSending) {
  FakeRwsServer server;
  RwsClient client(optionsFor(server));
  EXPECT_THROW(client.uploadFile("../etc/x.mod", "x"), std::invalid_argument);
  EXPECT_THROW(client.setDigitalSignal("do Laser", true), std::invalid_argument);
  EXPECT_THROW(client.unloadModule("A&B"), std::invalid_argument);
  EXPECT_TRUE(server.requests().empty());
}

// The password: a file's first line, else the environment, else ABB's default; a bad file is an
// error that names the file and never shows the content.
TEST(RwsPassword, FileThenEnvironmentThenDefault) {
  char dir_template[] = "/tmp/laam_rws_password_XXXXXX";
  ASSERT_NE(::mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string file = dir + "/password";
  {
    std::ofstream f(file);
    f << "s3cret-pw\r\nsecond line\n";
  }
  ::unsetenv("LAAM_TEST_RWS_PW");
  EXPECT_EQ(laam::loadRwsPassword(file, "LAAM_TEST_RWS_PW"), "s3cret-pw");
  EXPECT_EQ(laam::loadRwsPassword("", "LAAM_TEST_RWS_PW"), "robotics");
  ::setenv("LAAM_TEST_RWS_PW", "from-env", 1);
  EXPECT_EQ(laam::loadRwsPassword("", "LAAM_TEST_RWS_PW"), "from-env");
  EXPECT_EQ(laam::loadRwsPassword(file, "LAAM_TEST_RWS_PW"), "s3cret-pw");  // the file wins
  ::unsetenv("LAAM_TEST_RWS_PW");
  for (const std::string bad : {dir + "/missing", dir, std::string("/dev/zero")}) {
    try {
      laam::loadRwsPassword(bad, "LAAM_TEST_RWS_PW");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  {
    std::ofstream f(file);
    f << std::string(5000, 'x');
  }
  try {
    laam::loadRwsPassword(file, "LAAM_TEST_RWS_PW");
    ADD_FAILURE() << "accepted a 5000-byte file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).find("xxxx"), std::string::npos) << "content in the message";
  }
  ::unlink(file.c_str());
  ::rmdir(dir.c_str());
}

using laam_test::RawReplyServer;

// Every bad reply is an RwsError (the runner's safe stop handles those), never a crash or hang.
TEST(RwsClient, TruncatedReplyIsAClearError) {
  RawReplyServer server(
      "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 500\r\n\r\n"
      R"({"_embedded":{"_state":[{"ctrlexecstate":"run)");
  RwsOptions o;
  o.port = server.port();
  o.request_timeout = 30.0;  // the cut is seen when the peer closes, not by the timeout
  RwsClient client(o);
  try {
    client.executionState();
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_TRUE(e.connectionLost()) << e.what();
  }
}

TEST(RwsClient, GarbageInsteadOfHttpIsAClearError) {
  RawReplyServer server("\x16\x03\x01 this is not HTTP at all\r\n\r\n");
  RwsOptions o;
  o.port = server.port();
  RwsClient client(o);
  EXPECT_THROW(client.executionState(), RwsError);
}

TEST(RwsClient, TenMegabyteReplyIsCutOffWithAClearError) {
  FakeRwsServer server;
  const std::string huge(10u << 20, 'x');
  server.setHandler([&huge](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"_embedded\":{\"_state\":[{\"ctrlexecstate\":\"" + huge + "\"}]}}", "application/json");
  });
  RwsClient client(optionsFor(server));
  try {
    client.executionState();
    FAIL();
  } catch (const RwsError& e) {
    EXPECT_NE(std::string(e.what()).find("reply longer than 1048576 bytes"), std::string::npos) << e.what();
  }
  // The next reply of normal size goes through again.
  server.setHandler([](const httplib::Request&, httplib::Response& res) {
    res.set_content(jsonState("rap-execution", "ctrlexecstate", "running"), "application/json");
  });
  EXPECT_EQ(client.executionState(), "running");
}

TEST(RwsClient, WrongContentIsAClearError) {
  FakeRwsServer server;
  std::string body, type = "application/json";
  server.setHandler([&](const httplib::Request& req, httplib::Response& res) {
    if (req.path != "/logout") res.set_content(body, type);
  });
  RwsClient client(optionsFor(server));
  auto failsWith = [&](const std::string& reply, const std::string& text) {
    body = reply;
    try {
      client.digitalSignal("doLaserOn");
      ADD_FAILURE() << "accepted: " << reply.substr(0, 80);
    } catch (const RwsError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  failsWith(jsonState("ios-signal-li", "lvalue", "banana"), "is not a digital value");
  failsWith(jsonState("ios-signal-li", "other", "1"), "reply has no 'lvalue' field");
  failsWith(R"({"_embedded":{"_state":"not a list"}})", "no 'lvalue'");
  failsWith(R"({"_embedded":{"_state":[{"lvalue":{"nested":[1,2]}}]}})", "no 'lvalue'");
  failsWith(R"([1,2,3])", "no 'lvalue'");
  // Nesting deep enough to overflow a recursive parser or dump().
  failsWith(std::string(200000, '[') + std::string(200000, ']'), "no 'lvalue'");
  failsWith(R"({"_embedded":{"_state":[{"lvalue":)" + std::string(200000, '[') + std::string(200000, ']') + "}]}}",
            "no 'lvalue'");
  type = "application/xhtml+xml";
  failsWith("<html><body>Service unavailable</body></html>", "no 'lvalue'");
  failsWith("<span class=\"lvalue\"", "no 'lvalue'");  // cut inside the tag
  // A value of 900 kB without markup (within the bound): no regex to overflow the stack.
  failsWith("<span class=\"lvalue\">" + std::string(900000, '1') + "</span>", "is not a digital value");
  body = "<span class=\"lvalue\">1</span>";
  EXPECT_TRUE(client.digitalSignal("doLaserOn"));
}

TEST(RwsClient, ErrorTextOfAHugeXhtmlReplyIsBounded) {
  const std::string text = RwsClient::errorText("<html>" + std::string(500000, 'e') + "</html>");
  EXPECT_LE(text.size(), 210u);
  EXPECT_EQ(RwsClient::errorText("<span class=\"msg\">" + std::string(500000, 'm') + "</span>").size(), 500000u);
}
