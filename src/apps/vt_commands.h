// `ehsteer vt` and `ehsteer live`: the operator's virtual terminal (docs/vt.md).
//   ehsteer vt --can1 SPEC [--can2 SPEC] [--config FILE] [--listen HOST:PORT] [--allow-remote]
//              [--duration S]
//       the VT node on a real transport (UDP bus, SocketCAN) in a 1 ms loop, with its page.
//       --can2 listens (never sends) on channel 2 for the steered wheel angle and the valve
//       set-point; --config (a field scenario) gives the path, the field origin, the wheelbase,
//       the antenna mounting and the ECU's address.
//   ehsteer live SCENARIO [--set key=value]... [--speed X] [--listen HOST:PORT] [--allow-remote]
//              [--can-log FILE] [--duration S]
//       the twin (every node of `ehsteer run`) in real time, X times faster, with the VT node on
//       the same virtual buses. Auto-steer starts off; the tractor follows the path only after
//       the operator presses start.
// Both print the page's URL (with the access token) and stop on SIGINT / SIGTERM or after
// --duration wall seconds.
#pragma once

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace ehsteer::apps {

struct VtOptions {
  std::string can1, can2, config;
  std::string listen = "127.0.0.1:8080";
  bool allow_remote = false;
  double duration_s = 0.0;  ///< wall seconds; 0: until SIGINT
};

struct LiveOptions {
  std::string scenario;
  std::vector<std::string> sets;
  double speed = 1.0;
  std::string listen = "127.0.0.1:8080";
  bool allow_remote = false;
  std::string can_log;
  double duration_s = 0.0;  ///< wall seconds; 0: until SIGINT
};

int RunVt(const VtOptions& options, std::ostream& out);
int RunLive(const LiveOptions& options, std::ostream& out);

class VtCommands {
 public:
  explicit VtCommands(CLI::App& app);
  bool Selected() const;
  int Run(std::ostream& out) const;

 private:
  CLI::App* vt_ = nullptr;
  CLI::App* live_ = nullptr;
  VtOptions vt_options_;
  LiveOptions live_options_;
};

}  // namespace ehsteer::apps
