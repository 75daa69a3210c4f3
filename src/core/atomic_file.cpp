#include "sphns/core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include "sphns/core/error.hpp"

namespace sphns {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& what, int error) {
  throw OutputError(path.string() + ": " + what + ": " + std::strerror(error));
}

// Writes all of `bytes` to `fd`, retrying short writes and EINTR; returns 0 or the errno.
int write_all(int fd, std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      return errno;
    }
    if (n == 0)
      return EIO;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// fsync of the directory holding `path`, so that a rename survives a crash. File systems that
// cannot sync a directory (EINVAL) are left as they are.
int sync_directory(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    return errno;
  const int rc = ::fsync(fd) == 0 || errno == EINVAL ? 0 : errno;
  ::close(fd);
  return rc;
}

}  // namespace

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  std::error_code ec;
  if (fs::is_directory(path_, ec))
    throw OutputError(path_.string() + ": is a directory");
  // Hidden, in the same directory (a rename does not cross file systems), per process; O_EXCL
  // with a counter so that two writers of one name never share a temporary file.
  for (int attempt = 0;; ++attempt) {
    temp_ = path_.parent_path() /
            fmt::format(".{}.tmp.{}-{}", path_.filename().string(), ::getpid(), attempt);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ >= 0)
      return;
    if (errno != EEXIST || attempt >= 100)
      fail(path_, "cannot create a file in its directory", errno);
  }
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0)
    ::close(fd_);
  if (!committed_)
    ::unlink(temp_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
  if (const int e = write_all(fd_, bytes); e != 0)
    fail(path_, "cannot write", e);
}

void AtomicFile::commit() {
  int error = ::fsync(fd_) == 0 ? 0 : errno;
  if (::close(fd_) != 0 && error == 0)
    error = errno;
  fd_ = -1;
  if (error == 0 && ::rename(temp_.c_str(), path_.c_str()) != 0)
    error = errno;
  if (error != 0)
    fail(path_, "cannot write", error);
  committed_ = true;
  if (const int e = sync_directory(path_); e != 0)
    fail(path_, "written, but its directory cannot be flushed", e);
}

void create_output_directory(const fs::path& dir, std::string_view key) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw OutputError(std::string(key) + ": cannot create '" + dir.string() + "': " + ec.message());
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

namespace {

// The writer's process id of a temporary file name ".NAME.tmp.PID-N", or 0.
pid_t temporary_owner(const std::string& name) {
  if (name.empty() || name.front() != '.')
    return 0;
  const auto tmp = name.rfind(".tmp.");
  const auto dash = name.rfind('-');
  if (tmp == std::string::npos || dash == std::string::npos || dash < tmp + 6)
    return 0;
  const std::string pid = name.substr(tmp + 5, dash - tmp - 5);
  const std::string n = name.substr(dash + 1);
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos && s.size() < 10;
  };
  return digits(pid) && digits(n) ? static_cast<pid_t>(std::stol(pid)) : 0;
}

}  // namespace

std::size_t remove_stale_temporaries(const fs::path& dir) noexcept {
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t owner = temporary_owner(it->path().filename().string());
    // kill(pid, 0) sends nothing: it only asks whether the process exists.
    if (owner > 0 && ::kill(owner, 0) != 0 && errno == ESRCH) {
      std::error_code rm;
      removed += fs::remove(it->path(), rm) ? 1 : 0;
    }
  }
  return removed;
}

LineAppender::LineAppender(const fs::path& path, std::optional<std::uint64_t> keep_bytes)
    : path_(path) {
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (keep_bytes ? 0 : O_TRUNC);
  fd_ = ::open(path.c_str(), flags, 0644);
  if (fd_ < 0)
    fail(path, "cannot open for writing", errno);
  if (keep_bytes) {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const int e = errno;
      ::close(fd_);
      fail(path, "cannot read its size", e);
    }
    if (static_cast<std::uint64_t>(st.st_size) < *keep_bytes) {
      ::close(fd_);
      throw InvalidInput(path.string() + ": has " + std::to_string(st.st_size) +
                         " bytes but the checkpoint recorded " + std::to_string(*keep_bytes) +
                         " (the file was truncated or replaced)");
    }
    if (::ftruncate(fd_, static_cast<off_t>(*keep_bytes)) != 0) {
      const int e = errno;
      ::close(fd_);
      fail(path, "cannot drop the lines written after the checkpoint", e);
    }
    bytes_ = *keep_bytes;
  }
}

LineAppender::~LineAppender() {
  if (fd_ >= 0)
    ::close(fd_);
}

void LineAppender::append(std::string_view text) {
  if (const int e = write_all(fd_, text); e != 0) {
    // A partial line would make the next append start mid-row: cut the file back.
    // Best effort: the write error is what the user needs to see.
    [[maybe_unused]] const int cut = ::ftruncate(fd_, static_cast<off_t>(bytes_));
    fail(path_, "cannot append", e);
  }
  bytes_ += text.size();
}

void LineAppender::sync() {
  if (::fsync(fd_) != 0)
    fail(path_, "cannot flush to the disk", errno);
}

}  // namespace sphns
