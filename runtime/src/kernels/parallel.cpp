// The worker pool behind parallel_for (design in parallel.hpp).
#include <ces/error.hpp>
#include <ces/parallel.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ces {
namespace {

std::size_t default_threads() {
  if (const char* text = std::getenv("CES_THREADS")) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text, &end, 10);
    if (*text == '\0' || *end != '\0' || errno == ERANGE || text[0] == '-' || v < 1 || v > 1024)
      throw error(fmt::format("CES_THREADS='{}' is not a whole number in [1, 1024]", text));
    return static_cast<std::size_t>(v);
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw ? hw : 1;
}

std::atomic<std::size_t>& thread_setting() {
  // The process's setting (CES_THREADS), read by every parallel loop.
  static std::atomic<std::size_t> n{default_threads()};
  return n;
}

thread_local bool in_worker = false;

// Workers wait for a new generation of work, run their chunk, count down, and wait again.
class pool {
public:
  ~pool() { resize(0); }

  // Runs the job with `count` threads in all (this one included); false when busy.
  bool run(std::size_t n, std::size_t count, void (*chunk)(void*, std::size_t, std::size_t),
           void* ctx) {
    std::unique_lock<std::mutex> busy(call_, std::try_to_lock);
    if (!busy.owns_lock()) return false;
    if (workers_.size() + 1 != count) resize(count - 1);
    errors_.assign(count, nullptr);
    {
      std::lock_guard<std::mutex> lock(m_);
      job_ = {chunk, ctx, n, count};
      pending_ = count - 1;
      ++generation_;
    }
    wake_.notify_all();
    run_chunk(0);
    {
      std::unique_lock<std::mutex> lock(m_);
      done_.wait(lock, [this] { return pending_ == 0; });
    }
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
    return true;
  }

private:
  struct job {
    void (*chunk)(void*, std::size_t, std::size_t) = nullptr;
    void* ctx = nullptr;
    std::size_t n = 0, count = 1;
  };

  void run_chunk(std::size_t c) {
    const std::size_t b = job_.n * c / job_.count, e = job_.n * (c + 1) / job_.count;
    try {
      if (b < e) job_.chunk(job_.ctx, b, e);
    } catch (...) {
      errors_[c] = std::current_exception();
    }
  }

  void work(std::size_t index, std::uint64_t seen) {
    in_worker = true;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(m_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      run_chunk(index + 1);
      std::lock_guard<std::mutex> lock(m_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  void resize(std::size_t count) {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
    workers_.clear();
    stop_ = false;
    // Workers start from the current generation: they wait for the next one.
    const std::uint64_t now = generation_;
    for (std::size_t i = 0; i < count; ++i) workers_.emplace_back([this, i, now] { work(i, now); });
  }

  std::mutex call_; // one job at a time
  std::mutex m_;    // guards the fields below
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  job job_;
  std::size_t pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

pool& the_pool() {
  // One pool per process: its threads outlive every loop, so a loop does not pay for them.
  static pool p;
  return p;
}

} // namespace

std::size_t threads() {
  return thread_setting().load(std::memory_order_relaxed);
}

void set_threads(std::size_t n) {
  thread_setting().store(n ? n : default_threads());
}

namespace detail {

void run_chunks(std::size_t n, void (*chunk)(void*, std::size_t, std::size_t), void* ctx) {
  const std::size_t count =
      std::min(threads(), std::max<std::size_t>(1, n / (min_parallel_items / 2)));
  if (count <= 1 || in_worker || !the_pool().run(n, count, chunk, ctx)) chunk(ctx, 0, n);
}

} // namespace detail
} // namespace ces
