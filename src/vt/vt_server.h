// The VT's screen: an HTTP server (cpp-httplib) that serves the operator page (static files
// compiled into ehsteer, no network at run time) and the VT node's view (docs/vt.md).
//   GET  /, /app.js, /style.css  the page
//   GET  /api/state              the view as JSON (ViewJson)
//   GET  /api/events             Server-Sent Events: the view every event_period (50 ms, 20 Hz)
//   GET  /api/chart              the last 30 s of target and steered angle
//   GET  /api/track, /api/path   the driven track and the reference path (local metres)
//   POST /api/autosteer          {"on": true|false}: start / stop
// Safety and security: binds 127.0.0.1 unless allow_remote; every state-changing request must
// be a POST with Content-Type application/json, the access token in X-VT-Token (printed at
// start, in the URL's #token=... fragment for the page), and - when the browser sends one - an
// Origin equal to the server's own origin (same-origin check; DNS rebinding is refused by the
// Host check). Anything else gets 4xx and changes nothing: 400 malformed body (naming the
// field), 403 token/origin/host, 404 unknown path, 405 wrong method, 409 start refused (why),
// 503 the bus loop did not answer within 1 s.
// Threads: HTTP runs on its own threads; the bus loop calls Publish and ServiceRequests, the
// only two places where the two meet (under one mutex). The VT node is never touched by HTTP.
// Publish formats JSON (allocates): the VT's loop is an operator display, not the steering
// loop, and publishes at 20 Hz; the node's own Tick allocates nothing.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "vt/vt_node.h"

namespace httplib {
class Server;
}

namespace ehsteer::vt {

struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 8080;
};
/// "HOST:PORT" with an IPv4 address or "localhost" and a port 0..65535 (0: any free port).
/// Throws ConfigError naming --listen and the value.
ListenAddress ParseListen(const std::string& spec);
bool IsLoopback(const std::string& host);

struct VtServerParams {
  ListenAddress listen;
  bool allow_remote = false;  ///< needed to bind anything but a loopback address
  std::string token;          ///< empty: 128 random bits, hex
  int event_period_ms = 50;   ///< Server-Sent Events period (20 Hz)
  void Validate() const;
};

/// The view as the page reads it (field names in docs/vt.md). `extra` goes under "source".
nlohmann::json ViewJson(const VtView& view, const nlohmann::json& extra);

class VtServer {
 public:
  /// Throws ConfigError (bad params, a non-loopback address without allow_remote).
  explicit VtServer(const VtServerParams& params);
  ~VtServer();
  /// Binds and starts serving; std::runtime_error naming the address when it cannot bind.
  void Start();
  void Stop();
  int port() const { return port_; }
  const std::string& token() const { return token_; }
  /// The page's address with the token: http://HOST:PORT/#token=...
  std::string Url() const;
  /// Open event streams (operator displays).
  int displays() const { return displays_.load(); }

  // Bus-loop side.
  void SetPath(const guidance::Path& path);
  /// Copies the node's view, chart and track for the HTTP threads.
  void Publish(const VtNode& node, const nlohmann::json& extra);
  /// Applies the start/stop requests waiting from HTTP to the node.
  void ServiceRequests(VtNode& node, TimeNs now);

 private:
  struct Request {
    bool on = false;
    bool done = false;
    bool accepted = false;
    std::string why;
  };
  void Routes();

  VtServerParams params_;
  std::string token_;
  int port_ = 0;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<int> displays_{0};
  std::atomic<bool> stopping_{false};

  std::mutex mutex_;
  std::condition_variable published_;  ///< a new state was published
  std::condition_variable answered_;   ///< a request was serviced
  std::string state_json_;
  std::uint64_t sequence_ = 0;
  std::vector<ChartSample> chart_;
  std::vector<TrackPoint> track_;
  TimeNs published_ns_ = 0;
  std::string path_json_ = "[]";
  std::vector<std::shared_ptr<Request>> requests_;
};

}  // namespace ehsteer::vt
