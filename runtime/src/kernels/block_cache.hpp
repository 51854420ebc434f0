// Private: a per-thread cache of freed fixed-size blocks, for small objects that a program makes
// and drops at a high rate (the Gaussian form's nodes, core/gaussian.cpp: a Kalman step makes and
// drops five), so that they cost no malloc/free.
//
// block_cache<Size>::take() returns a block of Size bytes (max_align_t aligned): the last one this
// thread gave back, or a new one from operator new. give(p) keeps p for this thread's next take()
// while the thread holds fewer than Limit, else deletes it. Every block is a plain operator new
// block of Size bytes, so a block taken on one thread may be given back on another (it then joins
// that thread's cache). A thread's cache is deleted when the thread ends; blocks given back after
// that (from other thread_local destructors) go straight to operator delete.
#pragma once

#include <cstddef>
#include <new>

namespace ces::detail {

template <std::size_t Size, unsigned Limit = 64>
class block_cache {
  static_assert(Size >= sizeof(void*));

public:
  static void* take() {
    state& s = cache;
    if (free_block* b = s.head) {
      s.head = b->next;
      --s.count;
      return b;
    }
    return ::operator new(Size);
  }

  static void give(void* p) noexcept {
    state& s = cache;
    if (s.count < Limit && !s.closed) {
      if (!s.registered) {
        static thread_local drain on_exit; // deletes the thread's cache when the thread ends
        (void)on_exit;
        s.registered = true;
      }
      s.head = new (p) free_block{s.head};
      ++s.count;
      return;
    }
    ::operator delete(p);
  }

private:
  struct free_block {
    free_block* next;
  };
  struct state {
    free_block* head = nullptr;
    unsigned count = 0;
    bool registered = false; // the thread's drain is set up
    bool closed = false;     // the thread is ending
  };
  struct drain {
    ~drain() {
      state& s = cache;
      s.closed = true;
      while (free_block* b = s.head) {
        s.head = b->next;
        ::operator delete(b);
      }
      s.count = 0;
    }
  };
  // Trivially destructible and constant-initialised: reading it needs no guard.
  static inline constinit thread_local state cache;
};

} // namespace ces::detail
