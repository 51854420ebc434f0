// Atomic file writes (private to the runtime): a reader of the target sees the old file or the
// complete new one, never a mix, and a failed write leaves the old file as it was.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace ces::detail {

// Buffered output into the temporary file of atomic_write_file().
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
