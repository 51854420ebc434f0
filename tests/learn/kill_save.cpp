// A real crash during save_weights: a child process saves a large weight set over and over,
// alternating between two parameter sets A and B and reporting each finished save through a pipe;
// the parent kills it with SIGKILL at varying moments. After every kill the file must load and be
// exactly the last save the child reported finished, or the one it was writing (whose rename may
// have happened just before the kill). Some kills must land while a temporary file exists, so
// that the test really interrupted writes.
//
// Usage: ces_learn_kill_save DIR   (DIR is created and emptied; exit status 0 = pass)
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

std::unique_ptr<ces::approximator> make(unsigned long long seed) {
  // 200 inputs, 300 hidden, 100 outputs: 90,400 parameters, about 2 MB of JSON.
  return ces::make_approximator(ces::twoLayerNeuronet, 200, 100, {300}, seed);
}

bool same(const ces::approximator& a, const ces::approximator& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  return pa.size() == pb.size() && std::memcmp(pa.data(), pb.data(), pa.size() * 8) == 0;
}

int fail(const std::string& what) {
  std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  return 1;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "weights.json").string();

  auto a = make(1), b = make(2);
  ces::approximator* sets[2] = {a.get(), b.get()};
  ces::save_weights(path, {{"net", a.get()}});

  // Time one save, to spread the kills over a few save periods.
  const auto t0 = std::chrono::steady_clock::now();
  ces::save_weights(path, {{"net", a.get()}});
  const double save_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const int rounds = 24;
  int interrupted = 0, partial = 0, found_b = 0;
  int last = 0; // the set the file held when the previous round ended
  for (int round = 0; round < rounds; ++round) {
    int fds[2];
    if (::pipe(fds) != 0) return fail("pipe");
    const pid_t child = ::fork();
    if (child < 0) return fail("fork");
    if (child == 0) {
      ::close(fds[0]);
      // Alternate, starting with the set the file does not hold now.
      for (int k = 1 - last;; k = 1 - k) {
        try {
          ces::save_weights(path, {{"net", sets[k]}});
        } catch (const ces::error& e) {
          std::fprintf(stderr, "child: %s\n", e.what());
          ::_exit(3);
        }
        const char c = char('0' + k);
        if (::write(fds[1], &c, 1) != 1) ::_exit(4);
      }
    }
    ::close(fds[1]);
    // Kill somewhere in the first few saves: 0.1 to 3.1 save periods in, varied per round.
    const double frac = 0.1 + 3.0 * double((round * 7) % rounds) / double(rounds);
    std::this_thread::sleep_for(std::chrono::microseconds(long(frac * save_ms * 1000.0)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (!WIFSIGNALED(status) || WTERMSIG(status) != SIGKILL)
      return fail("the child ended on its own (status " + std::to_string(status) + ")");

    // What the child reported finished.
    int reported = last, saves = 0;
    char c;
    while (::read(fds[0], &c, 1) == 1) {
      reported = c - '0';
      ++saves;
    }
    ::close(fds[0]);
    const int writing = 1 - reported; // the save in flight when the kill came

    int temporaries = 0, refused_temporaries = 0;
    std::uintmax_t temp_bytes = 0;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename() != "weights.json") {
        ++temporaries;
        temp_bytes = fs::file_size(e.path());
        // A part-written temporary is itself refused as truncated, should anyone load it.
        if (temp_bytes == 0) ++refused_temporaries; // nothing flushed yet
        if (temp_bytes > 0) {
          auto probe = make(4);
          try {
            // Loads only if the kill came after it was complete, just before the rename.
            ces::load_weights(e.path().string(), {{"net", probe.get()}});
            if (!same(*probe, *sets[writing]))
              return fail("a temporary file loaded with content that was never saved");
          } catch (const ces::error& err) {
            ++refused_temporaries;
            if (!std::strstr(err.what(), "truncated"))
              return fail(std::string("a part-written temporary gave: ") + err.what());
          }
        }
        fs::remove(e.path());
      }
    const std::uintmax_t file_bytes = fs::file_size(path);
    if (temporaries > 0) ++interrupted;
    partial += refused_temporaries;

    auto loaded = make(3);
    try {
      ces::load_weights(path, {{"net", loaded.get()}});
    } catch (const ces::error& e) {
      return fail(std::string("round ") + std::to_string(round) +
                  ": the file does not load: " + e.what());
    }
    int holds = -1;
    if (same(*loaded, *sets[reported]))
      holds = reported;
    else if (same(*loaded, *sets[writing]))
      holds = writing;
    else
      return fail("round " + std::to_string(round) + ": the file is neither complete save");
    const std::string temp_text = temporaries ? "yes, " + std::to_string(temp_bytes) + " of " +
                                                    std::to_string(file_bytes) + " bytes"
                                              : std::string("no");
    std::printf("round %2d: killed after %.1f ms (%d saves finished), temporary left: %s; file "
                "holds %s (%s)\n",
                round, frac * save_ms, saves, temp_text.c_str(), holds ? "B" : "A",
                holds == reported ? "the last finished save" : "the save in flight, renamed");
    found_b += holds == 1;
    last = holds;
  }
  std::printf("one save takes %.1f ms; %d of %d kills interrupted a save in the middle (a "
              "temporary file was left, %d of them part-written and refused as truncated or "
              "empty); the file always loaded as one "
              "complete save\n",
              save_ms, interrupted, rounds, partial);
  fs::remove_all(dir);
  if (interrupted == 0) return fail("no kill landed during a save: the test proved nothing");
  if (found_b == 0) return fail("no save ever completed in the child");
  return 0;
}
