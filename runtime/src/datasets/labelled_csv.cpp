// The labelled CSV reader (ces/datasets.hpp). The whole file is decompressed into memory first
// (zlib's gzread reads plain files unchanged), then split into lines and fields; a table is
// returned only when every line passed, so a refused file yields nothing half-read. Numbers are
// parsed with std::from_chars: locale-independent, and a field must be consumed whole.
#include <ces/datasets.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <unordered_map>

namespace ces::datasets {

namespace {

std::string read_all(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f)
    throw error(fmt::format("cannot read the data file '{}' ({})", path,
                            errno ? std::strerror(errno) : "out of memory"));
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int code = 0;
      const std::string why = gzerror(f, &code);
      gzclose(f);
      throw error(fmt::format("cannot read the data file '{}' ({})", path,
                              code == Z_ERRNO ? std::strerror(errno) : why));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  // A gzip stream cut short reads without error up to the cut; gzclose_r reports it.
  if (const int rc = gzclose_r(f); rc != Z_OK)
    throw error(fmt::format("cannot read the data file '{}' ({})", path,
                            rc == Z_BUF_ERROR ? "the gzip stream ends early" : "gzip error"));
  return text;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// For messages: a field as the file has it, shortened if long.
std::string shown(std::string_view s) {
  return s.size() <= 40 ? std::string(s) : std::string(s.substr(0, 37)) + "...";
}

} // namespace

labelled_table read_labelled_csv(const std::string& path, std::size_t features,
                                 const std::vector<std::string>& classes) {
  if (features == 0)
    throw error(fmt::format("'{}': a labelled row needs at least one number", path));
  if (classes.empty()) throw error(fmt::format("'{}': no class names given", path));
  std::unordered_map<std::string_view, int> index;
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (classes[c].empty()) throw error(fmt::format("'{}': class {} has an empty name", path, c));
    if (!index.emplace(classes[c], static_cast<int>(c)).second)
      throw error(fmt::format("'{}': class name '{}' given twice", path, classes[c]));
  }

  const std::string text = read_all(path);
  labelled_table t;
  t.classes = classes;
  std::vector<std::string_view> fields;
  fields.reserve(features + 1);
  std::size_t pos = 0;
  for (long line = 1; pos < text.size(); ++line) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view row(text.data() + pos, end - pos);
    pos = end + 1;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (trim(row).empty()) throw error(fmt::format("{}:{}: an empty line", path, line));

    fields.clear();
    for (std::size_t start = 0;;) {
      const std::size_t comma = row.find(',', start);
      fields.push_back(
          trim(row.substr(start, comma == std::string_view::npos ? row.npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (fields.size() != features + 1)
      throw error(fmt::format("{}:{}: {} columns, expected {} ({} numbers and a label)", path, line,
                              fields.size(), features + 1, features));

    std::vector<double> values(features);
    for (std::size_t k = 0; k < features; ++k) {
      const std::string_view f = fields[k];
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), values[k]);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || !std::isfinite(values[k]))
        throw error(fmt::format("{}:{}: column {} is '{}', not a finite number", path, line, k + 1,
                                shown(f)));
    }
    const auto label = index.find(fields[features]);
    if (label == index.end()) {
      std::string known;
      for (const auto& c : classes) known += (known.empty() ? "" : ", ") + c;
      throw error(fmt::format("{}:{}: unknown label '{}' (the labels are {})", path, line,
                              shown(fields[features]), known));
    }
    t.rows.push_back(std::move(values));
    t.labels.push_back(label->second);
    t.lines.push_back(line);
  }
  if (t.rows.empty()) throw error(fmt::format("the data file '{}' has no rows", path));
  return t;
}

} // namespace ces::datasets
