#include "vt/vt_server.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "common/error.h"
#include "vt/web_assets.h"

namespace ehsteer::vt {

namespace {

using nlohmann::json;

constexpr auto kRequestAnswerTimeout = std::chrono::seconds(1);
constexpr std::size_t kMaxBodyBytes = 1024;
constexpr double kPathSampleM = 0.5;

json Value(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json ReadingJson(const Reading& r, TimeNs now, TimeNs stale_ns, double scale = 1.0) {
  json j;
  j["value"] = r.Heard() ? Value(r.value * scale) : json(nullptr);
  j["age_s"] = r.Heard() ? json(ToSeconds(now - r.time_ns)) : json(nullptr);
  j["fresh"] = r.Heard() && now - r.time_ns <= stale_ns;
  return j;
}

const char* ClaimName(can::AddressClaimer::State s) {
  switch (s) {
    case can::AddressClaimer::State::kIdle:
      return "idle";
    case can::AddressClaimer::State::kClaiming:
      return "claiming";
    case can::AddressClaimer::State::kClaimed:
      return "claimed";
    case can::AddressClaimer::State::kCannotClaim:
      return "cannot claim";
  }
  return "?";
}

std::string RandomToken() {
  std::random_device rd;  // the kernel's CSPRNG on Linux
  std::string t;
  for (int i = 0; i < 4; ++i) t += fmt::format("{:08x}", rd());
  return t;
}

bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned>(a[i] ^ b[i]);
  return diff == 0;
}

void Error(httplib::Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_content(json{{"error", why}}.dump(), "application/json");
}

}  // namespace

bool IsLoopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

ListenAddress ParseListen(const std::string& spec) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size()) {
    ThrowConfigError("--listen", spec, "must be HOST:PORT, e.g. 127.0.0.1:8080");
  }
  ListenAddress a;
  a.host = spec.substr(0, colon);
  in_addr addr{};
  if (a.host != "localhost" && inet_pton(AF_INET, a.host.c_str(), &addr) != 1) {
    ThrowConfigError("--listen", spec, "host must be an IPv4 address or localhost");
  }
  const std::string port = spec.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535) {
    ThrowConfigError("--listen", spec, "port must be 0..65535");
  }
  a.port = std::stoi(port);
  return a;
}

void VtServerParams::Validate() const {
  if (!IsLoopback(listen.host) && !allow_remote) {
    ThrowConfigError("--listen", fmt::format("{}:{}", listen.host, listen.port),
                     "is not a loopback address: add --allow-remote (every request that changes "
                     "state then needs the printed access token)");
  }
  if (listen.port < 0 || listen.port > 65535) {
    ThrowConfigError("--listen", fmt::format("{}", listen.port), "port must be 0..65535");
  }
  if (!token.empty() &&
      (token.size() < 16 || token.find_first_not_of("0123456789abcdef") != std::string::npos)) {
    ThrowConfigError("token", token, "must be at least 16 lowercase hex digits");
  }
  RequireInRange("event_period_ms", event_period_ms, 10, 100);  // >= 10 Hz
}

json ViewJson(const VtView& v, const json& extra) {
  const TimeNs now = v.now_ns;
  const TimeNs stale = v.stale_ns;
  json j;
  j["t_s"] = ToSeconds(now);
  j["source"] = extra;
  j["vt"] = {{"address", v.address},         {"claim", ClaimName(v.claim)},
             {"switch_on", v.switch_on},     {"switch_frames_sent", v.switch_frames_sent},
             {"tx_failures", v.tx_failures}, {"display_connected", v.display_connected}};
  j["state"] = {{"state", ToString(v.state)},
                {"reason", v.reason},
                {"can_engage", v.can_engage},
                {"cannot_engage", v.cannot_engage},
                {"last_auto_off", v.last_auto_off}};
  const auto& st = v.status;
  j["ecu"] = {{"heard", v.machine_status.Heard()},
              {"age_s", v.machine_status.Heard() ? json(ToSeconds(now - v.machine_status.time_ns))
                                                 : json(nullptr)},
              {"readiness", DescribeReadiness(st.steering_system_readiness)},
              {"limit", DescribeLimit(st.guidance_limit_status)},
              {"limit_code", static_cast<int>(st.guidance_limit_status)},
              {"exit", DescribeExitReason(st.exit_reason)},
              {"exit_code", static_cast<int>(st.exit_reason)},
              {"reset_requested", st.request_reset_command_status == can::TwoBitStatus::kYes}};
  json& val = j["values"];
  val["speed_kmh"] = ReadingJson(v.speed_m_s, now, stale, 3.6);
  val["heading_deg"] = ReadingJson(v.heading_deg, now, stale);
  val["latitude_deg"] = ReadingJson(v.latitude_deg, now, stale);
  val["longitude_deg"] = ReadingJson(v.longitude_deg, now, stale);
  val["east_m"] = ReadingJson(v.east_m, now, stale);
  val["north_m"] = ReadingJson(v.north_m, now, stale);
  val["target_deg"] = ReadingJson(v.target_deg, now, stale);
  val["steered_deg"] = ReadingJson(v.steered_deg, now, stale);
  val["setpoint"] = ReadingJson(v.setpoint, now, stale);
  val["cross_track_m"] = ReadingJson(v.cross_track_m, now, stale);
  j["target_requested"] = v.target_requested;
  j["steered_from_curvature"] = v.steered_from_curvature;
  j["path_known"] = v.path_known;
  j["path_s_m"] = Value(v.path_s_m);
  j["bus"] = {{"ch1_load_pct", Value(v.bus_load_ch1_pct)},
              {"ch2_load_pct", Value(v.bus_load_ch2_pct)},
              {"frames_ch1", v.frames_ch1},
              {"frames_ch2", v.frames_ch2},
              {"malformed", v.malformed_frames}};
  return j;
}

VtServer::VtServer(const VtServerParams& params) : params_(params) {
  params_.Validate();
  token_ = params_.token.empty() ? RandomToken() : params_.token;
  server_ = std::make_unique<httplib::Server>();
  // One thread per open event stream plus the page's requests.
  server_->new_task_queue = [] { return new httplib::ThreadPool(16); };
  // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT, which would let a second
  // VT bind the same port and share its connections.
  server_->set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  server_->set_payload_max_length(kMaxBodyBytes);
  server_->set_read_timeout(5, 0);
  Routes();
}

VtServer::~VtServer() { Stop(); }

std::string VtServer::Url() const {
  return fmt::format("http://{}:{}/#token={}", params_.listen.host, port_, token_);
}

void VtServer::Start() {
  port_ = params_.listen.port;
  bool bound = false;
  if (port_ == 0) {
    port_ = server_->bind_to_any_port(params_.listen.host);
    bound = port_ > 0;
  } else {
    bound = server_->bind_to_port(params_.listen.host, port_);
  }
  if (!bound) {
    throw std::runtime_error(fmt::format("--listen {}:{}: cannot bind (address in use?)",
                                         params_.listen.host, params_.listen.port));
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

void VtServer::Stop() {
  stopping_ = true;
  published_.notify_all();
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

void VtServer::SetPath(const guidance::Path& path) {
  json pts = json::array();
  if (!path.empty()) {
    for (double s = 0.0;; s += kPathSampleM) {
      const auto p = path.At(std::min(s, path.length_m()));
      pts.push_back({p.x_m, p.y_m});
      if (s >= path.length_m()) break;
    }
  }
  std::lock_guard lock(mutex_);
  path_json_ = pts.dump();
}

void VtServer::Publish(const VtNode& node, const json& extra) {
  json j = ViewJson(node.view(), extra);
  std::lock_guard lock(mutex_);
  j["sequence"] = ++sequence_;
  j["displays"] = displays_.load();
  state_json_ = j.dump();
  published_ns_ = node.view().now_ns;
  chart_.resize(node.ChartSize());
  for (std::size_t i = 0; i < chart_.size(); ++i) chart_[i] = node.ChartAt(i);
  track_.resize(node.TrackSize());
  for (std::size_t i = 0; i < track_.size(); ++i) track_[i] = node.TrackAt(i);
  published_.notify_all();
}

void VtServer::ServiceRequests(VtNode& node, TimeNs now) {
  std::lock_guard lock(mutex_);
  if (requests_.empty()) return;
  for (auto& r : requests_) {
    const char* why = "";
    r->accepted = node.RequestAutoSteer(r->on, now, &why);
    r->why = why;
    r->done = true;
  }
  requests_.clear();
  answered_.notify_all();
}

void VtServer::Routes() {
  auto& s = *server_;
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // DNS rebinding: a page of another site resolved to our address carries its own Host.
    const std::string host = req.get_header_value("Host");
    const std::string ours = fmt::format("{}:{}", params_.listen.host, port_);
    const bool host_ok = host == ours || (IsLoopback(params_.listen.host) &&
                                          (host == fmt::format("localhost:{}", port_) ||
                                           host == fmt::format("127.0.0.1:{}", port_)));
    if (!host_ok) {
      Error(res, 403,
            fmt::format("Host {} is not this VT ({})", host.empty() ? "(none)" : host, ours));
      return httplib::Server::HandlerResponse::Handled;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("X-Frame-Options", "DENY");
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; connect-src 'self'; img-src 'self' data:");
    return httplib::Server::HandlerResponse::Unhandled;
  });

  s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex_);
    if (state_json_.empty()) return Error(res, 503, "no state published yet");
    res.set_content(state_json_, "application/json");
  });
  s.Get("/api/chart", [this](const httplib::Request&, httplib::Response& res) {
    json a = json::array();
    std::lock_guard lock(mutex_);
    for (const auto& c : chart_) {
      a.push_back({ToSeconds(c.t_ns - published_ns_), Value(c.target_deg), Value(c.steered_deg)});
    }
    res.set_content(
        json{{"columns", {"t_rel_s", "target_deg", "steered_deg"}}, {"samples", a}}.dump(),
        "application/json");
  });
  s.Get("/api/track", [this](const httplib::Request&, httplib::Response& res) {
    json a = json::array();
    std::lock_guard lock(mutex_);
    for (const auto& p : track_) a.push_back({p.east_m, p.north_m});
    res.set_content(a.dump(), "application/json");
  });
  s.Get("/api/path", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex_);
    res.set_content(path_json_, "application/json");
  });
  s.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    ++displays_;
    res.set_header("X-Accel-Buffering", "no");
    auto last = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, last](std::size_t, httplib::DataSink& sink) {
          std::string msg;
          {
            std::unique_lock lock(mutex_);
            published_.wait_for(lock, std::chrono::milliseconds(params_.event_period_ms),
                                [&] { return stopping_.load() || sequence_ != *last; });
            if (stopping_) return false;
            if (sequence_ == *last) {
              msg = ": keep-alive\n\n";  // nothing new: the page's staleness shows it
            } else {
              *last = sequence_;
              msg = "data: " + state_json_ + "\n\n";
            }
          }
          if (!sink.is_writable() || !sink.write(msg.data(), msg.size())) return false;
          // Pace the stream at the event period (the bus loop publishes at least that often).
          std::this_thread::sleep_for(std::chrono::milliseconds(params_.event_period_ms));
          return true;
        },
        [this](bool) { --displays_; });
  });
  s.Post("/api/autosteer", [this](const httplib::Request& req, httplib::Response& res) {
    if (!SameToken(req.get_header_value("X-VT-Token"), token_)) {
      return Error(res, 403,
                   "missing or wrong access token (X-VT-Token): open the URL ehsteer printed");
    }
    const std::string origin = req.get_header_value("Origin");
    if (!origin.empty() && origin != "http://" + req.get_header_value("Host")) {
      return Error(res, 403, fmt::format("cross-origin request refused (Origin {})", origin));
    }
    const std::string site = req.get_header_value("Sec-Fetch-Site");
    if (!site.empty() && site != "same-origin") {
      return Error(res, 403, fmt::format("cross-site request refused (Sec-Fetch-Site {})", site));
    }
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      return Error(res, 415, "Content-Type must be application/json");
    }
    const json body = json::parse(req.body, nullptr, /*allow_exceptions=*/false);
    if (!body.is_object() || !body.contains("on") || !body["on"].is_boolean() || body.size() != 1) {
      return Error(
          res, 400,
          fmt::format("body must be {{\"on\": true|false}}, got {}", req.body.substr(0, 80)));
    }
    auto r = std::make_shared<Request>();
    r->on = body["on"].get<bool>();
    std::unique_lock lock(mutex_);
    requests_.push_back(r);
    if (!answered_.wait_for(lock, kRequestAnswerTimeout, [&] { return r->done; })) {
      std::erase(requests_, r);
      return Error(res, 503, "the VT's bus loop did not answer");
    }
    if (!r->accepted) return Error(res, 409, fmt::format("start refused: {}", r->why));
    res.set_content(json{{"on", r->on}}.dump(), "application/json");
  });
  const auto not_allowed = [](const httplib::Request& req, httplib::Response& res) {
    Error(res, 405, fmt::format("method {} not allowed on {}", req.method, req.path));
  };
  s.Get("/api/autosteer", not_allowed);
  s.Post(R"(.*)", not_allowed);
  s.Put(R"(.*)", not_allowed);
  s.Delete(R"(.*)", not_allowed);
  s.Patch(R"(.*)", not_allowed);
  s.Get(R"(/[^/]*)", [](const httplib::Request& req, httplib::Response& res) {
    const WebAsset* a = FindWebAsset(req.path);
    if (a == nullptr) return Error(res, 404, fmt::format("no such page: {}", req.path));
    res.set_content(std::string(a->body), std::string(a->mime));
  });
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 404) {
      Error(res, 404, fmt::format("no such path: {}", req.path));
    } else if (res.status == 405) {
      Error(res, 405, fmt::format("method {} not allowed on {}", req.method, req.path));
    } else {
      Error(res, res.status, "bad request");
    }
  });
}

}  // namespace ehsteer::vt
