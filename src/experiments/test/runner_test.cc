// RunTasks (experiments/runner.h): every task once, the costliest first.
#include "experiments/runner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

namespace ehsteer::experiments {
namespace {

TEST(RunTasks, OneThreadRunsTheCostliestFirstAndEqualCostsInTheirOrder) {
  std::vector<int> order;
  std::vector<Task> tasks;
  const std::vector<double> costs = {1.0, 5.0, 0.0, 5.0, 3.0};
  for (int i = 0; i < static_cast<int>(costs.size()); ++i) {
    tasks.push_back({costs[static_cast<std::size_t>(i)], [&order, i] { order.push_back(i); }});
  }
  RunTasks(std::move(tasks), 1);
  EXPECT_EQ(order, (std::vector<int>{1, 3, 4, 0, 2}));
}

TEST(RunTasks, ManyThreadsRunEveryTaskExactlyOnce) {
  constexpr int kTasks = 200;
  std::vector<std::atomic<int>> runs(kTasks);
  std::mutex m;
  std::vector<std::thread::id> threads;
  std::vector<Task> tasks;
  for (int i = 0; i < kTasks; ++i) {
    tasks.push_back({static_cast<double>(i % 7), [&, i] {
                       ++runs[static_cast<std::size_t>(i)];
                       const std::lock_guard<std::mutex> lock(m);
                       threads.push_back(std::this_thread::get_id());
                     }});
  }
  RunTasks(std::move(tasks), 4);
  for (int i = 0; i < kTasks; ++i) EXPECT_EQ(runs[static_cast<std::size_t>(i)].load(), 1) << i;
  EXPECT_EQ(threads.size(), static_cast<std::size_t>(kTasks));
}

TEST(RunTasks, NoTasksIsNothingToDo) { RunTasks({}, 0); }

}  // namespace
}  // namespace ehsteer::experiments
