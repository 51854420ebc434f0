// Private: the files of a snapshot directory (docs/debugging.md, "Replaying a run"), written
// atomically and read back with every check a replay needs before it trusts them.
//
//   DIR/cycle-NNNNNNNNN.snap   one snapshot: the line "CES snapshot 1", one JSON line (the run's
//                              identity, the cycle, its simulated time, the variables' names and
//                              types, the body's size and FNV-1a hash), then the body: sections
//                              of [u64 size][bytes] (engine, robot layer, robot, one per variable)
//   DIR/digests                the line "CES snapshot digests 1", one JSON line (the run's
//                              identity, the cycle count, the body's size and hash), then per
//                              cycle from 0 its simulated time (double) and state digest (u64)
//
// A file that does not start with its magic line is foreign; one with another version is
// refused as written by another runtime; a short body is truncated; a hash mismatch is corrupt.
// Each is a ces::error naming the file.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ces::detail {

inline constexpr int snapshot_format_version = 1;

struct snapshot_file {
  std::string path;
  nlohmann::json header; // "cycle", "time_s" and the run's identity (replay.cpp)
  std::string body;      // empty when only the header was read
};

// Writes DIR/cycle-NNNNNNNNN.snap atomically; returns its path.
std::string write_snapshot(const std::string& dir, nlohmann::json header, const std::string& body);
// Every snapshot in `dir`, headers only, by increasing cycle (ces::error for a bad file).
std::vector<snapshot_file> list_snapshots(const std::string& dir);
// The whole file, its body checked against the header's size and hash.
snapshot_file read_snapshot(const std::string& path);
// Removes the snapshots and the digests a former recording left in `dir` (creating `dir`).
void clear_snapshot_dir(const std::string& dir);

struct cycle_digest {
  double time_s;       // the robot's simulated time at the cycle's loop top (-1: no robot)
  std::uint64_t state; // FNV-1a of the engine's and the robot's state
};
void write_digests(const std::string& dir, nlohmann::json header,
                   const std::vector<cycle_digest>& digests);
// DIR/digests with its header; ces::error when it is missing, foreign, old, truncated, corrupt.
std::vector<cycle_digest> read_digests(const std::string& dir, nlohmann::json& header);

// FNV-1a of a string of bytes, as 16 hex digits.
std::string fnv_hex(const std::string& bytes);

} // namespace ces::detail
