#pragma once
// Thread control. Every parallel loop in the library writes each result to its own slot, so the output
// does not depend on the thread count (determinism, METHOD-NOTES).
#include <memory>

#include <tbb/global_control.h>

namespace reodesic {

// Limits the library to `threads` worker threads while alive (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  std::unique_ptr<tbb::global_control> control_;
};

}  // namespace reodesic
