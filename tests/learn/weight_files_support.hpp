// What the weight-file tests share: a scratch directory per test case, a file's bytes read and
// written as they are, and an approximator's parameters as bit patterns (compared exactly).
#pragma once

#include <ces/approximator.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace ces_test {

// A fresh directory per test case (named after `prefix`, the process and a counter), removed
// afterwards.
struct scratch_dir {
  std::filesystem::path path;
  explicit scratch_dir(const std::string& prefix) {
    static int n = 0;
    path = std::filesystem::temp_directory_path() /
           (prefix + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~scratch_dir() { std::filesystem::remove_all(path); }
  scratch_dir(const scratch_dir&) = delete;
  scratch_dir& operator=(const scratch_dir&) = delete;
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const {
    return std::size_t(std::distance(std::filesystem::directory_iterator(path),
                                     std::filesystem::directory_iterator()));
  }
};

inline std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_bytes(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << data;
}

inline std::vector<std::uint64_t> bits_of(const ces::approximator& a) {
  const auto p = a.parameters();
  std::vector<std::uint64_t> b(p.size());
  std::memcpy(b.data(), p.data(), p.size() * sizeof(double));
  return b;
}

} // namespace ces_test
