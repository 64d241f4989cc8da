// A tiny stand-in for an IRC5's RWS 1.0 HTTP side, for the bridge's unit tests: cpp-httplib on
// 127.0.0.1 (ephemeral port) with a real digest challenge (realm validusers@robapi.abb, MD5,
// qop=auth, checked against the user's password by the emulator's digest code,
// include/laam_correction/emulator/digest_auth.hpp), session cookies -http-session- and ABBCX, and a record of every
// request. What each resource answers is up to the test (`handler`).
#pragma once

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "laam_correction/emulator/digest_auth.hpp"

namespace laam_test {

struct RecordedRequest {
  std::string method;
  std::string target;  // path and query as sent
  std::string body;
  std::string content_type;
  std::string authorization;
  std::string cookie;
  bool authenticated = false;  // passed digest or session cookie
};

class FakeRwsServer {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

  // port 0: an ephemeral port (see port()).
  explicit FakeRwsServer(std::string user = "Default User", std::string password = "robotics", int port = 0)
      : user_(std::move(user)), password_(std::move(password)) {
    auto route = [this](const httplib::Request& req, httplib::Response& res) { serve(req, res); };
    server_.Get(".*", route);
    server_.Post(".*", route);
    server_.Put(".*", route);
    server_.Delete(".*", route);
    if (port == 0) {
      port_ = server_.bind_to_any_port("127.0.0.1");
    } else {
      if (!server_.bind_to_port("127.0.0.1", port))
        throw std::runtime_error("fake RWS server: cannot bind 127.0.0.1:" + std::to_string(port));
      port_ = port;
    }
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // bind_to_any_port already listens: early connections wait in the backlog.
    while (!server_.is_running()) std::this_thread::yield();
  }
  ~FakeRwsServer() { stop(); }

  void stop() {
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }

  int port() const { return port_; }
  void setHandler(Handler handler) {
    std::lock_guard<std::mutex> lock(mutex_);
    handler_ = std::move(handler);
  }
  std::vector<RecordedRequest> requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
  }
  // Authenticated requests only (the 401 round trips of the handshake left out).
  std::vector<RecordedRequest> served() const {
    std::vector<RecordedRequest> out;
    for (const auto& r : requests())
      if (r.authenticated) out.push_back(r);
    return out;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    requests_.clear();
  }
  static constexpr const char* kRealm = laam::emu::kRwsRealm;
  // A controller restart: new nonce and session ids, old sessions are no longer valid.
  void restartSession() {
    std::lock_guard<std::mutex> lock(mutex_);
    nonce_ = "77aa55cc33ee";
    session_ = "DEF456";
    abbcx_ = "123123";
  }

 private:
  bool digestValid(const httplib::Request& req, const std::string& nonce) const {
    const laam::emu::DigestCheck check =
        laam::emu::checkDigest(req.get_header_value("Authorization"), req.method, user_, password_);
    return check.valid && check.nonce == nonce && check.uri == req.target;
  }

  bool sessionValid(const httplib::Request& req, const std::string& session, const std::string& abbcx) const {
    const std::string cookie = req.get_header_value("Cookie");
    return cookie.find("-http-session-=" + session) != std::string::npos &&
           cookie.find("ABBCX=" + abbcx) != std::string::npos;
  }

  void serve(const httplib::Request& req, httplib::Response& res) {
    RecordedRequest r;
    r.method = req.method;
    r.target = req.target;
    r.body = req.body;
    r.content_type = req.get_header_value("Content-Type");
    r.authorization = req.get_header_value("Authorization");
    r.cookie = req.get_header_value("Cookie");
    std::string nonce, session, abbcx;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      nonce = nonce_;
      session = session_;
      abbcx = abbcx_;
    }
    const bool by_session = sessionValid(req, session, abbcx);
    const bool by_digest = !by_session && digestValid(req, nonce);
    r.authenticated = by_session || by_digest;
    Handler handler;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      requests_.push_back(r);
      handler = handler_;
    }
    if (!r.authenticated) {
      res.status = 401;
      res.set_header("WWW-Authenticate", laam::emu::digestChallenge(nonce, "799d5"));
      res.set_content("<html><body>401 Unauthorized</body></html>", "text/html");
      return;
    }
    if (by_digest) {
      res.set_header("Set-Cookie", std::string("-http-session-=") + session + "; Path=/; httponly");
      res.headers.emplace("Set-Cookie", std::string("ABBCX=") + abbcx + "; Path=/; httponly");
    }
    res.status = 200;
    if (handler) handler(req, res);
  }

  std::string user_, password_;
  std::string nonce_ = "4f2a9d1c0b7e", session_ = "ABC123", abbcx_ = "987654";
  httplib::Server server_;
  int port_ = -1;
  std::thread thread_;
  mutable std::mutex mutex_;
  Handler handler_;
  std::vector<RecordedRequest> requests_;
};

// A controller that answers every request with the same raw bytes and then closes the
// connection: replies no HTTP library would send (a body cut short of its Content-Length, no
// status line, garbage). 127.0.0.1, a port from the OS.
class RawReplyServer {
 public:
  explicit RawReplyServer(std::string reply) : reply_(std::move(reply)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || ::listen(fd_, 8) != 0)
      throw std::runtime_error("raw reply server: cannot listen on 127.0.0.1");
    socklen_t len = sizeof(a);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~RawReplyServer() {
    stop_ = true;
    ::shutdown(fd_, SHUT_RDWR);
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
  }
  int port() const { return port_; }
  int served() const { return served_; }

 private:
  void run() {
    while (!stop_) {
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c < 0) return;
      std::string request;
      char buffer[4096];
      while (request.find("\r\n\r\n") == std::string::npos) {
        const ssize_t n = ::recv(c, buffer, sizeof(buffer), 0);
        if (n <= 0) break;
        request.append(buffer, static_cast<std::size_t>(n));
      }
      ::send(c, reply_.data(), reply_.size(), MSG_NOSIGNAL);
      ++served_;
      ::close(c);
    }
  }

  std::string reply_;
  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> served_{0};
  std::thread thread_;
};

}  // namespace laam_test
