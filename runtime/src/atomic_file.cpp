// Atomic file writes (atomic_file.hpp).
#include "atomic_file.hpp"

#include <ces/error.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ces::detail {
namespace {

std::string errno_text(int e) {
  return std::strerror(e);
}

} // namespace

atomic_sink::atomic_sink(int fd, const std::string& tmp, const std::string& temp_kind)
    : fd_(fd), tmp_(tmp), temp_kind_(temp_kind) {
  buf_.reserve(chunk + 256);
}

void atomic_sink::flush() {
  const char* p = buf_.data();
  std::size_t left = buf_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      throw error("cannot write temporary " + temp_kind_ + " '" + tmp_ + "' (" + errno_text(e) +
                  ")");
    }
    p += n;
    left -= std::size_t(n);
  }
  buf_.clear();
}

void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind,
                       const std::function<void(atomic_sink&)>& produce) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  const std::string base = target.filename().string();
  if (base.empty() || base == "." || base == "..") throw error(doing + ": not a file name");

  static std::atomic<unsigned> counter{0};
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 1000 && fd < 0; ++attempt) {
    tmp = (dir /
           ("." + base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
              .string();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    const int e = errno;
    if (fd < 0 && e != EEXIST)
      throw error(doing + ": cannot create '" + tmp + "' (" + errno_text(e) + ")");
  }
  if (fd < 0) throw error(doing + ": no free temporary file name");

  try {
    // Keep the permissions of the file being replaced.
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
      (void)::fchmod(fd, st.st_mode & 07777);
    atomic_sink sink(fd, tmp, temp_kind);
    produce(sink);
    sink.flush();
    if (::fsync(fd) != 0) {
      const int e = errno;
      throw error(doing + ": fsync of '" + tmp + "' failed (" + errno_text(e) + ")");
    }
    const int c = ::close(fd);
    const int ce = errno;
    fd = -1;
    if (c != 0) throw error(doing + ": closing '" + tmp + "' failed (" + errno_text(ce) + ")");
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      const int e = errno;
      throw error(doing + ": rename from '" + tmp + "' failed (" + errno_text(e) + ")");
    }
  } catch (...) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  // Make the rename itself durable. Some file systems refuse fsync on a directory; the file is
  // complete and in place either way, so that is not an error.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind, std::string_view text) {
  atomic_write_file(path, doing, temp_kind, [&](atomic_sink& out) { out.buffer().append(text); });
}

} // namespace ces::detail
