// Weight files: bit-exact round trips, the documented format and checksum, and every refusal —
// each checking the message, that the file's bytes are unchanged and that no parameter changed.
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "weight_files_support.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using json = nlohmann::json;

using namespace ces_test;

namespace {

// The checksum as docs/learning.md describes it, written independently of weights.cpp.
struct fnv {
  std::uint64_t h = 14695981039346656037ULL;
  void byte(unsigned char c) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  void u64(std::uint64_t x) {
    for (int k = 0; k < 8; ++k) byte(static_cast<unsigned char>((x >> (8 * k)) & 0xff));
  }
  void str(const std::string& s) {
    u64(s.size());
    for (char c : s) byte(static_cast<unsigned char>(c));
  }
};

std::string documented_checksum(const json& doc) {
  fnv f;
  f.u64(doc["approximators"].size());
  for (const auto& e : doc["approximators"]) {
    // (Tolerant of the damaged entries the tests make: those are refused before the checksum.)
    f.str(e.contains("name") && e["name"].is_string() ? e["name"].get<std::string>() : "");
    f.str(e.contains("kind") && e["kind"].is_string() ? e["kind"].get<std::string>() : "");
    const json shape = e.contains("shape") ? e["shape"] : json::array();
    f.u64(shape.size());
    for (const auto& s : shape) f.u64(s.is_number() ? s.get<std::uint64_t>() : 0);
    const json params = e.contains("parameters") ? e["parameters"] : json::array();
    f.u64(params.size());
    for (const auto& p : params) {
      const double x = p.is_number() ? p.get<double>() : std::numeric_limits<double>::quiet_NaN();
      std::uint64_t b;
      std::memcpy(&b, &x, 8);
      f.u64(b);
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(f.h));
  return buf;
}

// Rewrites a file from an edited document with a correct checksum, so that a load gets past the
// integrity check and meets the problem the test is about.
void write_with_checksum(const std::string& path, json doc) {
  doc["checksum"] = documented_checksum(doc);
  write_bytes(path, doc.dump(2));
}

std::unique_ptr<ces::approximator> net(std::size_t in, std::size_t hid, std::size_t out,
                                       unsigned long long seed) {
  return ces::make_approximator(ces::twoLayerNeuronet, in, out, {hid}, seed);
}
std::unique_ptr<ces::approximator> lin(std::size_t in, std::size_t out, unsigned long long seed) {
  return ces::make_approximator(ces::linear, in, out, {}, seed);
}

// Loading must throw ces::error whose message names the file and contains every `needle`, and
// leave both the file's bytes and every parameter of `fas` exactly as they were.
void expect_refused(const std::string& path, const std::vector<ces::named_approximator>& fas,
                    const std::vector<std::string>& needles) {
  const bool existed = fs::exists(path);
  const std::string before = existed ? bytes_of(path) : std::string();
  std::vector<std::vector<std::uint64_t>> params;
  for (const auto& n : fas) params.push_back(n.fa ? bits_of(*n.fa) : std::vector<std::uint64_t>{});
  std::string message;
  try {
    ces::load_weights(path, fas);
    FAIL("load_weights accepted " << path);
  } catch (const ces::error& e) {
    message = e.what();
  }
  INFO("message: " << message);
  CHECK_THAT(message, Contains(path));
  for (const auto& s : needles) CHECK_THAT(message, Contains(s));
  CHECK(fs::exists(path) == existed);
  if (existed) CHECK(bytes_of(path) == before);
  for (std::size_t k = 0; k < fas.size(); ++k)
    if (fas[k].fa) CHECK(bits_of(*fas[k].fa) == params[k]);
}

} // namespace

TEST_CASE("weights round-trip bit-exactly, extreme values included", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(5, 7, 3, 1), b = lin(4, 2, 2);
  // Random bit patterns (finite ones), plus the awkward values.
  std::mt19937_64 g(99);
  for (double& x : a->parameters()) {
    double y;
    do {
      const std::uint64_t r = g();
      std::memcpy(&y, &r, 8);
    } while (!std::isfinite(y));
    x = y;
  }
  const double specials[] = {0.0,
                             -0.0,
                             std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::epsilon(),
                             1.0,
                             0.1};
  auto pb = b->parameters();
  for (std::size_t k = 0; k < pb.size(); ++k) pb[k] = specials[k % std::size(specials)];

  const std::string path = d.file("w.json");
  ces::save_weights(path, {{"net", a.get()}, {"head", b.get()}});
  auto a2 = net(5, 7, 3, 50), b2 = lin(4, 2, 51);
  ces::load_weights(path, {{"head", b2.get()}, {"net", a2.get()}}); // order does not matter
  CHECK(bits_of(*a2) == bits_of(*a));
  CHECK(bits_of(*b2) == bits_of(*b));
  CHECK(std::signbit(b2->parameters()[1])); // -0.0 stays negative
  // A second save of the same content gives the same bytes; a save leaves no temporary behind.
  const std::string first = bytes_of(path);
  ces::save_weights(path, {{"net", a2.get()}, {"head", b2.get()}});
  CHECK(bytes_of(path) == first);
  CHECK(d.entries() == 1);
  // Loading never writes the file.
  ces::load_weights(path, {{"net", a2.get()}, {"head", b2.get()}});
  CHECK(bytes_of(path) == first);
}

TEST_CASE("many random doubles round-trip through the text form", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = lin(100, 99, 3); // 9999 parameters
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> e(-300, 300);
  for (double& x : a->parameters())
    x = (g() % 2 ? 1 : -1) * std::pow(10.0, e(g)) * 1.2345678901234567;
  ces::save_weights(d.file("w.json"), {{"a", a.get()}});
  auto b = lin(100, 99, 4);
  ces::load_weights(d.file("w.json"), {{"a", b.get()}});
  CHECK(bits_of(*b) == bits_of(*a));
}

TEST_CASE("the file is the documented readable JSON with a documented checksum", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(3, 4, 2, 1), b = lin(2, 1, 2);
  ces::save_weights(d.file("w.json"), {{"turn", a.get()}, {"speed", b.get()}});
  const std::string text = bytes_of(d.file("w.json"));
  const json doc = json::parse(text);
  CHECK(doc["format"] == "ces-weights");
  CHECK(doc["version"] == 1);
  REQUIRE(doc["approximators"].size() == 2);
  const auto& e0 = doc["approximators"][0];
  CHECK(e0["name"] == "turn");
  CHECK(e0["kind"] == "twoLayerNeuronet");
  CHECK(e0["shape"] == json::array({3, 4, 2}));
  CHECK(e0["parameters"].size() == a->parameters().size());
  CHECK(e0["parameters"][0].get<double>() == a->parameters()[0]);
  CHECK(doc["approximators"][1]["kind"] == "linear");
  CHECK(doc["approximators"][1]["shape"] == json::array({2, 1}));
  CHECK(doc["checksum"] == documented_checksum(doc));
  // Readable: one field per line, parameters eight to a line.
  CHECK_THAT(text, Contains("\n      \"name\": \"turn\",\n"));
  CHECK(std::count(text.begin(), text.end(), '\n') > 10);
}

TEST_CASE("refused: unreadable, empty, bad JSON, truncated, not a weight file", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(3, 4, 2, 1);
  const std::vector<ces::named_approximator> fas{{"net", a.get()}};
  expect_refused(d.file("missing.json"), fas, {"cannot be read", "No such file"});
  fs::create_directories(d.file("dir.json"));
  expect_refused(d.file("dir.json"), fas, {"cannot be read", "not a regular file"});
  write_bytes(d.file("empty.json"), "");
  expect_refused(d.file("empty.json"), fas, {"empty"});
  write_bytes(d.file("bad.json"), "{ \"format\": ces-weights }");
  expect_refused(d.file("bad.json"), fas, {"not valid JSON"});

  auto other = net(3, 4, 2, 2);
  ces::save_weights(d.file("w.json"), {{"net", other.get()}});
  const std::string good = bytes_of(d.file("w.json"));
  for (std::size_t cut : {good.size() - 2, good.size() / 2, std::size_t(10)}) {
    write_bytes(d.file("cut.json"), good.substr(0, cut));
    expect_refused(d.file("cut.json"), fas, {"truncated"});
  }
  write_bytes(d.file("array.json"), "[1, 2, 3]");
  expect_refused(d.file("array.json"), fas, {"not a CES weight file"});
  json doc = json::parse(good);
  doc["format"] = "something-else";
  write_bytes(d.file("tag.json"), doc.dump());
  expect_refused(d.file("tag.json"), fas, {"not a CES weight file"});
  doc = json::parse(good);
  doc["version"] = 2;
  write_bytes(d.file("v2.json"), doc.dump());
  expect_refused(d.file("v2.json"), fas, {"unsupported format version 2"});
  doc = json::parse(good);
  doc.erase("checksum");
  write_bytes(d.file("nosum.json"), doc.dump());
  expect_refused(d.file("nosum.json"), fas, {"\"checksum\""});
}

TEST_CASE("refused: a checksum mismatch (one digit changed, one entry edited)", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto saved = net(3, 4, 2, 1), a = net(3, 4, 2, 2);
  const std::vector<ces::named_approximator> fas{{"net", a.get()}};
  ces::save_weights(d.file("w.json"), {{"net", saved.get()}});
  std::string text = bytes_of(d.file("w.json"));
  // Change one digit of one parameter.
  const std::size_t at = text.find("\"parameters\": [");
  REQUIRE(at != std::string::npos);
  const std::size_t digit = text.find_first_of("123456789", at + 20);
  text[digit] = text[digit] == '9' ? '8' : char(text[digit] + 1);
  write_bytes(d.file("w.json"), text);
  expect_refused(d.file("w.json"), fas, {"checksum mismatch", "damaged"});
  // An edit of the file's JSON structure that keeps it valid: still refused.
  json doc = json::parse(bytes_of(d.file("w.json")));
  doc["approximators"][0]["name"] = "net2";
  write_bytes(d.file("w.json"), doc.dump());
  expect_refused(d.file("w.json"), fas, {"checksum mismatch"});
}

TEST_CASE("refused: missing name, unknown name, kind, shape, parameter count", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto fa = net(3, 4, 2, 1), fb = lin(2, 2, 2);
  ces::save_weights(d.file("a.json"), {{"a", fa.get()}});
  ces::save_weights(d.file("ab.json"), {{"a", fa.get()}, {"b", fb.get()}});

  auto a = net(3, 4, 2, 10), b = lin(2, 2, 11);
  // The program declares b, the file lacks it.
  expect_refused(d.file("a.json"), {{"a", a.get()}, {"b", b.get()}},
                 {"approximator 'b' is missing from the file"});
  // The file has b, the program does not declare it.
  expect_refused(d.file("ab.json"), {{"a", a.get()}},
                 {"approximator 'b' that the program does not declare"});
  // Another kind under the same name.
  auto a_lin = lin(3, 2, 12);
  expect_refused(d.file("a.json"), {{"a", a_lin.get()}},
                 {"'a' is a twoLayerNeuronet in the file but a linear in the program"});
  // Another shape.
  auto a_wide = net(3, 5, 2, 13);
  expect_refused(d.file("a.json"), {{"a", a_wide.get()}},
                 {"'a' has shape [3, 4, 2] in the file but [3, 5, 2] in the program"});
  // The right shape but a parameter missing (checksum recomputed, so only the count is wrong).
  json doc = json::parse(bytes_of(d.file("a.json")));
  doc["approximators"][0]["parameters"].erase(0);
  write_with_checksum(d.file("count.json"), doc);
  expect_refused(d.file("count.json"), {{"a", a.get()}},
                 {"'a' has 25 parameters in the file but 26 in the program"});
  // Validate all, then write all: a good entry is not loaded when another one is bad.
  auto b_wide = lin(2, 3, 14);
  expect_refused(d.file("ab.json"), {{"a", a.get()}, {"b", b_wide.get()}},
                 {"'b' has shape [2, 2] in the file but [2, 3] in the program"});
  // Several problems are all named.
  expect_refused(d.file("ab.json"), {{"a", a_wide.get()}, {"c", b.get()}},
                 {"'a' has shape", "'c' is missing", "'b' that the program does not declare"});
}

TEST_CASE("refused: non-finite values and malformed entries", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto saved = net(3, 4, 2, 1), a = net(3, 4, 2, 2);
  const std::vector<ces::named_approximator> fas{{"a", a.get()}};
  ces::save_weights(d.file("w.json"), {{"a", saved.get()}});
  const std::string good = bytes_of(d.file("w.json"));

  // A number too large for a double (reads as infinity), in place of the first parameter.
  std::string text = good;
  const std::size_t at = text.find("\"parameters\": [\n") + 16;
  const std::size_t start = text.find_first_not_of(' ', at), end = text.find(',', start);
  text.replace(start, end - start, "1e999");
  write_bytes(d.file("inf.json"), text);
  expect_refused(d.file("inf.json"), fas,
                 {"approximator 'a'", "parameter 0 is not a finite number"});

  json doc = json::parse(good);
  doc["approximators"][0]["parameters"][3] = nullptr; // how JSON writers print NaN
  write_with_checksum(d.file("null.json"), doc);
  expect_refused(d.file("null.json"), fas,
                 {"approximator 'a'", "parameter 3 is null, not a finite number"});

  doc = json::parse(good);
  doc["approximators"][0]["parameters"][2] = "0.5";
  write_with_checksum(d.file("string.json"), doc);
  expect_refused(d.file("string.json"), fas, {"parameter 2 is \"0.5\""});

  doc = json::parse(good);
  doc["approximators"][0].erase("name");
  write_with_checksum(d.file("noname.json"), doc);
  expect_refused(d.file("noname.json"), fas, {"entry 1 has no name"});

  doc = json::parse(good);
  doc["approximators"][0].erase("shape");
  write_bytes(d.file("noshape.json"), doc.dump());
  expect_refused(d.file("noshape.json"), fas, {"approximator 'a'", "\"shape\" is missing"});

  doc = json::parse(good);
  doc["approximators"][0]["shape"][1] = -4;
  write_with_checksum(d.file("negshape.json"), doc);
  expect_refused(d.file("negshape.json"), fas, {"approximator 'a'", "shape entry 1 (-4)"});

  doc = json::parse(good);
  doc["approximators"].push_back(doc["approximators"][0]);
  write_with_checksum(d.file("twice.json"), doc);
  expect_refused(d.file("twice.json"), fas, {"approximator 'a'", "occurs twice"});

  doc = json::parse(good);
  doc["approximators"][0]["comment"] = "hi";
  write_with_checksum(d.file("extra.json"), doc);
  expect_refused(d.file("extra.json"), fas, {"unexpected field \"comment\""});
}

TEST_CASE("refused: a bad list of approximators to load into", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(3, 4, 2, 1);
  ces::save_weights(d.file("w.json"), {{"a", a.get()}});
  expect_refused(d.file("w.json"), {{"a", a.get()}, {"a", a.get()}}, {"'a' is given twice"});
  expect_refused(d.file("w.json"), {{"", a.get()}}, {"has no name"});
  expect_refused(d.file("w.json"), {{"a", nullptr}}, {"'a' is null"});
}

TEST_CASE("a refused save leaves the previous file intact and no temporary behind", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(3, 4, 2, 1), b = net(3, 4, 2, 2);
  const std::string path = d.file("w.json");
  ces::save_weights(path, {{"a", a.get()}});
  const std::string before = bytes_of(path);

  b->parameters()[5] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(ces::save_weights(path, {{"a", b.get()}}),
                      Contains(path) && Contains("'a' has parameter 5 = nan") &&
                          Contains("file was not changed"));
  b->parameters()[5] = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(ces::save_weights(path, {{"a", b.get()}}), Contains("= inf"));
  b->parameters()[5] = 0.25;
  REQUIRE_THROWS_WITH(ces::save_weights(path, {{"a", b.get()}, {"a", a.get()}}),
                      Contains("'a' is given twice"));
  REQUIRE_THROWS_WITH(ces::save_weights(path, {{"a", nullptr}}), Contains("'a' is null"));
  REQUIRE_THROWS_WITH(ces::save_weights(path, {{"", b.get()}}), Contains("has no name"));
  CHECK(bytes_of(path) == before);
  CHECK(d.entries() == 1);

  // A directory that does not exist: an error naming the path, nothing created.
  const std::string nowhere = d.file("no/such/dir/w.json");
  REQUIRE_THROWS_WITH(ces::save_weights(nowhere, {{"a", a.get()}}),
                      Contains(nowhere) && Contains("cannot create"));
  CHECK(d.entries() == 1);
  // A directory where the file should be: the rename fails, the temporary is removed.
  fs::create_directories(d.file("isdir.json"));
  REQUIRE_THROWS_WITH(ces::save_weights(d.file("isdir.json"), {{"a", a.get()}}),
                      Contains("rename"));
  CHECK(d.entries() == 2);
  // And the good file still loads.
  auto c = net(3, 4, 2, 3);
  ces::load_weights(path, {{"a", c.get()}});
  CHECK(bits_of(*c) == bits_of(*a));
}

TEST_CASE("saving replaces the file and keeps its permissions", "[weights]") {
  scratch_dir d{"ces_learn_weights_"};
  auto a = net(2, 2, 1, 1), b = net(2, 2, 1, 2);
  const std::string path = d.file("w.json");
  ces::save_weights(path, {{"a", a.get()}});
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  ces::save_weights(path, {{"a", b.get()}});
  CHECK(fs::status(path).permissions() ==
        (fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read));
  auto c = net(2, 2, 1, 3);
  ces::load_weights(path, {{"a", c.get()}});
  CHECK(bits_of(*c) == bits_of(*b));
  // An empty list is a valid (empty) weight file.
  ces::save_weights(d.file("none.json"), {});
  ces::load_weights(d.file("none.json"), {});
  expect_refused(d.file("none.json"), {{"a", c.get()}}, {"'a' is missing"});
}
