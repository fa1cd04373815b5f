#ifndef RL_SLAM_CORE_PARALLEL_EXECUTOR_H_
#define RL_SLAM_CORE_PARALLEL_EXECUTOR_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rl_slam::core {

// A small persistent thread pool running one indexed loop at a time. Each
// index is processed exactly once by some thread; callers write results to
// per-index slots, so the outcome does not depend on the thread count.
class ParallelExecutor {
 public:
  // num_threads counts the calling thread; 1 runs everything inline.
  explicit ParallelExecutor(int num_threads);
  ~ParallelExecutor();
  ParallelExecutor(const ParallelExecutor&) = delete;
  ParallelExecutor& operator=(const ParallelExecutor&) = delete;

  // Runs body(i) for i in [0, count); rethrows the first exception a body threw.
  void ParallelFor(int count, const std::function<void(int)>& body);

 private:
  void WorkerLoop();
  void RunIndices();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  const std::function<void(int)>* body_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_index_{0};
  int busy_workers_ = 0;
  uint64_t generation_ = 0;
  bool stopping_ = false;
  std::exception_ptr first_error_;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_PARALLEL_EXECUTOR_H_
