// Atomic file writes (atomic_file.hpp).
#include <ces/atomic_file.hpp>

#include <ces/error.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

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

atomic_file::atomic_file(const std::string& path, std::string doing, std::string temp_kind)
    : path_(path), doing_(std::move(doing)), temp_kind_(std::move(temp_kind)) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  dir_ = dir.string();
  const std::string base = target.filename().string();
  if (base.empty() || base == "." || base == "..") throw error(doing_ + ": not a file name");

  // Process-wide, so that two temporaries of one process never share a name.
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 1000 && fd_ < 0; ++attempt) {
    tmp_ = (dir /
            ("." + base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
               .string();
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    const int e = errno;
    if (fd_ < 0 && e != EEXIST)
      throw error(doing_ + ": cannot create '" + tmp_ + "' (" + errno_text(e) + ")");
  }
  if (fd_ < 0) throw error(doing_ + ": no free temporary file name");

  // Keep the permissions of the file being replaced.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
    (void)::fchmod(fd_, st.st_mode & 07777);
  sink_ = std::make_unique<atomic_sink>(fd_, tmp_, temp_kind_);
}

atomic_file::~atomic_file() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(tmp_.c_str());
}

void atomic_file::commit() {
  if (committed_) throw error(doing_ + ": the file is already in place");
  sink_->flush();
  if (::fsync(fd_) != 0) {
    const int e = errno;
    throw error(doing_ + ": fsync of '" + tmp_ + "' failed (" + errno_text(e) + ")");
  }
  const int c = ::close(fd_);
  const int ce = errno;
  fd_ = -1;
  if (c != 0) throw error(doing_ + ": closing '" + tmp_ + "' failed (" + errno_text(ce) + ")");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    throw error(doing_ + ": rename from '" + tmp_ + "' failed (" + errno_text(e) + ")");
  }
  committed_ = true;
  // Make the rename itself durable. Some file systems refuse fsync on a directory; the file is
  // complete and in place either way, so that is not an error.
  const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind,
                       const std::function<void(atomic_sink&)>& produce) {
  atomic_file file(path, doing, temp_kind);
  produce(file.sink());
  file.commit();
}

void atomic_write_file(const std::string& path, const std::string& doing,
                       const std::string& temp_kind, std::string_view text) {
  atomic_write_file(path, doing, temp_kind, [&](atomic_sink& out) { out.buffer().append(text); });
}

} // namespace ces::detail
