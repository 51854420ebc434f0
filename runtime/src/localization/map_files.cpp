// Occupancy grids and their files: ROS map_server's YAML + image pair.
//
// read_map parses the YAML with yaml-cpp (its exceptions carry the line, which becomes the
// "FILE:LINE:" of the ces::error), then reads the image it names: PGM (P5 binary or P2 text,
// parsed here) or PNG (libpng's simplified API). Pixels become cells with map_server's trinary
// rule. The image's first row is the map's top row, so image row r is grid row height - 1 - r.
// write_map writes what map_saver writes (P5: 0 occupied, 254 free, 205 unknown) through the
// runtime's atomic write, the image before the YAML.
#include <ces/atomic_file.hpp>

#include <ces/error.hpp>
#include <ces/localization.hpp>

#include <fmt/format.h>
#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ces {

bool occupancy_grid::cell_of(double x, double y, std::size_t& ix, std::size_t& iy) const {
  double fx = std::floor((x - origin.x) / resolution);
  double fy = std::floor((y - origin.y) / resolution);
  // Written so that NaN compares false and is outside.
  if (!(fx >= 0 && fy >= 0 && fx < static_cast<double>(width) && fy < static_cast<double>(height)))
    return false;
  ix = static_cast<std::size_t>(fx);
  iy = static_cast<std::size_t>(fy);
  return true;
}

point2d occupancy_grid::centre(std::size_t ix, std::size_t iy) const {
  return {origin.x + (static_cast<double>(ix) + 0.5) * resolution,
          origin.y + (static_cast<double>(iy) + 0.5) * resolution};
}

std::vector<pose2d> free_cells(const occupancy_grid& map) {
  std::vector<pose2d> out;
  for (std::size_t iy = 0; iy < map.height; ++iy)
    for (std::size_t ix = 0; ix < map.width; ++ix)
      if (map.is_free(ix, iy)) {
        point2d c = map.centre(ix, iy);
        out.push_back({c.x, c.y, 0.0});
      }
  return out;
}

namespace {

std::string read_whole_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw error(fmt::format("{}:0: cannot open the {} ({})", path, what, std::strerror(errno)));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw error(fmt::format("{}:0: cannot read the {}", path, what));
  return s.str();
}

// 1-based line of a yaml-cpp mark (its null mark, -1, is line 0: "somewhere in the file").
int line_of(const YAML::Mark& m) {
  return m.line < 0 ? 0 : m.line + 1;
}

// The image as map_server's loader sees it: per pixel, the mean of the colour channels on the
// scale 0..maxval, rows from the top.
struct gray_image {
  std::size_t width = 0, height = 0;
  unsigned maxval = 255;
  std::vector<unsigned> pixels;
};

// A PGM header reader: magic, width, height, maxval, with '#' comments; counts lines for errors.
class pgm_reader {
public:
  pgm_reader(const std::string& path, const std::string& data) : path_(path), data_(data) {}

  gray_image read() {
    gray_image img;
    std::string magic = data_.substr(0, 2);
    pos_ = 2;
    bool binary = magic == "P5";
    img.width = header_number("the width");
    img.height = header_number("the height");
    img.maxval = static_cast<unsigned>(header_number("the maximum gray value"));
    if (img.width == 0 || img.height == 0)
      fail(fmt::format("expected a PGM of at least 1 x 1 pixels, found {} x {}", img.width,
                       img.height));
    if (img.maxval == 0 || img.maxval > 65535)
      fail(fmt::format("expected a PGM maximum gray value in 1..65535, found {}", img.maxval));
    if (img.width > (std::size_t{1} << 20) || img.height > (std::size_t{1} << 20))
      fail(fmt::format("expected a PGM of at most 2^20 pixels a side, found {} x {}", img.width,
                       img.height));
    std::size_t n = img.width * img.height;
    img.pixels.resize(n);
    if (binary) {
      // Exactly one whitespace character separates the header from the pixels.
      if (pos_ >= data_.size() || !std::isspace(static_cast<unsigned char>(data_[pos_])))
        fail("expected a whitespace character after the PGM header, found the end of the file");
      ++pos_;
      std::size_t bytes = img.maxval > 255 ? 2 : 1;
      std::size_t have = data_.size() - pos_;
      if (have < n * bytes)
        fail(fmt::format("expected {} x {} = {} pixels ({} bytes) after the PGM header, found {} "
                         "bytes",
                         img.width, img.height, n, n * bytes, have));
      const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
      for (std::size_t i = 0; i < n; ++i)
        img.pixels[i] = bytes == 1 ? p[i] : (unsigned{p[2 * i]} << 8) | p[2 * i + 1];
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        skip_blanks_and_comments();
        if (pos_ >= data_.size())
          fail_at(token_line_, fmt::format("expected {} x {} = {} pixels in the P2 PGM, found {}",
                                           img.width, img.height, n, i));
        img.pixels[i] = static_cast<unsigned>(header_number("a pixel value"));
      }
    }
    for (unsigned v : img.pixels)
      if (v > img.maxval)
        fail(fmt::format("expected pixel values <= the maximum gray value {}, found {}", img.maxval,
                         v));
    return img;
  }

private:
  void skip_blanks_and_comments() {
    while (pos_ < data_.size()) {
      char c = data_[pos_];
      if (c == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        if (c == '\n') ++line_;
        ++pos_;
      } else {
        break;
      }
    }
  }
  std::size_t header_number(const char* what) {
    skip_blanks_and_comments();
    token_line_ = line_;
    std::size_t start = pos_;
    while (pos_ < data_.size() && std::isdigit(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    bool end = pos_ == data_.size() || std::isspace(static_cast<unsigned char>(data_[pos_])) ||
               data_[pos_] == '#';
    if (pos_ == start || !end || pos_ - start > 9) {
      std::size_t stop = start;
      while (stop < data_.size() && stop - start < 20 &&
             !std::isspace(static_cast<unsigned char>(data_[stop])))
        ++stop;
      fail(fmt::format("expected a whole number for {} in the PGM, found '{}'", what,
                       stop == start ? std::string("the end of the file")
                                     : data_.substr(start, stop - start)));
    }
    return std::stoul(data_.substr(start, pos_ - start));
  }
  [[noreturn]] void fail(const std::string& what) const { fail_at(line_, what); }
  [[noreturn]] void fail_at(std::size_t line, const std::string& what) const {
    throw error(fmt::format("{}:{}: {}", path_, line, what));
  }

  const std::string& path_;
  const std::string& data_;
  std::size_t pos_ = 0, line_ = 1;
  std::size_t token_line_ = 1; // the line of the last number read
};

gray_image read_png(const std::string& path, const std::string& data) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  auto fail = [&](const char* doing) {
    std::string message = png.message;
    png_image_free(&png);
    throw error(
        fmt::format("{}:0: expected a PNG image, {} failed (libpng: {})", path, doing, message));
  };
  if (!png_image_begin_read_from_memory(&png, data.data(), data.size())) fail("reading the header");
  png.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> rgba(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, rgba.data(), 0, nullptr)) fail("reading the pixels");
  gray_image img;
  img.width = png.width;
  img.height = png.height;
  img.pixels.resize(img.width * img.height);
  // map_server: the mean of the colour channels, alpha left out, in whole numbers.
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = (unsigned{rgba[4 * i]} + rgba[4 * i + 1] + rgba[4 * i + 2]) / 3;
  png_image_free(&png);
  return img;
}

gray_image read_image(const std::string& path) {
  std::string data = read_whole_file(path, "map image");
  if (data.compare(0, 2, "P5") == 0 || data.compare(0, 2, "P2") == 0)
    return pgm_reader(path, data).read();
  if (data.size() >= 8 && png_sig_cmp(reinterpret_cast<png_const_bytep>(data.data()), 0, 8) == 0)
    return read_png(path, data);
  throw error(fmt::format("{}:1: expected a PGM (P5 or P2) or PNG image, found '{}'", path,
                          data.substr(0, std::min<std::size_t>(data.size(), 2))));
}

// A YAML map's key, converted; missing or ill-typed keys are errors naming the line.
class yaml_map {
public:
  yaml_map(const std::string& path, const YAML::Node& root) : path_(path), root_(root) {
    if (!root_.IsMap())
      fail(line_of(root_.Mark()), "expected a map_server YAML (a mapping of keys), found none");
  }
  bool has(const char* key) const { return bool(root_[key]); }
  YAML::Node node(const char* key) const {
    YAML::Node n = root_[key];
    if (!n)
      fail(line_of(root_.Mark()),
           fmt::format("expected the key '{}' in the map YAML, found none", key));
    return n;
  }
  template <typename T>
  T get(const char* key, const char* what) const {
    return as<T>(node(key), key, what);
  }
  template <typename T>
  T as(const YAML::Node& n, const char* key, const char* what) const {
    try {
      if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
      return n.as<T>();
    } catch (const YAML::BadConversion&) {
      fail(line_of(n.Mark()), fmt::format("expected {} for '{}', found '{}'", what, key,
                                          n.IsScalar() ? n.Scalar() : std::string("a collection")));
    }
  }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw error(fmt::format("{}:{}: {}", path_, line, what));
  }

private:
  const std::string& path_;
  const YAML::Node& root_;
};

occupancy_grid parse_map(const std::string& yaml_path, const YAML::Node& root) {
  yaml_map y(yaml_path, root);
  occupancy_grid map;
  auto image = y.get<std::string>("image", "a file name");
  map.resolution = y.get<double>("resolution", "a number (metres per cell)");
  if (!(map.resolution > 0) || !std::isfinite(map.resolution))
    y.fail(line_of(y.node("resolution").Mark()),
           fmt::format("expected a resolution > 0 (metres per cell), found {}", map.resolution));
  YAML::Node origin = y.node("origin");
  if (!origin.IsSequence() || origin.size() != 3)
    y.fail(line_of(origin.Mark()), "expected 'origin' as [x, y, yaw], found something else");
  map.origin = {y.as<double>(origin[0], "origin", "a number (x, metres)"),
                y.as<double>(origin[1], "origin", "a number (y, metres)"),
                y.as<double>(origin[2], "origin", "a number (yaw, radians)")};
  if (!std::isfinite(map.origin.x) || !std::isfinite(map.origin.y))
    y.fail(line_of(origin.Mark()), "expected a finite origin, found a non-finite one");
  if (map.origin.theta != 0)
    y.fail(line_of(origin.Mark()),
           fmt::format("expected origin yaw 0 (rotated maps are not supported), found {}",
                       map.origin.theta));
  int negate = y.get<int>("negate", "0 or 1");
  if (negate != 0 && negate != 1)
    y.fail(line_of(y.node("negate").Mark()),
           fmt::format("expected negate 0 or 1, found {}", negate));
  double occupied_thresh = y.get<double>("occupied_thresh", "a number in [0, 1]");
  double free_thresh = y.get<double>("free_thresh", "a number in [0, 1]");
  if (!(free_thresh >= 0 && free_thresh <= occupied_thresh && occupied_thresh <= 1))
    y.fail(line_of(y.node("free_thresh").Mark()),
           fmt::format("expected 0 <= free_thresh <= occupied_thresh <= 1, found free_thresh {} "
                       "and occupied_thresh {}",
                       free_thresh, occupied_thresh));
  if (y.has("mode")) {
    auto mode = y.get<std::string>("mode", "trinary");
    if (mode != "trinary")
      y.fail(line_of(y.node("mode").Mark()),
             fmt::format("expected mode trinary (the only mode read), found '{}'", mode));
  }

  std::filesystem::path image_path(image);
  if (image_path.is_relative()) image_path = std::filesystem::path(yaml_path).parent_path() / image;
  if (!std::filesystem::exists(image_path))
    y.fail(line_of(y.node("image").Mark()),
           fmt::format("expected the image '{}' ({}), found no such file", image,
                       image_path.string()));
  gray_image img = read_image(image_path.string());

  map.width = img.width;
  map.height = img.height;
  map.cells.resize(map.width * map.height);
  double maxval = img.maxval;
  for (std::size_t r = 0; r < img.height; ++r)
    for (std::size_t c = 0; c < img.width; ++c) {
      double v = img.pixels[r * img.width + c];
      if (negate) v = maxval - v;
      double occupancy = (maxval - v) / maxval;
      map.at(c, img.height - 1 - r) = occupancy > occupied_thresh ? occupancy_grid::occupied
                                      : occupancy < free_thresh   ? occupancy_grid::free
                                                                  : occupancy_grid::unknown;
    }
  return map;
}

} // namespace

occupancy_grid read_map(const std::string& yaml_path) {
  std::string text = read_whole_file(yaml_path, "map YAML");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw error(fmt::format("{}:{}: expected a map_server YAML, found invalid YAML ({})", yaml_path,
                            line_of(e.mark), e.msg));
  }
  try {
    return parse_map(yaml_path, root);
  } catch (const YAML::Exception& e) {
    throw error(fmt::format("{}:{}: {}", yaml_path, line_of(e.mark), e.msg));
  }
}

void write_map(const occupancy_grid& map, const std::string& yaml_path) {
  auto doing = fmt::format("cannot write the map '{}'", yaml_path);
  if (!(map.resolution > 0) || !std::isfinite(map.resolution))
    throw error(fmt::format("{}: expected a resolution > 0, found {}", doing, map.resolution));
  if (map.width == 0 || map.height == 0 || map.cells.size() != map.width * map.height)
    throw error(fmt::format("{}: expected width x height = {} x {} cells, found {}", doing,
                            map.width, map.height, map.cells.size()));
  if (map.origin.theta != 0)
    throw error(fmt::format("{}: expected origin theta 0, found {}", doing, map.origin.theta));

  std::filesystem::path yaml(yaml_path);
  std::filesystem::path image = yaml;
  image.replace_extension(".pgm");
  std::string header = fmt::format("P5\n{} {}\n255\n", map.width, map.height);
  detail::atomic_write_file(
      image.string(), fmt::format("cannot write the map image '{}'", image.string()), "map image",
      [&](detail::atomic_sink& out) {
        out.buffer() += header;
        for (std::size_t r = 0; r < map.height; ++r) {
          std::size_t iy = map.height - 1 - r;
          for (std::size_t ix = 0; ix < map.width; ++ix) {
            std::int8_t v = map.at(ix, iy);
            out.buffer().push_back(static_cast<char>(v < 0 ? 205 : v >= 50 ? 0 : 254));
          }
          out.maybe_flush();
        }
      });
  // The image's name as a single-quoted YAML scalar (a quote inside is doubled), so any file
  // name reads back as written.
  std::string name = image.filename().string();
  for (std::size_t i = name.find('\''); i != std::string::npos; i = name.find('\'', i + 2))
    name.insert(i, 1, '\'');
  std::string text = fmt::format("image: '{}'\nresolution: {}\norigin: [{}, {}, 0]\nnegate: 0\n"
                                 "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
                                 name, map.resolution, map.origin.x, map.origin.y);
  detail::atomic_write_file(yaml_path, doing, "map YAML", text);
}

} // namespace ces
