// Private to the learn layer: the weight file's format as both its writer and its reader see it
// (weight_files.cpp saves and loads, weight_file_parse.cpp reads and checks a file): the format's
// constants, the checksum over the entries' canonical byte stream, an entry, and the strict
// parse that refuses anything but a complete, unedited weight file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/fnv1a.hpp"

namespace ces::weight_file {

inline constexpr const char* format_tag = "ces-weights";
inline constexpr unsigned format_version = 1;
inline constexpr const char* checksum_prefix = "fnv1a64:";

class fnv1a64 {
public:
  void bytes(const void* data, std::size_t n) { h_ = detail::fnv1a64_bytes(h_, data, n); }
  void u64(std::uint64_t x) {
    unsigned char b[8];
    for (int k = 0; k < 8; ++k) b[k] = static_cast<unsigned char>(x >> (8 * k));
    bytes(b, 8);
  }
  void text(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  std::uint64_t value() const { return h_; }

private:
  std::uint64_t h_ = detail::fnv1a64_basis;
};

struct entry {
  std::string name, kind;
  std::vector<std::size_t> shape;
  std::vector<double> parameters;
};

inline void hash_entry(fnv1a64& h, std::string_view name, std::string_view kind,
                       const std::vector<std::size_t>& shape, std::span<const double> parameters) {
  h.text(name);
  h.text(kind);
  h.u64(shape.size());
  for (std::size_t s : shape) h.u64(s);
  h.u64(parameters.size());
  for (double p : parameters) {
    std::uint64_t bits;
    std::memcpy(&bits, &p, sizeof bits);
    h.u64(bits);
  }
}

inline std::string checksum_text(std::uint64_t h) {
  static const char digits[] = "0123456789abcdef";
  std::string s = checksum_prefix;
  for (int k = 15; k >= 0; --k) s += digits[(h >> (4 * k)) & 0xf];
  return s;
}

// The file's bytes (ces::error naming the file when it cannot be read).
std::string read_file(const std::string& path);
// strerror(e).
std::string errno_text(int e);
// The entries of a weight file's text, every field checked and the checksum verified; anything
// else is refused with a ces::error naming the file (and the entry), ending "nothing was loaded".
std::vector<entry> parse_file(const std::string& path, const std::string& text);
[[noreturn]] void refuse(const std::string& path, const std::string& what);
[[noreturn]] void refuse(const std::string& path, const std::string& name, const std::string& what);

} // namespace ces::weight_file
