// The files of a snapshot directory (snapshot_file.hpp has the format).
#include "shell/snapshot_file.hpp"

#include <ces/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "kernels/fnv1a.hpp"
#include <ces/atomic_file.hpp>

namespace ces::detail {

namespace {

namespace fs = std::filesystem;

const std::string snapshot_magic = "CES snapshot";
const std::string digests_magic = "CES snapshot digests";

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw error(fmt::format("cannot read '{}'", path));
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Splits "MAGIC VERSION\nJSON\nBODY": checks the magic line and the version, parses the header;
// `text` keeps the body.
nlohmann::json split(const std::string& path, const std::string& magic, const std::string& what,
                     std::string& text) {
  const std::size_t eol = text.find('\n');
  const std::string first = text.substr(0, std::min(eol, std::size_t{80}));
  if (first.rfind(magic + " ", 0) != 0 ||
      first.find_first_not_of("0123456789", magic.size() + 1) != std::string::npos ||
      first.size() == magic.size() + 1)
    throw error(fmt::format("'{}' is not a CES {} (its first line is not '{} {}')", path, what,
                            magic, snapshot_format_version));
  const int version = std::stoi(first.substr(magic.size() + 1));
  if (version != snapshot_format_version)
    throw error(fmt::format("'{}' is a CES {} of format version {}; this runtime reads version {} "
                            "only: record the run again with this build",
                            path, what, version, snapshot_format_version));
  const std::size_t eoh = eol == std::string::npos ? eol : text.find('\n', eol + 1);
  if (eoh == std::string::npos) throw error(fmt::format("'{}' is truncated (no header)", path));
  nlohmann::json header =
      nlohmann::json::parse(text.substr(eol + 1, eoh - eol - 1), nullptr, false);
  if (!header.is_object() || !header.contains("body_bytes") || !header.contains("body_fnv1a"))
    throw error(fmt::format("'{}' has a malformed header line", path));
  text.erase(0, eoh + 1);
  return header;
}

void check_body(const std::string& path, const nlohmann::json& header, const std::string& body) {
  const auto bytes = header["body_bytes"].get<std::uint64_t>();
  if (body.size() < bytes)
    throw error(
        fmt::format("'{}' is truncated: {} of its {} bytes are there", path, body.size(), bytes));
  if (body.size() > bytes || fnv_hex(body) != header["body_fnv1a"].get<std::string>())
    throw error(fmt::format("'{}' is corrupt: its content does not match its hash", path));
}

void write_file(const std::string& path, const std::string& magic, nlohmann::json header,
                const std::string& body, const char* kind) {
  header["body_bytes"] = body.size();
  header["body_fnv1a"] = fnv_hex(body);
  const std::string head =
      fmt::format("{} {}\n{}\n", magic, snapshot_format_version, header.dump());
  atomic_write_file(path, fmt::format("cannot write the {} '{}'", kind, path), kind,
                    [&](atomic_sink& s) {
                      s.buffer() += head;
                      s.maybe_flush();
                      s.buffer() += body;
                    });
}

} // namespace

std::string fnv_hex(const std::string& bytes) {
  return fmt::format("{:016x}", fnv1a64_bytes(fnv1a64_basis, bytes.data(), bytes.size()));
}

std::string write_snapshot(const std::string& dir, nlohmann::json header, const std::string& body) {
  const std::string path =
      fmt::format("{}/cycle-{:09}.snap", dir, header["cycle"].get<std::uint64_t>());
  write_file(path, snapshot_magic, std::move(header), body, "snapshot");
  return path;
}

std::vector<snapshot_file> list_snapshots(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw error(fmt::format("the snapshot directory '{}' does not exist", dir));
  std::vector<snapshot_file> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("cycle-", 0) != 0 || e.path().extension() != ".snap") continue;
    // The header only: the first two lines.
    std::ifstream f(e.path(), std::ios::binary);
    std::string a, b;
    std::getline(f, a);
    std::getline(f, b);
    std::string text = a + "\n" + b + (f ? "\n" : "");
    snapshot_file s;
    s.path = e.path().string();
    s.header = split(s.path, snapshot_magic, "snapshot", text);
    if (!s.header.contains("cycle") || !s.header.contains("time_s"))
      throw error(fmt::format("'{}' has a malformed header line", s.path));
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(), [](const snapshot_file& x, const snapshot_file& y) {
    return x.header["cycle"].get<std::uint64_t>() < y.header["cycle"].get<std::uint64_t>();
  });
  return out;
}

snapshot_file read_snapshot(const std::string& path) {
  snapshot_file s;
  s.path = path;
  s.body = read_all(path);
  s.header = split(path, snapshot_magic, "snapshot", s.body);
  check_body(path, s.header, s.body);
  return s;
}

void clear_snapshot_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw error(fmt::format("cannot create the snapshot directory '{}'", dir));
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if ((name.rfind("cycle-", 0) == 0 && e.path().extension() == ".snap") || name == "digests")
      fs::remove(e.path());
  }
}

void write_digests(const std::string& dir, nlohmann::json header,
                   const std::vector<cycle_digest>& digests) {
  header["cycles"] = digests.size();
  std::string body;
  body.reserve(digests.size() * 16);
  for (const cycle_digest& d : digests) {
    body.append(reinterpret_cast<const char*>(&d.time_s), sizeof d.time_s);
    body.append(reinterpret_cast<const char*>(&d.state), sizeof d.state);
  }
  write_file(dir + "/digests", digests_magic, std::move(header), body, "snapshot digests");
}

std::vector<cycle_digest> read_digests(const std::string& dir, nlohmann::json& header) {
  const std::string path = dir + "/digests";
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw error(fmt::format("'{}' is missing: '{}' is not the snapshot directory of a recorded run",
                            path, dir));
  std::string body = read_all(path);
  header = split(path, digests_magic, "snapshot digest file", body);
  check_body(path, header, body);
  std::vector<cycle_digest> out(body.size() / 16);
  for (std::size_t k = 0; k < out.size(); ++k) {
    std::memcpy(&out[k].time_s, body.data() + 16 * k, 8);
    std::memcpy(&out[k].state, body.data() + 16 * k + 8, 8);
  }
  return out;
}

} // namespace ces::detail
