// Occupancy grids and map_server files: the helpers, the YAML + PGM round trip, hand-written
// P2 / P5 / PNG images, and every error case (the message names the file and the line).
#include <ces/error.hpp>
#include <ces/localization.hpp>

#include <png.h>

#include <cstring>
#include <random>

#include "support.hpp"

using Catch::Matchers::Contains;
using ces::occupancy_grid;
using loc_test::temp_dir;

namespace {

occupancy_grid random_map(std::size_t w, std::size_t h, unsigned seed) {
  occupancy_grid m;
  m.resolution = 0.05;
  m.origin = {-3.25, 1.125, 0.0};
  m.width = w;
  m.height = h;
  std::mt19937 rng(seed);
  const std::int8_t values[] = {occupancy_grid::unknown, occupancy_grid::free,
                                occupancy_grid::occupied};
  for (std::size_t i = 0; i < w * h; ++i) m.cells.push_back(values[rng() % 3]);
  return m;
}

bool same(const occupancy_grid& a, const occupancy_grid& b) {
  return a.resolution == b.resolution && a.origin == b.origin && a.width == b.width &&
         a.height == b.height && a.cells == b.cells;
}

std::string message_of(const std::string& yaml) {
  try {
    ces::read_map(yaml);
  } catch (const ces::error& e) {
    return e.what();
  }
  return "no error";
}

const std::string good_yaml = "image: m.pgm\n"
                              "resolution: 0.1\n"
                              "origin: [1.5, -2.0, 0.0]\n"
                              "negate: 0\n"
                              "occupied_thresh: 0.65\n"
                              "free_thresh: 0.196\n";

// A 3 x 2 P2 image: the top row (first in the file) black, white, unknown gray.
const std::string p2_image = "P2\n# a comment\n3 2\n255\n0 254 205\n255 128 10\n";

} // namespace

TEST_CASE("grid helpers: cells of world points, centres, free cells", "[map]") {
  occupancy_grid m;
  m.resolution = 0.5;
  m.origin = {-1.0, 2.0, 0.0};
  m.width = 4;
  m.height = 3;
  m.cells = {0, 100, -1, 0, /**/ 0, 0, 0, 0, /**/ -1, -1, 100, 0};
  std::size_t ix = 99, iy = 99;
  REQUIRE(m.cell_of(-1.0, 2.0, ix, iy));
  CHECK((ix == 0 && iy == 0));
  REQUIRE(m.cell_of(0.99, 3.49, ix, iy));
  CHECK((ix == 3 && iy == 2));
  REQUIRE(m.cell_of(-0.5, 2.5, ix, iy)); // on the lines: the cell above and to the right
  CHECK((ix == 1 && iy == 1));
  CHECK_FALSE(m.cell_of(1.0, 2.5, ix, iy));
  CHECK_FALSE(m.cell_of(0.0, 3.5, ix, iy));
  CHECK_FALSE(m.cell_of(-1.01, 2.5, ix, iy));
  CHECK_FALSE(m.cell_of(0.0, std::nan(""), ix, iy));
  CHECK(m.centre(1, 2) == ces::point2d{-0.25, 3.25});
  CHECK(m.is_occupied(1, 0));
  CHECK(m.is_free(0, 0));
  CHECK_FALSE(m.is_free(2, 0));
  CHECK_FALSE(m.is_occupied(2, 0));
  auto cells = ces::free_cells(m);
  REQUIRE(cells.size() == 7);
  CHECK(cells[0] == ces::pose2d{-0.75, 2.25, 0.0});
  CHECK(cells[1] == ces::pose2d{0.75, 2.25, 0.0});
  CHECK(cells[6] == ces::pose2d{0.75, 3.25, 0.0});
}

TEST_CASE("write_map then read_map gives the map back exactly", "[map]") {
  temp_dir dir;
  auto map = random_map(37, 23, 7);
  auto yaml = dir.file("room.yaml");
  ces::write_map(map, yaml);
  CHECK(same(ces::read_map(yaml), map));

  // The PGM is map_saver's: P5, top row first, 0 occupied, 254 free, 205 unknown.
  std::string pgm = loc_test::read_bytes(dir.file("room.pgm"));
  const std::string header = "P5\n37 23\n255\n";
  REQUIRE(pgm.size() == header.size() + 37 * 23);
  CHECK(pgm.substr(0, header.size()) == header);
  for (std::size_t r = 0; r < 23; ++r)
    for (std::size_t c = 0; c < 37; ++c) {
      auto v = static_cast<unsigned char>(pgm[header.size() + r * 37 + c]);
      std::int8_t cell = map.at(c, 22 - r);
      CHECK(v == (cell == occupancy_grid::occupied ? 0 : cell == occupancy_grid::free ? 254 : 205));
    }
  CHECK_THAT(loc_test::read_bytes(yaml),
             Contains("image: 'room.pgm'\n") && Contains("origin: [-3.25, 1.125, 0]\n"));

  // Written again over the old files, with a resolution that is not a short decimal.
  map.resolution = 0.1 / 3;
  map.origin = {1.0 / 3, -2.0 / 7, 0.0};
  ces::write_map(map, yaml);
  CHECK(same(ces::read_map(yaml), map));
}

TEST_CASE("read_map: a P2 image, negate, and a P5 image with 16-bit pixels", "[map]") {
  temp_dir dir;
  loc_test::write_text(dir.file("m.pgm"), p2_image);
  auto yaml = loc_test::write_text(dir.file("m.yaml"), good_yaml + "mode: trinary\n");
  auto m = ces::read_map(yaml);
  CHECK(m.resolution == 0.1);
  CHECK(m.origin == ces::pose2d{1.5, -2.0, 0.0});
  REQUIRE((m.width == 3 && m.height == 2));
  // Row 1 (the top) is the image's first row; 128 is p = 0.498: unknown; 10 occupied.
  CHECK(m.cells == std::vector<std::int8_t>{0, -1, 100, 100, 0, -1});

  auto negated = good_yaml;
  negated.replace(negated.find("negate: 0"), 9, "negate: 1");
  loc_test::write_text(yaml, negated);
  // negate: v becomes 255 - v, so 205 (unknown above) is 50, occupied.
  CHECK(ces::read_map(yaml).cells == std::vector<std::int8_t>{100, -1, 0, 0, 100, 100});

  // maxval 1000: two bytes a pixel, big-endian; (1000 - v) / 1000 against the thresholds.
  std::string p5 = "P5 3 1 1000\n";
  for (unsigned v : {0u, 999u, 500u}) p5 += {char(v >> 8), char(v & 0xff)};
  loc_test::write_text(dir.file("m.pgm"), p5);
  loc_test::write_text(yaml, good_yaml);
  CHECK(ces::read_map(yaml).cells == std::vector<std::int8_t>{100, 0, -1});
}

TEST_CASE("read_map: a PNG image, the colour channels averaged", "[map]") {
  temp_dir dir;
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = 2;
  png.height = 2;
  png.format = PNG_FORMAT_RGB;
  // Top row: black, white; bottom row: (205, 205, 205), (30, 60, 90) whose mean 60 is occupied.
  const unsigned char pixels[] = {0, 0, 0, 255, 255, 255, 205, 205, 205, 30, 60, 90};
  REQUIRE(png_image_write_to_file(&png, dir.file("m.png").c_str(), 0, pixels, 0, nullptr));
  auto yaml = good_yaml;
  yaml.replace(yaml.find("m.pgm"), 5, "m.png");
  auto m = ces::read_map(loc_test::write_text(dir.file("m.yaml"), yaml));
  REQUIRE((m.width == 2 && m.height == 2));
  CHECK(m.cells == std::vector<std::int8_t>{-1, 100, 100, 0});
}

TEST_CASE("map YAML errors name the file and the line", "[map][errors]") {
  temp_dir dir;
  loc_test::write_text(dir.file("m.pgm"), p2_image);
  auto yaml = dir.file("m.yaml");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good_yaml;
    if (!from.empty()) text.replace(text.find(from), from.size(), to);
    loc_test::write_text(yaml, text);
    return message_of(yaml);
  };
  REQUIRE(with("", "") == "no error");
  CHECK_THAT(with("m.pgm", "gone.pgm"),
             Contains(yaml + ":1: expected the image 'gone.pgm'") && Contains("no such file"));
  CHECK_THAT(with("resolution: 0.1", "resolution: 0"),
             Contains(yaml + ":2: expected a resolution > 0 (metres per cell), found 0"));
  CHECK_THAT(with("resolution: 0.1", "resolution: -0.05"),
             Contains(yaml + ":2: expected a resolution > 0 (metres per cell), found -0.05"));
  CHECK_THAT(with("resolution: 0.1", "resolution: fine"),
             Contains(yaml + ":2: expected a number (metres per cell) for 'resolution', found "
                             "'fine'"));
  CHECK_THAT(with("free_thresh: 0.196\n", ""),
             Contains(yaml + ":1: expected the key 'free_thresh' in the map YAML, found none"));
  CHECK_THAT(with("negate: 0\n", ""), Contains(yaml + ":1: expected the key 'negate'"));
  CHECK_THAT(with("image: m.pgm\n", ""), Contains(yaml + ":1: expected the key 'image'"));
  CHECK_THAT(with("origin: [1.5, -2.0, 0.0]", "origin: [1.5, -2.0]"),
             Contains(yaml + ":3: expected 'origin' as [x, y, yaw]"));
  CHECK_THAT(with("origin: [1.5, -2.0, 0.0]", "origin: [1.5, -2.0, 0.5]"),
             Contains(yaml + ":3: expected origin yaw 0 (rotated maps are not supported), "
                             "found 0.5"));
  CHECK_THAT(with("origin: [1.5, -2.0, 0.0]", "origin: [1.5, x, 0.0]"),
             Contains(yaml + ":3: expected a number (y, metres) for 'origin', found 'x'"));
  CHECK_THAT(with("negate: 0", "negate: 2"), Contains(yaml + ":4: expected negate 0 or 1"));
  CHECK_THAT(with("free_thresh: 0.196", "free_thresh: 0.7"),
             Contains(yaml + ":6: expected 0 <= free_thresh <= occupied_thresh <= 1"));
  CHECK_THAT(with("free_thresh: 0.196", "free_thresh: 0.196\nmode: scale"),
             Contains(yaml + ":7: expected mode trinary (the only mode read), found 'scale'"));
  CHECK_THAT(with("origin: [1.5, -2.0, 0.0]", "origin: [1.5, -2.0, 0.0"),
             Contains(yaml + ":") && Contains("found invalid YAML"));
  CHECK_THAT(with("resolution: 0.1\n", "resolution: 0.1\n  bad: indent\n"),
             Contains(yaml + ":3: expected a map_server YAML, found invalid YAML"));
  loc_test::write_text(yaml, "- just\n- a list\n");
  CHECK_THAT(message_of(yaml), Contains(yaml + ":1: expected a map_server YAML (a mapping"));
  auto missing = dir.file("none.yaml");
  CHECK_THAT(message_of(missing), Contains(missing + ":0: cannot open the map YAML"));
}

TEST_CASE("map image errors name the image and the line", "[map][errors]") {
  temp_dir dir;
  auto yaml = loc_test::write_text(dir.file("m.yaml"), good_yaml);
  auto pgm = dir.file("m.pgm");
  auto with = [&](const std::string& image) {
    loc_test::write_text(pgm, image);
    return message_of(yaml);
  };
  CHECK_THAT(with("P5\n3 abc\n255\n"),
             Contains(pgm + ":2: expected a whole number for the height in the PGM, found 'abc'"));
  CHECK_THAT(with("P5\n# w h\n3 2\n255\n" + std::string(5, '\0')),
             Contains(pgm + ":4: expected 3 x 2 = 6 pixels (6 bytes) after the PGM header, found "
                            "5 bytes"));
  CHECK_THAT(with("P5\n3 2\n"),
             Contains(pgm + ":3: expected a whole number for the maximum gray value in the PGM, "
                            "found 'the end of the file'"));
  CHECK_THAT(with("P5\n0 2\n255\n"), Contains(pgm + ":3: expected a PGM of at least 1 x 1 pixels"));
  CHECK_THAT(with("P5\n1 1\n70000\n\n"),
             Contains(pgm + ":3: expected a PGM maximum gray value in 1..65535, found 70000"));
  CHECK_THAT(with("P2\n2 2\n255\n1 2\n3\n"),
             Contains(pgm + ":5: expected 2 x 2 = 4 pixels in the P2 PGM, found 3"));
  CHECK_THAT(with("P2\n2 1\n100\n1 200\n"),
             Contains(pgm + ":4: expected pixel values <= the maximum gray value 100, found 200"));
  CHECK_THAT(with("P6\n2 1\n255\nabcdef"),
             Contains(pgm + ":1: expected a PGM (P5 or P2) or PNG image, found 'P6'"));
  CHECK_THAT(with(std::string("\x89PNG\r\n\x1a\n", 8) + "broken"),
             Contains(pgm + ":0: expected a PNG image") && Contains("libpng: "));
}

TEST_CASE("write_map refuses bad maps and leaves the old files as they were", "[map][errors]") {
  temp_dir dir;
  auto yaml = dir.file("keep.yaml");
  auto map = random_map(5, 4, 3);
  ces::write_map(map, yaml);
  const std::string old_yaml = loc_test::read_bytes(yaml),
                    old_pgm = loc_test::read_bytes(dir.file("keep.pgm"));

  auto bad = map;
  bad.cells.pop_back();
  CHECK_THROWS_WITH(ces::write_map(bad, yaml),
                    Contains("cannot write the map '" + yaml + "'") &&
                        Contains("expected width x height = 5 x 4 cells, found 19"));
  bad = map;
  bad.resolution = 0;
  CHECK_THROWS_WITH(ces::write_map(bad, yaml), Contains("expected a resolution > 0, found 0"));
  bad = map;
  bad.origin.theta = 0.1;
  CHECK_THROWS_WITH(ces::write_map(bad, yaml), Contains("expected origin theta 0"));
  CHECK(loc_test::read_bytes(yaml) == old_yaml);
  CHECK(loc_test::read_bytes(dir.file("keep.pgm")) == old_pgm);

  auto nowhere = dir.file("no/such/dir/m.yaml");
  CHECK_THROWS_WITH(ces::write_map(map, nowhere), Contains("cannot write the map image"));
  CHECK_FALSE(std::filesystem::exists(dir.file("no")));
}
