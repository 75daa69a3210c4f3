#pragma once
/// \file
/// Output files that are never seen half written, and line files that keep every finished line.
///
/// Every file sphns writes (summaries, configurations, checkpoints, snapshots, collections,
/// reports, pair lists) goes through AtomicFile (write_file_atomically for one string); the one
/// file that grows while a run goes on (series.csv) goes through LineAppender. Both throw
/// OutputError naming the file and the operating system's reason (for example "No space left on
/// device"), and leave the previous content of the file in place when they fail.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>

namespace sphns {

/// A file written in pieces that replaces `path` only when complete: the bytes go to a
/// temporary file in the same directory (".NAME.tmp.PID-N"), which commit() flushes to the disk
/// (fsync), renames over `path` (atomic on POSIX file systems) and whose directory entry it
/// flushes too. A reader sees the old file or the whole new one, never a part; after a crash
/// the file is one of the two. Destroyed without commit() (an exception, a failed write), the
/// temporary file is removed and `path` is untouched. Every failure throws OutputError naming
/// `path` and the operating system's reason.
class AtomicFile {
 public:
  /// Creates the temporary file. Throws OutputError when `path` is a directory or its
  /// directory cannot hold a new file (missing, read-only, full).
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends `bytes` (no user-space buffer: pass large pieces).
  void write(std::string_view bytes);
  /// Flushes, closes and renames the temporary file over `path`.
  void commit();
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Creates the directory `dir` and its parents (nothing to do when it exists). Throws
/// OutputError "`key`: cannot create 'DIR': REASON" (`key`: the setting that named it, e.g.
/// "output.directory").
void create_output_directory(const std::filesystem::path& dir, std::string_view key);

/// Replaces `path` by `content` through an AtomicFile. Throws OutputError naming `path`.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Removes from `dir` the temporary files of AtomicFile writers that were killed before they
/// committed (".NAME.tmp.PID-N" whose process PID no longer exists), as a resumed run does
/// before it writes again; files of running processes are left alone. Returns how many were
/// removed. Never throws (a file it cannot remove is left).
std::size_t remove_stale_temporaries(const std::filesystem::path& dir) noexcept;

/// A text file that grows by whole lines: each append() is handed to the operating system at
/// once (one write(2) per line, no user-space buffer), so a run that is interrupted or killed
/// keeps every line it finished; sync() flushes them to the disk (at checkpoints).
class LineAppender {
 public:
  /// Opens `path` for appending. With `keep_bytes`, keeps exactly the first `keep_bytes` bytes
  /// of an existing file (a resumed run drops the lines written after its checkpoint) and
  /// throws InvalidInput if the file is shorter; without, starts an empty file. Throws
  /// OutputError naming `path` when it cannot be opened.
  explicit LineAppender(const std::filesystem::path& path,
                        std::optional<std::uint64_t> keep_bytes = std::nullopt);
  ~LineAppender();
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;

  /// Appends `text` (normally one line with its '\n'). Throws OutputError naming the file when
  /// the write fails or is short; the bytes() count then still ends at the last whole append.
  void append(std::string_view text);
  /// Flushes the appended lines to the disk (fsync). Throws OutputError on failure.
  void sync();
  /// The file's length: the bytes kept at opening plus every successful append.
  [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
};

}  // namespace sphns
