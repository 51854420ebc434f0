// The labelled CSV reader and the predictions writer (ces/datasets.hpp): what they accept, and
// that every malformed input is refused with a message naming the file and the line.
#include <ces/datasets.hpp>
#include <ces/error.hpp>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

using ces::datasets::read_labelled_csv;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> classes = {"Move-Forward", "Sharp-Right-Turn", "Slight-Right-Turn",
                                          "Slight-Left-Turn"};

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ces_datasets_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string write_text(const std::string& name, const std::string& text) {
  const fs::path p = scratch(name);
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string write_gzip(const std::string& name, const std::string& text) {
  const fs::path p = scratch(name);
  gzFile f = gzopen(p.c_str(), "wb");
  REQUIRE(f != nullptr);
  REQUIRE(gzwrite(f, text.data(), static_cast<unsigned>(text.size())) == int(text.size()));
  REQUIRE(gzclose(f) == Z_OK);
  return p.string();
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Three features, two classes.
const std::string good = "0.5,1,2.25,Move-Forward\n"
                         "3,4e-1, 5 ,Slight-Left-Turn\n";

std::string message_of(const std::string& path, std::size_t features = 3) {
  try {
    read_labelled_csv(path, features, classes);
  } catch (const ces::error& e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

TEST_CASE("a labelled CSV file is read row by row, plain or gzip", "[datasets]") {
  for (const std::string& path : {write_text("good.csv", good), write_gzip("good.csv.gz", good),
                                  write_text("crlf.csv", "0.5,1,2.25,Move-Forward\r\n"
                                                         "3,4e-1, 5 ,Slight-Left-Turn")}) {
    const auto t = read_labelled_csv(path, 3, classes);
    REQUIRE(t.size() == 2);
    CHECK(t.rows[0] == std::vector<double>{0.5, 1.0, 2.25});
    CHECK(t.rows[1] == std::vector<double>{3.0, 0.4, 5.0});
    CHECK(t.labels == std::vector<int>{0, 3});
    CHECK(t.lines == std::vector<long>{1, 2});
    CHECK(t.classes == classes);
  }
}

TEST_CASE("the project's wall-following data reads whole", "[datasets]") {
  const auto t = read_labelled_csv(CES_WALL_FOLLOWING_CSV, 24, classes);
  REQUIRE(t.size() == 5456);
  int count[4] = {0, 0, 0, 0};
  for (int l : t.labels) ++count[l];
  CHECK(count[0] == 2205);
  CHECK(count[1] == 2097);
  CHECK(count[2] == 826);
  CHECK(count[3] == 328);
  CHECK(t.rows[0][0] == 0.438);
  CHECK(t.rows[0][23] == 0.429);
}

TEST_CASE("a malformed row is refused, naming the file and the line", "[datasets]") {
  struct bad {
    const char* what;
    std::string text;
    std::string message; // after "PATH:"
  };
  const std::vector<bad> cases = {
      {"too few columns", good + "1,2,Move-Forward\n",
       "3: 3 columns, expected 4 (3 numbers and a label)"},
      {"too many columns", "1,2,3,4,Move-Forward\n",
       "1: 5 columns, expected 4 (3 numbers and a label)"},
      {"not a number", good + "1,x2,3,Move-Forward\n", "3: column 2 is 'x2', not a finite number"},
      {"trailing characters", "1,2,3.5m,Move-Forward\n",
       "1: column 3 is '3.5m', not a finite number"},
      {"empty field", "1,,3,Move-Forward\n", "1: column 2 is '', not a finite number"},
      {"not finite", "1,inf,3,Move-Forward\n", "1: column 2 is 'inf', not a finite number"},
      {"nan", "nan,2,3,Move-Forward\n", "1: column 1 is 'nan', not a finite number"},
      {"unknown label", good + good + "1,2,3,Reverse\n",
       "5: unknown label 'Reverse' (the labels are Move-Forward, Sharp-Right-Turn, "
       "Slight-Right-Turn, Slight-Left-Turn)"},
      {"label in the wrong case", "1,2,3,move-forward\n", "1: unknown label 'move-forward'"},
      {"empty line", "1,2,3,Move-Forward\n\n1,2,3,Move-Forward\n", "2: an empty line"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    for (const std::string& path :
         {write_text("bad.csv", c.text), write_gzip("bad.csv.gz", c.text)}) {
      const std::string m = message_of(path);
      CHECK_THAT(m, Catch::StartsWith(path + ":" + c.message));
    }
  }
}

TEST_CASE("a file that cannot be read or holds no rows is refused, naming it", "[datasets]") {
  const std::string missing = scratch("missing.csv").string();
  CHECK_THAT(message_of(missing),
             Catch::StartsWith("cannot read the data file '" + missing + "' (No such file"));
  const std::string empty = write_text("empty.csv", "");
  CHECK(message_of(empty) == "the data file '" + empty + "' has no rows");
  // A gzip stream cut short: zlib reads up to the cut; the end of the stream is checked.
  const std::string whole = read_bytes(write_gzip("whole.csv.gz", good + good + good));
  const std::string cut = write_text("cut.csv.gz", whole.substr(0, whole.size() - 6));
  CHECK_THAT(message_of(cut), Catch::StartsWith("cannot read the data file '" + cut + "'"));
  CHECK_THAT(message_of(write_text("f0.csv", good), 0),
             Catch::Contains("a labelled row needs at least one number"));
  CHECK_THROWS_WITH(read_labelled_csv(write_text("dup.csv", good), 3, {"A", "A"}),
                    Catch::Contains("class name 'A' given twice"));
}

TEST_CASE("predictions are saved as JSON, and bad ones refused with the old file kept",
          "[datasets]") {
  const std::string path = scratch("predictions.json").string();
  ces::datasets::predictions p{{"a", "b"}, {0, 1}, {{0.75, 0.25}, {0.125, 0.875}}, 1.5, 20.0};
  ces::datasets::save_predictions(path, p);
  const std::string saved = read_bytes(path);
  const auto j = nlohmann::json::parse(saved);
  CHECK(j.at("classes") == nlohmann::json({"a", "b"}));
  CHECK(j.at("labels") == nlohmann::json({0, 1}));
  CHECK(j.at("probabilities").at(1).at(1).get<double>() == 0.875);
  CHECK(j.at("train_s").get<double>() == 1.5);
  CHECK(j.at("predict_us").get<double>() == 20.0);

  auto refused = [&](ces::datasets::predictions q, const std::string& why) {
    CHECK_THROWS_WITH(ces::datasets::save_predictions(path, q), Catch::Contains(why));
    CHECK(read_bytes(path) == saved);
  };
  auto q = p;
  q.labels = {0, 2};
  refused(q, "row 1 has label 2, not 0 to 1");
  q = p;
  q.probabilities[0] = {0.5};
  refused(q, "row 0 has 1 probabilities for 2 classes");
  q = p;
  q.probabilities[1][0] = -0.1;
  refused(q, "row 1 has probability -0.1, not in [0, 1]");
  q = p;
  q.probabilities.pop_back();
  refused(q, "1 rows of probabilities for 2 labels");
}
