// Weight files against damage, exhaustively (docs/reliability.md): the file truncated at
// every byte, every bit of it flipped one at a time, files that are not weight files at all, and
// a file written by another program. Each load is either refused -- a ces::error naming the file,
// the file's bytes unchanged and no parameter changed -- or, where the damage left a document
// with the same content (trailing whitespace cut off, a digit change that reads back as the same
// double), loads exactly the saved parameters. A damaged file never loads other weights.
// (test_weights.cpp has the refusal messages one by one; kill_save.cpp the interrupted save.)
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "weight_files_support.hpp"

namespace fs = std::filesystem;

using namespace ces_test;

namespace {

enum class outcome { refused, same_weights };

// Loads `path` into `fa` (whose parameters differ from the saved ones) and says what happened;
// fails the test on anything else: another exception, a message without the file's name, the
// file changed, or parameters that are neither the old ones nor exactly the saved ones.
outcome load_damaged(const std::string& path, ces::approximator& fa, const std::string& name,
                     const std::vector<std::uint64_t>& saved, const std::string& what) {
  const std::string before = bytes_of(path);
  const std::vector<std::uint64_t> old = bits_of(fa);
  REQUIRE(old != saved);
  outcome o;
  std::string message;
  try {
    ces::load_weights(path, {{name, &fa}});
    o = outcome::same_weights;
  } catch (const ces::error& e) {
    o = outcome::refused;
    message = e.what();
  }
  INFO(what << ": " << (o == outcome::refused ? "refused: " + message : std::string("loaded")));
  if (o == outcome::refused) {
    REQUIRE(message.find(path) != std::string::npos);
    REQUIRE(message.find("nothing was loaded") != std::string::npos);
    REQUIRE(bits_of(fa) == old);
  } else {
    REQUIRE(bits_of(fa) == saved);
    // put the old parameters back for the next load
    std::memcpy(fa.parameters().data(), old.data(), old.size() * sizeof(double));
  }
  REQUIRE(bytes_of(path) == before);
  return o;
}

bool only_whitespace(const std::string& s) {
  return s.find_first_not_of(" \t\r\n") == std::string::npos;
}

} // namespace

TEST_CASE("a weight file truncated at every byte is refused (or is the same document)",
          "[weights][robust]") {
  scratch_dir d{"ces_weights_robust_"};
  auto saved = ces::make_approximator(ces::twoLayerNeuronet, 3, 2, {4}, 1);
  auto fa = ces::make_approximator(ces::twoLayerNeuronet, 3, 2, {4}, 2);
  const std::string good_path = d.file("good.json");
  ces::save_weights(good_path, {{"net", saved.get()}});
  const std::string good = bytes_of(good_path);
  const auto want = bits_of(*saved);
  const std::string path = d.file("w.json");
  std::size_t refused = 0;
  for (std::size_t cut = 0; cut < good.size(); ++cut) {
    write_bytes(path, good.substr(0, cut));
    const outcome o = load_damaged(path, *fa, "net", want, "cut at " + std::to_string(cut));
    if (o == outcome::refused)
      ++refused;
    else
      CHECK(only_whitespace(good.substr(cut))); // only trailing whitespace may be missing
  }
  CHECK(refused >= good.size() - 2);
  // the intact file loads
  ces::load_weights(good_path, {{"net", fa.get()}});
  CHECK(bits_of(*fa) == want);
  CHECK(d.entries() == 2);
}

TEST_CASE("every single bit flip of a weight file is refused (or reads as the same weights)",
          "[weights][robust]") {
  scratch_dir d{"ces_weights_robust_"};
  // A small file so that all 8 bits of every byte can be tried.
  auto saved = ces::make_approximator(ces::linear, 2, 2, {}, 1);
  auto fa = ces::make_approximator(ces::linear, 2, 2, {}, 2);
  const std::string good_path = d.file("good.json");
  ces::save_weights(good_path, {{"lin", saved.get()}});
  const std::string good = bytes_of(good_path);
  const auto want = bits_of(*saved);
  const std::string path = d.file("w.json");
  std::size_t refused = 0, tried = 0;
  for (std::size_t at = 0; at < good.size(); ++at)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
      write_bytes(path, bad);
      ++tried;
      if (load_damaged(path, *fa, "lin", want,
                       "byte " + std::to_string(at) + " bit " + std::to_string(bit)) ==
          outcome::refused)
        ++refused;
    }
  // Only a changed last digit that reads back as the same double may load (same weights).
  INFO(refused << " of " << tried << " flips refused");
  CHECK(refused * 100 >= tried * 99);
}

TEST_CASE("bit flips all over a larger weight file are refused (or read as the same weights)",
          "[weights][robust]") {
  scratch_dir d{"ces_weights_robust_"};
  auto saved = ces::make_approximator(ces::twoLayerNeuronet, 24, 3, {16}, 7);
  auto fa = ces::make_approximator(ces::twoLayerNeuronet, 24, 3, {16}, 8);
  const std::string path = d.file("w.json");
  ces::save_weights(path, {{"netSonar", saved.get()}});
  const std::string good = bytes_of(path);
  const auto want = bits_of(*saved);
  std::size_t refused = 0, tried = 0;
  for (std::size_t at = 0; at < good.size(); at += 3) { // every third byte, one bit each
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << (at % 8)));
    write_bytes(path, bad);
    ++tried;
    if (load_damaged(path, *fa, "netSonar", want, "byte " + std::to_string(at)) == outcome::refused)
      ++refused;
  }
  INFO(refused << " of " << tried << " flips refused");
  CHECK(refused * 100 >= tried * 99);
}

TEST_CASE("files that are not weight files are refused and left as they are", "[weights][robust]") {
  scratch_dir d{"ces_weights_robust_"};
  auto fa = ces::make_approximator(ces::linear, 2, 2, {}, 2);
  auto saved = ces::make_approximator(ces::linear, 2, 2, {}, 1);
  const auto want = bits_of(*saved);
  const std::string elf("\x7f"
                        "ELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0\x3e\0",
                        20);
  const std::vector<std::pair<std::string, std::string>> foreign = {
      {"report.json", R"({"program": "mail", "time": 1200, "delivered": 14, "collisions": 0})"},
      {"trace.jsonl", "{\"t\": 0.1, \"x\": 1.0}\n{\"t\": 0.2, \"x\": 1.1}\n"},
      {"robot.ces", "main(){\n  prob<double> x = UNIFORM1D(0.0, 1.0);\n}\n"},
      {"binary", elf},
      {"nul.json", std::string("{\"format\": \"ces-weights\"\0}", 27)},
      {"bom.json", "\xef\xbb\xbf"
                   "[]"},
      {"number.json", "42"},
      {"string.json", "\"ces-weights\""},
      {"null.json", "null"},
      {"spaces.json", "   \n\t  \n"},
      {"deep.json", std::string(10000, '[') + std::string(10000, ']')},
  };
  for (const auto& [name, text] : foreign) {
    const std::string path = d.file(name);
    write_bytes(path, text);
    CHECK(load_damaged(path, *fa, "lin", want, name) == outcome::refused);
  }
}

TEST_CASE("a weight file of another program is refused and left as it is", "[weights][robust]") {
  scratch_dir d{"ces_weights_robust_"};
  // Another program: other names, kinds and shapes (its file is valid, only not for us).
  auto other_turn = ces::make_approximator(ces::twoLayerNeuronet, 24, 1, {8}, 3);
  auto other_speed = ces::make_approximator(ces::linear, 24, 1, {}, 4);
  const std::string path = d.file("other.json");
  ces::save_weights(path, {{"turn_cmd", other_turn.get()}, {"speed", other_speed.get()}});
  auto ours = ces::make_approximator(ces::twoLayerNeuronet, 24, 3, {16}, 5);
  auto saved = ces::make_approximator(ces::twoLayerNeuronet, 24, 3, {16}, 6);
  CHECK(load_damaged(path, *ours, "netSonar", bits_of(*saved), "another program") ==
        outcome::refused);
  // the same name but another shape: also refused
  CHECK(load_damaged(path, *ours, "turn_cmd", bits_of(*saved), "same name, other shape") ==
        outcome::refused);
  // and weight_store (what --weights uses) refuses a damaged file as well, naming it
  std::string text = bytes_of(path);
  text.resize(text.size() / 2);
  write_bytes(path, text);
  try {
    ces::weight_store store(path);
    FAIL("weight_store accepted a truncated file");
  } catch (const ces::error& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
  }
  CHECK(bytes_of(path) == text);
}
