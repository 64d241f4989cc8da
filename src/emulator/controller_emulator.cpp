// IRC5 emulator: RWS 1.0 resources, digest authentication, sessions, mastership, event log,
// RAPID execution on a controller clock, EGM stream. See controller_emulator.hpp.
#include "laam_correction/emulator/controller_emulator.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <netdb.h>
#include <netinet/in.h>
#include <openssl/evp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include <egm.pb.h>

namespace laam {
namespace emu {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr const char* kRealm = "validusers@robapi.abb";

std::string md5Hex(const std::string& s) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(s.data(), s.size(), digest, &len, EVP_md5(), nullptr);
  std::ostringstream out;
  for (unsigned int i = 0; i < len; ++i) out << std::hex << std::setw(2) << std::setfill('0') << int(digest[i]);
  return out.str();
}

std::string xmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// One <li> / JSON _state entry of an RWS reply.
struct Item {
  std::string type, title;
  std::vector<std::pair<std::string, std::string>> fields;
};

// RWS 1.0 representation: XHTML by default, JSON with ?json=1.
void reply(httplib::Response& res, bool json, const std::string& base, const std::vector<Item>& items, int status = 200) {
  res.status = status;
  if (json) {
    nlohmann::json j;
    j["_links"]["base"]["href"] = base;
    nlohmann::json state = nlohmann::json::array();
    for (const auto& it : items) {
      nlohmann::json e;
      e["_type"] = it.type;
      e["_title"] = it.title;
      for (const auto& [k, v] : it.fields) e[k] = v;
      state.push_back(e);
    }
    j["_embedded"]["_state"] = state;
    res.set_content(j.dump(), "application/json");
    return;
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<html xmlns=\"http://www.w3.org/1999/xhtml\">\n<head><title>Robot Web Services</title><base href=\""
    << xmlEscape(base) << "\"/></head>\n<body>\n<div class=\"state\">\n<ul>\n";
  for (const auto& it : items) {
    x << "<li class=\"" << xmlEscape(it.type) << "\" title=\"" << xmlEscape(it.title) << "\">";
    for (const auto& [k, v] : it.fields) x << "<span class=\"" << xmlEscape(k) << "\">" << xmlEscape(v) << "</span>";
    x << "</li>\n";
  }
  x << "</ul>\n</div>\n</body>\n</html>\n";
  res.set_content(x.str(), "application/xhtml+xml");
}

// Error reply with the controller's status block (code + msg), as RWS sends it.
void replyError(httplib::Response& res, bool json, int status, long code, const std::string& msg) {
  res.status = status;
  if (json) {
    nlohmann::json j;
    j["status"]["code"] = code;
    j["status"]["msg"] = msg;
    res.set_content(j.dump(), "application/json");
    return;
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<html xmlns=\"http://www.w3.org/1999/xhtml\">\n<head><title>Robot Web Services</title></head>\n<body>\n"
    << "<div class=\"status\"><span class=\"code\">" << code << "</span><span class=\"msg\">" << xmlEscape(msg)
    << "</span></div>\n</body>\n</html>\n";
  res.set_content(x.str(), "application/xhtml+xml");
}

std::string fmt(double v, int decimals = 2) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

std::map<std::string, std::string> parseDigest(const std::string& header) {
  std::map<std::string, std::string> out;
  static const std::regex re(R"re((\w+)=("([^"]*)"|[^,\s]*))re");
  for (auto it = std::sregex_iterator(header.begin(), header.end(), re); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out[m[1].str()] = m[3].matched ? m[3].str() : m[2].str();
  }
  return out;
}

std::string cookieValue(const std::string& cookies, const std::string& name) {
  std::size_t pos = 0;
  while (pos < cookies.size()) {
    std::size_t end = cookies.find(';', pos);
    if (end == std::string::npos) end = cookies.size();
    std::string kv = cookies.substr(pos, end - pos);
    const auto first = kv.find_first_not_of(' ');
    kv = first == std::string::npos ? "" : kv.substr(first);
    const auto eq = kv.find('=');
    if (eq != std::string::npos && kv.substr(0, eq) == name) return kv.substr(eq + 1);
    pos = end + 1;
  }
  return "";
}

// Codes in the controller's return-code style (negative 32-bit values), used in error bodies.
constexpr long kErrGeneric = -1073445879;
constexpr long kErrMastership = -1073445865;
constexpr long kErrNotFound = -1073442816;

}  // namespace

ControllerEmulator::ControllerEmulator(EmulatorOptions options)
    : options_(std::move(options)), program_(options_.signals), task_(options_.motion, options_.signals) {
  ctrlstate_ = options_.motors_on ? "motoron" : "motoroff";
  rng_state_ = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) | 1u;
  task_.on_error = [this](int line, const std::string& module, const std::string& reason) {
    // Motion errors carry ABB's number ("50050 Position outside reach ..."); others are RAPID 40xxx.
    int code = 40020;
    if (reason.size() > 6 && std::isdigit(static_cast<unsigned char>(reason[0])) && reason[5] == ' ') code = std::stoi(reason.substr(0, 5));
    log(3, code, code / 10000 == 5 ? "Motion error" : "Execution error", module + " line " + std::to_string(line) + ": " + reason);
  };
  task_.on_io = [this](const rapid::IoEvent& e) {
    io_events_.push_back(e);
    if (io_events_.size() > 100000) io_events_.erase(io_events_.begin());
  };
  task_.on_program_end = [this] {
    program_ended_ = true;
    log(1, 10125, "Program stopped", "Task " + options_.task + ": the program has reached the end of main (cycle once).");
  };
}

ControllerEmulator::~ControllerEmulator() { stop(); }

double ControllerEmulator::controllerTime() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return time_;
}

std::vector<ElogMessage> ControllerEmulator::eventLog() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return elog_;
}

int ControllerEmulator::output(const std::string& signal) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return task_.output(signal);
}

std::vector<rapid::IoEvent> ControllerEmulator::ioEvents() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return io_events_;
}

std::string ControllerEmulator::timestamp() const {
  const double t = epoch_ + time_;
  const std::time_t secs = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d T %H:%M:%S", &tm);
  return buf;
}

void ControllerEmulator::log(int msgtype, int code, const std::string& title, const std::string& description) {
  ElogMessage m;
  m.sequence = ++elog_seq_;
  m.msgtype = msgtype;
  m.code = code;
  m.title = title;
  m.description = description;
  m.timestamp = timestamp();
  elog_.push_back(m);
  if (elog_.size() > 1000) elog_.erase(elog_.begin());  // the IRC5 keeps a bounded log too
}

int ControllerEmulator::start() {
  if (running_) return port_;
  if (options_.time_scale <= 0) throw std::runtime_error("time scale must be > 0");
  if (options_.egm_rate <= 0 || options_.egm_rate > 250.0) throw std::runtime_error("EGM rate must be in (0, 250] Hz");
  epoch_ = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  server_ = std::make_unique<httplib::Server>();
  auto bindHandler = [this](const char* method) {
    return [this, method](const httplib::Request& req, httplib::Response& res) { handle(req, res, method); };
  };
  server_->Get(".*", bindHandler("GET"));
  server_->Post(".*", bindHandler("POST"));
  server_->Put(".*", bindHandler("PUT"));
  server_->Delete(".*", bindHandler("DELETE"));
  server_->set_keep_alive_max_count(1000);
  server_->set_tcp_nodelay(true);  // no Nagle delay on kept-alive replies (~45 ms each otherwise)
  if (options_.port == 0) {
    port_ = server_->bind_to_any_port(options_.bind_address);
  } else {
    port_ = server_->bind_to_port(options_.bind_address, options_.port) ? options_.port : -1;
  }
  if (port_ <= 0) throw std::runtime_error("cannot bind " + options_.bind_address + ":" + std::to_string(options_.port));
  if (options_.egm_port > 0) {
    egm_socket_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (egm_socket_ < 0) throw std::runtime_error("cannot open the EGM UDP socket");
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    log(1, 10010, ctrlstate_ == "motoron" ? "Motors ON state" : "Motors OFF state", "Controller emulator started (RWS 1.0, EGM).");
  }
  running_ = true;
  server_thread_ = std::thread([this] { server_->listen_after_bind(); });
  clock_thread_ = std::thread([this] { clockLoop(); });
  // Accept connections before returning (clients may connect right away).
  for (int i = 0; i < 2000 && !server_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return port_;
}

void ControllerEmulator::stop() {
  if (!running_.exchange(false)) return;
  if (server_) server_->stop();
  if (server_thread_.joinable()) server_thread_.join();
  if (clock_thread_.joinable()) clock_thread_.join();
  if (egm_socket_ >= 0) ::close(egm_socket_);
  egm_socket_ = -1;
}

void ControllerEmulator::clockLoop() {
  using clock = std::chrono::steady_clock;
  const double step = 0.004;  // s controller time, the IRC5's motion cycle
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(step / options_.time_scale));
  auto next = clock::now();
  while (running_) {
    next += period;
    std::this_thread::sleep_until(next);
    int steps = 0;
    // Catch up if the machine was busy (bounded so a stall does not freeze the server).
    while (clock::now() >= next - period && steps < 50 && running_) {
      tick();
      ++steps;
      if (clock::now() < next) break;
      next += period;
    }
    if (clock::now() - next > std::chrono::milliseconds(200)) next = clock::now();
  }
}

void ControllerEmulator::tick() {
  bool drop_now = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_.step(0.004);
    time_ += 0.004;
    if (options_.estop_at >= 0 && time_ >= options_.estop_at && ctrlstate_ != "emergencystop") {
      task_.emergencyStop();
      ctrlstate_ = "emergencystop";
      log(3, 10013, "Emergency stop state", "The emergency stop circuit has been opened (emulator fault option --estop-at).");
    }
    if (options_.drop_connection_after >= 0 && time_ >= options_.drop_connection_after && !dropped_) {
      dropped_ = true;
      drop_now = true;
      log(2, 71000, "Connection dropped", "Emulator fault option --drop-connection-after: HTTP and EGM silent.");
    }
    if (!dropped_ && egm_socket_ >= 0 && time_ + 1e-9 >= next_egm_) {
      next_egm_ += 1.0 / options_.egm_rate;
      sendEgm();
    }
  }
  if (drop_now && server_) server_->stop();  // outside the lock: handlers may be waiting on it
}

void ControllerEmulator::sendEgm() {
  abb::egm::EgmRobot msg;
  auto* h = msg.mutable_header();
  h->set_seqno(egm_seq_++);
  h->set_tm(static_cast<std::uint32_t>(std::llround(time_ * 1000.0)));
  h->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
  const double t = epoch_ + time_;
  const auto sec = static_cast<std::uint64_t>(t);
  const auto usec = static_cast<std::uint64_t>(std::llround((t - static_cast<double>(sec)) * 1e6)) % 1000000u;
  // ABB's flange frame (tool0, z = flange normal) in the robot base, mm.
  const Eigen::Isometry3d flange = task_.flangePose() * rapidTool0InUrdfTool0();
  auto fill = [&](auto* part) {
    auto* j = part->mutable_joints();
    for (double q : task_.joints()) j->add_joints(q * kRadToDeg);
    auto* e = part->mutable_externaljoints();
    for (double q : task_.positionerJoints()) e->add_joints(q * kRadToDeg);
    auto* c = part->mutable_cartesian();
    const Eigen::Vector3d p = flange.translation() * 1000.0;
    c->mutable_pos()->set_x(p.x());
    c->mutable_pos()->set_y(p.y());
    c->mutable_pos()->set_z(p.z());
    const Eigen::Quaterniond q(flange.linear());
    c->mutable_orient()->set_u0(q.w());
    c->mutable_orient()->set_u1(q.x());
    c->mutable_orient()->set_u2(q.y());
    c->mutable_orient()->set_u3(q.z());
    part->mutable_time()->set_sec(sec);
    part->mutable_time()->set_usec(usec);
  };
  fill(msg.mutable_feedback());
  fill(msg.mutable_planned());
  msg.mutable_motorstate()->set_state(ctrlstate_ == "motoron" ? abb::egm::EgmMotorState::MOTORS_ON : abb::egm::EgmMotorState::MOTORS_OFF);
  msg.mutable_mcistate()->set_state(abb::egm::EgmMCIState::MCI_STOPPED);
  msg.set_mciconvergencemet(false);
  msg.mutable_rapidexecstate()->set_state(task_.state() == rapid::RapidTask::State::Running
                                              ? abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING
                                              : abb::egm::EgmRapidCtrlExecState::RAPID_STOPPED);
  // Simulation convention: the digital outputs (in --signals order) as test signals, so that the
  // deposition twin sees the laser switch at the controller's EGM rate rather than at the RWS
  // polling rate (docs/controller_emulator.md). A real IRC5 sends its configured test signals.
  auto* ts = msg.mutable_testsignals();
  for (const auto& name : options_.signals) ts->add_signals(task_.output(name));
  const std::string bytes = msg.SerializeAsString();
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(options_.egm_port));
  if (::inet_pton(AF_INET, options_.egm_host.c_str(), &to.sin_addr) != 1) return;
  ::sendto(egm_socket_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
}

const ControllerEmulator::Session* ControllerEmulator::authenticate(const httplib::Request& req, httplib::Response& res) {
  const std::string sid = cookieValue(req.get_header_value("Cookie"), "-http-session-");
  if (!sid.empty()) {
    auto it = sessions_.find(sid);
    if (it != sessions_.end() && cookieValue(req.get_header_value("Cookie"), "ABBCX") == it->second.abbcx) return &it->second;
  }
  auto nextRandom = [this] {
    rng_state_ ^= rng_state_ << 13;
    rng_state_ ^= rng_state_ >> 7;
    rng_state_ ^= rng_state_ << 17;
    return rng_state_;
  };
  auto challenge = [&] {
    std::ostringstream n;
    n << std::hex << nextRandom() << nextRandom();
    nonces_.push_back(n.str());
    if (nonces_.size() > 64) nonces_.erase(nonces_.begin());
    res.set_header("WWW-Authenticate", std::string("Digest realm=\"") + kRealm + "\", qop=\"auth\", nonce=\"" + n.str() +
                                           "\", opaque=\"" + md5Hex(n.str()).substr(0, 16) + "\", algorithm=\"MD5\", stale=\"FALSE\"");
    replyError(res, false, 401, kErrGeneric, "Unauthorized");
    return nullptr;
  };
  const std::string auth = req.get_header_value("Authorization");
  if (auth.rfind("Digest ", 0) != 0) return challenge();
  auto f = parseDigest(auth.substr(7));
  if (f["username"] != options_.user || f["realm"] != kRealm ||
      std::find(nonces_.begin(), nonces_.end(), f["nonce"]) == nonces_.end())
    return challenge();
  const std::string ha1 = md5Hex(options_.user + ":" + kRealm + ":" + options_.password);
  const std::string ha2 = md5Hex(req.method + ":" + f["uri"]);
  const std::string expect = f.count("qop") && !f["qop"].empty()
                                 ? md5Hex(ha1 + ":" + f["nonce"] + ":" + f["nc"] + ":" + f["cnonce"] + ":" + f["qop"] + ":" + ha2)
                                 : md5Hex(ha1 + ":" + f["nonce"] + ":" + ha2);
  if (expect != f["response"]) return challenge();
  Session s;
  std::ostringstream id, cx;
  id << std::hex << nextRandom() << nextRandom();
  cx << std::hex << nextRandom();
  s.id = id.str();
  s.abbcx = cx.str();
  res.set_header("Set-Cookie", "-http-session-=" + s.id + "; Path=/; httponly");
  res.set_header("Set-Cookie", "ABBCX=" + s.abbcx + "; Path=/; httponly");
  return &(sessions_[s.id] = s);
}

void ControllerEmulator::handle(const httplib::Request& req, httplib::Response& res, const std::string& method) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (dropped_) {
    res.status = 503;
    return;
  }
  const Session* session = authenticate(req, res);
  if (!session) return;
  const std::string sid = session->id;
  const bool json = req.has_param("json") && req.get_param_value("json") == "1";
  const std::string host = "http://" + options_.bind_address + ":" + std::to_string(port_);
  const auto parts = splitPath(req.path);
  // Query parameters plus the form fields of an x-www-form-urlencoded body (RWS data params).
  httplib::Params params = req.params;
  if (req.get_header_value("Content-Type").rfind("application/x-www-form-urlencoded", 0) == 0 && !req.body.empty()) {
    httplib::Params form;
    httplib::detail::parse_query_text(req.body, form);
    for (const auto& kv : form) params.insert(kv);
  }
  auto param = [&](const char* name) {
    const auto it = params.find(name);
    return it == params.end() ? std::string() : it->second;
  };
  const std::string action = param("action");
  auto notFound = [&] { replyError(res, json, 404, kErrNotFound, "Resource not found: " + req.path); };
  auto bad = [&](const std::string& msg) { replyError(res, json, 400, kErrGeneric, msg); };
  auto holdsMastership = [&] { return mastership_owner_ == sid; };
  auto noContent = [&] { res.status = 204; };
  if (parts.empty()) return notFound();

  // ---- /logout -------------------------------------------------------------------------
  if (parts.size() == 1 && parts[0] == "logout" && method == "GET") {
    if (mastership_owner_ == sid) mastership_owner_.clear();
    sessions_.erase(sid);
    res.status = 200;
    return;
  }

  // ---- /fileservice/$HOME/<name> -------------------------------------------------------
  if (parts[0] == "fileservice") {
    if (parts.size() < 2 || (parts[1] != "$HOME" && parts[1] != "%24HOME")) return notFound();
    if (parts.size() == 2 && method == "GET") {
      std::vector<Item> items;
      for (const auto& [name, content] : files_) items.push_back({"fs-file", name, {{"fs-size", std::to_string(content.size())}, {"fs-readonly", "false"}}});
      return reply(res, json, host + "/fileservice/$HOME/", items);
    }
    if (parts.size() != 3) return notFound();
    const std::string& name = parts[2];
    if (method == "PUT") {
      if (options_.refuse_upload) {
        log(3, 71001, "File upload refused", "Emulator fault option --refuse-upload: $HOME/" + name);
        return replyError(res, json, 403, kErrGeneric, "Write access to $HOME/" + name + " refused");
      }
      const bool existed = files_.count(name) > 0;
      files_[name] = req.body;
      res.status = existed ? 200 : 201;
      return;
    }
    auto it = files_.find(name);
    if (it == files_.end()) return notFound();
    if (method == "GET") { res.status = 200; res.set_content(it->second, "application/octet-stream"); return; }
    if (method == "DELETE") { files_.erase(it); return noContent(); }
    return bad("method not allowed on a file");
  }

  if (parts[0] != "rw") return notFound();
  const std::string area = parts.size() > 1 ? parts[1] : "";

  // ---- /rw/mastership[/rapid|cfg|motion] ----------------------------------------------
  if (area == "mastership") {
    if (parts.size() > 3 || (parts.size() == 3 && parts[2] != "rapid" && parts[2] != "cfg" && parts[2] != "motion")) return notFound();
    if (method == "GET") {
      return reply(res, json, host + "/rw/", {{"msh-resource", parts.size() == 3 ? parts[2] : "mastership",
                                               {{"mastership", mastership_owner_.empty() ? "nomaster" : "remote"},
                                                {"holder", mastership_owner_.empty() ? "" : (mastership_owner_ == sid ? "you" : "other")}}}});
    }
    if (method != "POST") return bad("method not allowed");
    if (action == "request") {
      if (!mastership_owner_.empty() && mastership_owner_ != sid) return replyError(res, json, 403, kErrMastership, "Mastership is held by another client");
      mastership_owner_ = sid;
      return noContent();
    }
    if (action == "release") {
      if (mastership_owner_ == sid) mastership_owner_.clear();
      return noContent();
    }
    return bad("unknown action '" + action + "'");
  }

  // ---- /rw/panel/ctrlstate, /rw/panel/opmode --------------------------------------------
  if (area == "panel" && parts.size() == 3) {
    if (parts[2] == "ctrlstate") {
      if (method == "GET") return reply(res, json, host + "/rw/panel/", {{"pnl-ctrlstate", "ctrlstate", {{"ctrlstate", ctrlstate_}}}});
      if (method == "POST" && action == "setctrlstate") {
        const std::string want = param("ctrl-state");
        if (ctrlstate_ == "emergencystop") return bad("Emergency stop active: reset the emergency stop circuit first");
        if (want != "motoron" && want != "motoroff") return bad("ctrl-state must be motoron or motoroff");
        if (want == "motoroff" && task_.state() == rapid::RapidTask::State::Running) task_.emergencyStop();
        ctrlstate_ = want;
        log(1, want == "motoron" ? 10011 : 10012, want == "motoron" ? "Motors ON state" : "Motors OFF state", "Requested over RWS.");
        return noContent();
      }
      return bad("unsupported request on ctrlstate");
    }
    if (parts[2] == "opmode" && method == "GET") return reply(res, json, host + "/rw/panel/", {{"pnl-opmode", "opmode", {{"opmode", "AUTO"}}}});
    return notFound();
  }

  // ---- /rw/elog/<domain> -------------------------------------------------------------
  if (area == "elog" && parts.size() == 3) {
    int domain = -1;
    try { domain = std::stoi(parts[2]); } catch (...) { return notFound(); }
    if (domain != 0) return notFound();  // the emulator keeps one log: the common domain 0
    if (method == "POST" && action == "clear") { elog_.clear(); return noContent(); }
    if (method != "GET") return bad("method not allowed");
    std::vector<Item> items;
    for (auto it = elog_.rbegin(); it != elog_.rend(); ++it) {
      items.push_back({"elog-message-li", "/rw/elog/0/" + std::to_string(it->sequence),
                       {{"msgtype", std::to_string(it->msgtype)}, {"code", std::to_string(it->code)}, {"tstamp", it->timestamp},
                        {"title", it->title}, {"desc", it->description}}});
    }
    return reply(res, json, host + "/rw/elog/0/", items);
  }

  // ---- /rw/iosystem/signals[/<path>/]<name> ------------------------------------------
  if (area == "iosystem" && parts.size() >= 3 && parts[2] == "signals") {
    auto signalItem = [&](const std::string& name) {
      const int v = task_.output(name);
      return Item{"ios-signal-li", options_.signal_device + "/" + name,
                  {{"name", name}, {"type", "DO"}, {"category", ""}, {"lvalue", std::to_string(v)}, {"lstate", "not simulated"}, {"unitnm", options_.signal_device}}};
    };
    if (parts.size() == 3 && method == "GET") {
      std::vector<Item> items;
      for (const auto& s : options_.signals) items.push_back(signalItem(s));
      return reply(res, json, host + "/rw/iosystem/", items);
    }
    const std::string name = parts.back();
    bool known = false;
    std::string canonical;
    for (const auto& s : options_.signals) if (s == name) { known = true; canonical = s; }
    if (!known) return notFound();
    if (method == "GET") return reply(res, json, host + "/rw/iosystem/", {signalItem(canonical)});
    if (method == "POST" && action == "set") {
      const std::string lv = param("lvalue");
      if (lv != "0" && lv != "1") return bad("lvalue must be 0 or 1 for a digital output");
      task_.setOutput(canonical, lv == "1" ? 1 : 0);
      return noContent();
    }
    return bad("unsupported request on a signal");
  }

  // ---- /rw/motionsystem/mechunits/<unit>/jointtarget | robtarget ----------------------
  if (area == "motionsystem" && parts.size() == 5 && parts[2] == "mechunits" && method == "GET") {
    const std::string& unit = parts[3];
    const std::string& what = parts[4];
    const auto& q = task_.joints();
    const auto& pos = task_.positionerJoints();
    if (what == "jointtarget" && (unit == "ROB_1" || unit == "STN1")) {
      Item it{"ms-jointtarget", "jointtarget", {}};
      for (int k = 0; k < 6; ++k) {
        const bool used = unit == "ROB_1" || k < 2;
        const double v = unit == "ROB_1" ? q[k] * kRadToDeg : (k < 2 ? pos[k] * kRadToDeg : 0.0);
        it.fields.push_back({"rax_" + std::to_string(k + 1), used ? fmt(v) : "9E+09"});
      }
      for (const char* e : {"eax_a", "eax_b", "eax_c", "eax_d", "eax_e", "eax_f"}) it.fields.push_back({e, "9E+09"});
      return reply(res, json, host + "/rw/motionsystem/", {it});
    }
    if (what == "robtarget" && unit == "ROB_1") {
      const std::string coord = param("coordinate");
      if (!coord.empty() && coord != "Base" && coord != "World" && coord != "Wobj")
        return bad("coordinate must be Base, World or Wobj");
      const Eigen::Isometry3d t = (coord == "Base" || coord == "World") ? task_.tcpInWorld() : task_.tcpInWobj();
      const Eigen::Quaterniond o(t.linear());
      auto cf = [](double a) { return std::to_string(static_cast<int>(std::floor(a / (3.14159265358979323846 / 2.0)))); };
      Item it{"ms-robtargets", "robtarget",
              {{"x", fmt(t.translation().x() * 1000)}, {"y", fmt(t.translation().y() * 1000)}, {"z", fmt(t.translation().z() * 1000)},
               {"q1", fmt(o.w(), 6)}, {"q2", fmt(o.x(), 6)}, {"q3", fmt(o.y(), 6)}, {"q4", fmt(o.z(), 6)},
               {"cf1", cf(q[0])}, {"cf4", cf(q[3])}, {"cf6", cf(q[5])}, {"cfx", std::to_string(q[4] < 0 ? 1 : 0)},
               {"eax_a", fmt(pos[0] * kRadToDeg)}, {"eax_b", fmt(pos[1] * kRadToDeg)},
               {"eax_c", "9E+09"}, {"eax_d", "9E+09"}, {"eax_e", "9E+09"}, {"eax_f", "9E+09"}}};
      return reply(res, json, host + "/rw/motionsystem/", {it});
    }
    return notFound();
  }

  if (area != "rapid") return notFound();

  // ---- /rw/rapid/execution -----------------------------------------------------------
  const bool running = task_.state() == rapid::RapidTask::State::Running;
  if (parts.size() == 3 && parts[2] == "execution") {
    if (method == "GET") {
      return reply(res, json, host + "/rw/rapid/", {{"rap-execution", "execution", {{"ctrlexecstate", running ? "running" : "stopped"}, {"cycle", "once"}}}});
    }
    if (method != "POST") return bad("method not allowed");
    if (action == "resetpp") {
      if (!holdsMastership()) return replyError(res, json, 403, kErrMastership, "Mastership is required to reset the program pointer");
      if (running) return bad("The program is running: stop it before moving the program pointer");
      try {
        task_.resetProgramPointer(program_);
      } catch (const rapid::RapidError& e) {
        log(3, 40010, "Reference error", e.what());
        return bad(std::string("Program pointer not set: ") + e.what());
      }
      program_ended_ = false;
      log(1, 10002, "Program pointer has been reset", "Task " + options_.task + ": program pointer at main.");
      return noContent();
    }
    if (action == "start") {
      const std::string execmode = param("execmode");
      if (!execmode.empty() && execmode != "continue") return bad("execmode '" + execmode + "' is not supported by the emulator (use continue)");
      if (ctrlstate_ != "motoron") return bad("Cannot start: controller is in state " + ctrlstate_);
      if (running) return noContent();
      if (!task_.hasProgramPointer()) {
        if (!program_ended_) return bad("Cannot start: no program pointer (reset the program pointer to main)");
        try {
          task_.resetProgramPointer(program_);  // a finished cycle=once program restarts at main
        } catch (const rapid::RapidError& e) {
          log(3, 40010, "Reference error", e.what());
          return bad(e.what());
        }
      }
      program_ended_ = false;
      task_.start();
      log(1, 10052, "Program started", "Task " + options_.task + " started from " + task_.pointerRoutine() + ".");
      return noContent();
    }
    if (action == "stop") {
      task_.stop();
      log(1, 10124, "Program stopped", "Stop requested over RWS.");
      return noContent();
    }
    return bad("unknown action '" + action + "'");
  }

  // ---- /rw/rapid/tasks[/<task>[/modules|/pcp]] --------------------------------------
  if (parts.size() >= 3 && parts[2] == "tasks") {
    auto taskItem = [&](const char* type) {
      return Item{type, options_.task,
                  {{"name", options_.task}, {"type", "norm"}, {"taskstate", program_.modules().empty() ? "initiated" : "linked"},
                   {"excstate", running ? "started" : (task_.hasProgramPointer() ? "ready" : "stopped")}, {"active", "On"}, {"motiontask", "TRUE"}}};
    };
    if (parts.size() == 3 && method == "GET") return reply(res, json, host + "/rw/rapid/", {taskItem("rap-task-li")});
    if (parts[3] != options_.task) return notFound();
    if (parts.size() == 4 && method == "GET" && action.empty()) return reply(res, json, host + "/rw/rapid/", {taskItem("rap-task")});
    if (parts.size() == 5 && parts[4] == "modules" && method == "GET") {
      std::vector<Item> items;
      for (const auto& m : program_.moduleNames()) items.push_back({"rap-module-info-li", m, {{"name", m}, {"type", "ProgMod"}}});
      return reply(res, json, host + "/rw/rapid/", items);
    }
    if (parts.size() == 5 && parts[4] == "pcp" && method == "GET") {
      return reply(res, json, host + "/rw/rapid/", {{"pcp-info", "ProgramPointer",
                                                     {{"beginposition", std::to_string(task_.pointerLine()) + ",1"},
                                                      {"modulemame", task_.pointerModule()},
                                                      {"routinename", task_.pointerRoutine()}}}});
    }
    if (parts.size() == 4 && method == "POST" && (action == "loadmod" || action == "unloadmod")) {
      if (!holdsMastership()) return replyError(res, json, 403, kErrMastership, "Mastership is required to " + action);
      if (running) return bad("The program is running: stop it before changing modules");
      if (action == "unloadmod") {
        try {
          program_.unloadModule(param("module"));
        } catch (const rapid::RapidError& e) {
          return bad(e.what());
        }
        task_.clearProgramPointer();
        return noContent();
      }
      std::string path = param("modulepath");
      const std::string prefix = "$HOME/";
      if (path.rfind(prefix, 0) != 0) return bad("modulepath must be $HOME/<file>, got '" + path + "'");
      auto it = files_.find(path.substr(prefix.size()));
      if (it == files_.end()) return bad("File not found: " + path);
      const std::string replace = param("replace");
      try {
        const std::string name = program_.loadModule(it->second, path, replace == "true");
        log(1, 10165, "Module loaded", "Module " + name + " loaded from " + path + ".");
      } catch (const rapid::RapidError& e) {
        log(3, 40001, "Module load failed", path + ": " + (e.line() > 0 ? "line " + std::to_string(e.line()) + ": " : std::string()) + e.reason());
        return bad("Module not loaded: " + std::string(e.what()));
      }
      return noContent();
    }
    return notFound();
  }
  return notFound();
}

}  // namespace emu
}  // namespace laam
