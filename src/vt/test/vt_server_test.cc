// The VT's HTTP API with a real cpp-httplib client against a running server, the VT node
// ticking on a virtual bus in its own thread (as in `ehsteer vt` / `live`).
#include "vt/vt_server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "can/j1939.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "ecu/network.h"

namespace ehsteer::vt {
namespace {

using nlohmann::json;

constexpr std::uint32_t kThesisSwitchId = 0x0CAD1938;

// The bus loop: the VT node and a fake steering ECU (Guidance Machine Status every 100 ms,
// ready or not), 1 ms ticks in real time.
class ServerRig {
 public:
  explicit ServerRig(bool ecu_ready)
      : bus_({.bit_rate_bps = ecu::kChannel1BitRate, .channel = 1}),
        vt_port_(bus_),
        ecu_port_(bus_.Attach()),
        node_(VtNodeConfig{}, vt_port_, nullptr),
        server_(Params()) {
    ready_ = ecu_ready;
    server_.Start();
    thread_ = std::thread([this] { Loop(); });
  }
  ~ServerRig() {
    stop_ = true;
    thread_.join();
    server_.Stop();
  }
  static VtServerParams Params() {
    VtServerParams p;
    p.listen = {"127.0.0.1", 0};  // any free port
    return p;
  }
  httplib::Client Client() {
    httplib::Client c("127.0.0.1", server_.port());
    c.set_read_timeout(3, 0);
    return c;
  }
  httplib::Headers Good() const {
    return {{"X-VT-Token", server_.token()},
            {"Origin", fmt::format("http://127.0.0.1:{}", server_.port())}};
  }
  bool SwitchOn() const { return switch_on_.load(); }
  int OnFramesSent() const { return on_frames_.load(); }
  /// Waits until the VT can engage (the claim and one status are through).
  void WaitReady() {
    for (int i = 0; i < 200 && !can_engage_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(can_engage_);
  }
  VtServer& server() { return server_; }

 private:
  void Loop() {
    const auto t0 = std::chrono::steady_clock::now();
    TimeNs next_publish = 0;
    TimeNs t = 0;
    while (!stop_) {
      bus_.AdvanceTo(t);
      if (t % (100 * kNsPerMs) == 0) {
        can::GuidanceMachineStatus m;
        m.steering_system_readiness = ready_ ? can::TwoBitStatus::kYes : can::TwoBitStatus::kNo;
        m.guidance_limit_status = can::GuidanceLimitStatus::kNotLimited;
        m.exit_reason = can::GuidanceExitReason::kAllClear;
        bus_.Send(ecu_port_, can::Encode(m, ecu::kSteeringEcuAddress), t);
      }
      can::Frame f;
      TimeNs ts = 0;
      while (bus_.Receive(ecu_port_, f, ts)) {
        if (f.extended && f.id == kThesisSwitchId && f.data[2] == 0x01) ++on_frames_;
      }
      node_.SetDisplays(server_.displays(), t);
      server_.ServiceRequests(node_, t);
      node_.Tick(t);
      switch_on_ = node_.view().switch_on;
      can_engage_ = node_.view().can_engage;
      if (t >= next_publish) {
        next_publish += 50 * kNsPerMs;
        server_.Publish(node_, json{{"mode", "test"}});
      }
      t += kNsPerMs;
      std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(t));
    }
  }

  can::VirtualBus bus_;
  can::VirtualBusPort vt_port_;
  int ecu_port_;
  VtNode node_;
  VtServer server_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, ready_{true}, switch_on_{false}, can_engage_{false};
  std::atomic<int> on_frames_{0};
};

constexpr const char* kJson = "application/json";

TEST(VtServerTest, ServesThePageItsScriptAndItsStyleFromTheBinary) {
  ServerRig rig(true);
  auto c = rig.Client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("AUTO-STEER"), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Type").rfind("text/html", 0), 0u);
  auto js = c.Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->body.find("EventSource"), std::string::npos);
  auto css = c.Get("/style.css");
  ASSERT_TRUE(css);
  EXPECT_EQ(css->status, 200);
  auto missing = c.Get("/nothing.js");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  auto api_missing = c.Get("/api/nothing");
  ASSERT_TRUE(api_missing);
  EXPECT_EQ(api_missing->status, 404);
}

TEST(VtServerTest, StateIsTheNodesViewAsJson) {
  ServerRig rig(true);
  rig.WaitReady();
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  auto c = rig.Client();
  auto r = c.Get("/api/state");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const json j = json::parse(r->body);
  EXPECT_EQ(j["vt"]["address"], 0x38);
  EXPECT_EQ(j["vt"]["claim"], "claimed");
  EXPECT_EQ(j["state"]["state"], "standby");
  EXPECT_EQ(j["state"]["can_engage"], true);
  EXPECT_EQ(j["ecu"]["readiness"], "ready");
  EXPECT_EQ(j["source"]["mode"], "test");
  EXPECT_TRUE(j["values"]["speed_kmh"]["value"].is_null());  // nothing heard: null, not 0
}

TEST(VtServerTest, EventsArriveAtLeastTenTimesASecond) {
  ServerRig rig(true);
  auto c = rig.Client();
  int events = 0;
  const auto start = std::chrono::steady_clock::now();
  int displays_while_open = 0;
  c.Get("/api/events", [&](const char* data, std::size_t n) {
    displays_while_open = std::max(displays_while_open, rig.server().displays());
    for (std::string_view s(data, n); s.find("data: ") != std::string_view::npos;) {
      ++events;
      s.remove_prefix(s.find("data: ") + 6);
    }
    return std::chrono::steady_clock::now() - start < std::chrono::milliseconds(1500);
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(displays_while_open, 1);
  EXPECT_GE(events / seconds, 10.0) << events << " events in " << seconds << " s";
  // The stream closed (a closed tab): the server no longer counts it as an operator display.
  for (int i = 0; i < 50 && rig.server().displays() != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(rig.server().displays(), 0);
}

TEST(VtServerTest, StartWithTokenAndSameOriginSwitchesAutoSteerOnAndStopOff) {
  ServerRig rig(true);
  rig.WaitReady();
  auto c = rig.Client();
  auto on = c.Post("/api/autosteer", rig.Good(), R"({"on": true})", kJson);
  ASSERT_TRUE(on);
  EXPECT_EQ(on->status, 200) << on->body;
  // The node applies the switch on its next tick: wait for it (a slow sanitizer build, a busy machine).
  for (int i = 0; i < 50 && !rig.SwitchOn(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(rig.SwitchOn());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_GE(rig.OnFramesSent(), 1);  // 0x0CAD1938 00 00 01 went out on the bus
  auto off = c.Post("/api/autosteer", rig.Good(), R"({"on": false})", kJson);
  ASSERT_TRUE(off);
  EXPECT_EQ(off->status, 200) << off->body;
  // Off, too, is applied on the node's next tick.
  for (int i = 0; i < 50 && rig.SwitchOn(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(rig.SwitchOn());
}

TEST(VtServerTest, BadRequestsGet4xxAndChangeNothing) {
  ServerRig rig(true);
  rig.WaitReady();
  auto c = rig.Client();
  const std::string origin = fmt::format("http://127.0.0.1:{}", rig.server().port());
  struct Case {
    const char* what;
    httplib::Headers headers;
    std::string body;
    std::string type;
    int status;
  };
  const Case cases[] = {
      {"no token", {{"Origin", origin}}, R"({"on": true})", kJson, 403},
      {"wrong token",
       {{"X-VT-Token", std::string(32, '0')}, {"Origin", origin}},
       R"({"on": true})",
       kJson,
       403},
      {"other origin",
       {{"X-VT-Token", rig.server().token()}, {"Origin", "http://evil.example"}},
       R"({"on": true})",
       kJson,
       403},
      {"cross-site fetch",
       {{"X-VT-Token", rig.server().token()}, {"Sec-Fetch-Site", "cross-site"}},
       R"({"on": true})",
       kJson,
       403},
      {"form post", rig.Good(), "on=true", "application/x-www-form-urlencoded", 415},
      {"not json", rig.Good(), "{on: yes", kJson, 400},
      {"wrong type", rig.Good(), R"({"on": "true"})", kJson, 400},
      {"extra key", rig.Good(), R"({"on": true, "speed": 3})", kJson, 400},
      {"too large", rig.Good(), std::string(4096, ' '), kJson, 413},
  };
  for (const auto& k : cases) {
    auto r = c.Post("/api/autosteer", k.headers, k.body, k.type.c_str());
    ASSERT_TRUE(r) << k.what;
    EXPECT_EQ(r->status, k.status) << k.what << ": " << r->body;
    EXPECT_FALSE(rig.SwitchOn()) << k.what;
  }
  auto get = c.Get("/api/autosteer");
  ASSERT_TRUE(get);
  EXPECT_EQ(get->status, 405);
  auto put = c.Put("/api/autosteer", rig.Good(), R"({"on": true})", kJson);
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 405);
  // DNS rebinding: a foreign Host is refused on every path.
  auto rebound = c.Get("/api/state", {{"Host", "evil.example:80"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(rig.OnFramesSent(), 0);
}

TEST(VtServerTest, StartIsRefusedWith409WhileTheEcuReportsItCannotEngage) {
  ServerRig rig(/*ecu_ready=*/false);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  auto c = rig.Client();
  auto r = c.Post("/api/autosteer", rig.Good(), R"({"on": true})", kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_NE(r->body.find("not ready"), std::string::npos) << r->body;
  EXPECT_FALSE(rig.SwitchOn());
}

TEST(VtServerTest, ANonLoopbackAddressNeedsAllowRemote) {
  VtServerParams p;
  p.listen = ParseListen("0.0.0.0:8080");
  EXPECT_THROW(VtServer{p}, ConfigError);
  EXPECT_THROW(ParseListen("127.0.0.1"), ConfigError);
  EXPECT_THROW(ParseListen("127.0.0.1:99999"), ConfigError);
  EXPECT_THROW(ParseListen("example.org:80"), ConfigError);
  EXPECT_EQ(ParseListen("localhost:0").port, 0);
  EXPECT_TRUE(IsLoopback("127.0.0.1"));
  EXPECT_FALSE(IsLoopback("192.168.1.2"));
}

}  // namespace
}  // namespace ehsteer::vt
