// `ehsteer sweep SCENARIO --grid key=v1,v2,... [--grid ...] [--set key=value]... [--jobs N]
//                [--shard i/n] [--out DIR] [--metric NAME] [--calibrate-each] [--no-plot]`
// The cartesian grid of --set overrides of one scenario (experiments/sweep.h): N threads
// (default every core), one CSV row per run, a gnuplot SVG of one metric against the first axis,
// progress on stderr ("[done/total] index: settings -> metric (wall)"). Prints the CSV's and the
// plot's paths and how many runs failed. Exit codes as main.cc: 2 for a bad grid / shard /
// scenario (the message names the key and the value), 1 when a run failed, 0 otherwise.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace ehsteer::apps {

class SweepCommand {
 public:
  explicit SweepCommand(CLI::App& app);
  bool Selected() const;
  int Run(std::ostream& out, std::ostream& err) const;

 private:
  CLI::App* cmd_ = nullptr;
  std::string file_;
  std::vector<std::string> grids_;
  std::vector<std::string> sets_;
  unsigned jobs_ = 0;
  std::string shard_ = "0/1";
  std::string out_dir_ = "out/sweep";
  std::string metric_;
  bool calibrate_each_ = false;
  bool no_plot_ = false;
};

}  // namespace ehsteer::apps
