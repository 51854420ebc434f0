// Atomic file writes, used by the runtime, cesc and the ROS plugin (not part of the API a CES
// program uses): a reader of the target sees the old file or the complete new one, never a mix,
// and a failed write leaves the old file as it was.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace ces::detail {

// Buffered output into the temporary file of an atomic_file or of atomic_write_file().
class atomic_sink {
public:
  atomic_sink(int fd, const std::string& tmp, const std::string& temp_kind);
  std::string& buffer() { return buf_; } // append the content here
  void maybe_flush() {                   // writes the buffer out once it holds 64 KiB
    if (buf_.size() >= chunk) flush();
  }
  void flush();

private:
  static constexpr std::size_t chunk = 1 << 16;
  int fd_;
  const std::string& tmp_;
  const std::string& temp_kind_;
  std::string buf_;
};

// A file written piece by piece over a while (the simulator's trace) and put in place atomically
// at the end. The constructor creates the temporary beside `path` (".NAME.tmp-PID-N", created
// exclusively, with the permissions of the file it replaces); commit() writes out the sink's
// buffer, fsyncs the temporary, renames it over `path` and fsyncs the directory (a file system
// that refuses that is not an error: the file is complete and in place). An atomic_file
// destroyed without a successful commit() removes its temporary, leaving `path` as it was.
// Errors are ces::error "DOING: what failed", where `doing` names the operation (e.g. "cannot
// save weights to 'w.json'"); a failed write of the temporary says "cannot write temporary
// TEMP_KIND 'TMP' (reason)".
class atomic_file {
public:
  atomic_file(const std::string& path, std::string doing, std::string temp_kind);
  ~atomic_file();
  atomic_file(const atomic_file&) = delete;
  atomic_file& operator=(const atomic_file&) = delete;
  atomic_sink& sink() { return *sink_; }
  void commit();

private:
  std::string path_, doing_, temp_kind_, dir_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
  std::unique_ptr<atomic_sink> sink_;
};

// produce(sink) writes the content into a temporary file beside `path`
// (".NAME.tmp-PID-N", created exclusively, with the permissions of the file it replaces); the
// temporary is fsynced and renamed over `path`, then the directory is fsynced (a file system that
// refuses that is not an error: the file is complete and in place). On any failure the temporary
// is removed and ces::error says "DOING: what failed", where `doing` names the operation (e.g.
// "cannot save weights to 'w.json'"); a failed write of the temporary says "cannot write
// temporary TEMP_KIND 'TMP' (reason)".
void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind,
                       const std::function<void(atomic_sink&)>& produce);

// The same with the whole content at once.
void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind, std::string_view text);

} // namespace ces::detail
