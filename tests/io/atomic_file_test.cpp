// AtomicFile / write_file_atomically and LineAppender: whole files or none, every finished line
// kept, and failing writes that name the file. A failing disk is simulated with the file-size
// limit (RLIMIT_FSIZE, with SIGXFSZ ignored the write fails with EFBIG), which needs no
// privileges; a full tmpfs is tested by the CLI tests where mounting is possible.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/core/atomic_file.hpp"
#include "sphns/core/error.hpp"

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh, empty directory for one test.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sphns_io_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    out.push_back(e.path().filename().string());
  return out;
}

// Files may grow to `bytes` within the scope; larger writes fail with EFBIG.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previous_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_);
  }

 private:
  rlimit saved_{};
  void (*previous_)(int) = nullptr;
};

TEST(AtomicFile, WritesAndReplacesWholeFilesLeavingNoTemporary) {
  const fs::path dir = scratch("replace");
  sphns::write_file_atomically(dir / "a.txt", "first\n");
  EXPECT_EQ(read(dir / "a.txt"), "first\n");
  sphns::write_file_atomically(dir / "a.txt", "second, longer\n");
  EXPECT_EQ(read(dir / "a.txt"), "second, longer\n");
  sphns::write_file_atomically(dir / "empty", "");
  EXPECT_EQ(read(dir / "empty"), "");
  EXPECT_EQ(entries(dir).size(), 2u);  // no temporary file left behind
}

TEST(AtomicFile, WithoutCommitLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = scratch("abandon");
  sphns::write_file_atomically(dir / "a.txt", "old\n");
  {
    sphns::AtomicFile f(dir / "a.txt");
    f.write("new, never committed\n");
    EXPECT_EQ(entries(dir).size(), 2u);  // the temporary file exists while writing
  }
  EXPECT_EQ(read(dir / "a.txt"), "old\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.txt"});
}

TEST(AtomicFile, FailedWriteNamesTheFileAndKeepsTheOldContent) {
  const fs::path dir = scratch("full");
  sphns::write_file_atomically(dir / "summary.json", "old\n");
  const std::string big(1 << 16, 'x');
  try {
    const FileSizeLimit limit(4096);
    sphns::write_file_atomically(dir / "summary.json", big);
    FAIL() << "a write past the file-size limit succeeded";
  } catch (const sphns::OutputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "summary.json").string()), std::string::npos) << what;
    EXPECT_NE(what.find("cannot write"), std::string::npos) << what;
    EXPECT_NE(what.find("too large"), std::string::npos) << what;  // strerror(EFBIG)
  }
  EXPECT_EQ(read(dir / "summary.json"), "old\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, MissingDirectoryOrDirectoryTargetIsAnErrorNamingThePath) {
  const fs::path dir = scratch("missing");
  EXPECT_THROW(sphns::write_file_atomically(dir / "no" / "such" / "x", "x"), sphns::OutputError);
  try {
    sphns::write_file_atomically(dir, "x");
    FAIL() << "wrote over a directory";
  } catch (const sphns::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, StaleTemporariesOfDeadWritersAreRemoved) {
  const fs::path dir = scratch("stale");
  // PIDs never exceed 2^22 on Linux (pid_max), so 999999999 is a writer that no longer runs;
  // this process is one that does.
  const std::string dead = ".checkpoint.bin.tmp.999999999-0";
  const std::string live = ".summary.json.tmp." + std::to_string(::getpid()) + "-0";
  for (const auto& name : {dead, live, std::string(".hidden"), std::string("series.csv"),
                           std::string(".x.tmp.12ab-0")})
    sphns::write_file_atomically(dir / name, "x");
  EXPECT_EQ(sphns::remove_stale_temporaries(dir), 1u);
  auto left = entries(dir);
  std::sort(left.begin(), left.end());
  std::vector<std::string> expected{".hidden", live, ".x.tmp.12ab-0", "series.csv"};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(left, expected);
  EXPECT_EQ(sphns::remove_stale_temporaries(dir / "missing"), 0u);
}

TEST(LineAppender, KeepsEveryAppendedLineAndResumesAtARecordedLength) {
  const fs::path dir = scratch("lines");
  const fs::path file = dir / "series.csv";
  std::uint64_t after_two = 0;
  {
    sphns::LineAppender out(file);
    out.append("time,value\n");
    out.append("0,1\n");
    after_two = out.bytes();
    // Visible at once, without closing or flushing: what a killed run leaves.
    EXPECT_EQ(read(file), "time,value\n0,1\n");
    out.append("1,2\n");
    out.sync();
  }
  {
    sphns::LineAppender out(file, after_two);  // a resume from the checkpoint after row 1
    EXPECT_EQ(out.bytes(), after_two);
    EXPECT_EQ(read(file), "time,value\n0,1\n");
    out.append("1,3\n");
  }
  EXPECT_EQ(read(file), "time,value\n0,1\n1,3\n");
  sphns::LineAppender fresh(file);  // without a length: a new, empty file
  EXPECT_EQ(read(file), "");
}

TEST(LineAppender, ShorterFileThanRecordedIsRefused) {
  const fs::path dir = scratch("short");
  sphns::write_file_atomically(dir / "series.csv", "abc\n");
  try {
    sphns::LineAppender out(dir / "series.csv", 100);
    FAIL() << "accepted a file shorter than the checkpoint's length";
  } catch (const sphns::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("series.csv"), std::string::npos) << e.what();
  }
}

TEST(LineAppender, FailedAppendNamesTheFileAndKeepsTheWholeLines) {
  const fs::path dir = scratch("append_full");
  const fs::path file = dir / "series.csv";
  sphns::LineAppender out(file);
  out.append("header\n");
  const std::string row(1000, 'r');
  try {
    const FileSizeLimit limit(4096);
    for (int i = 0; i < 10; ++i)
      out.append(row + "\n");
    FAIL() << "appends past the file-size limit succeeded";
  } catch (const sphns::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  const std::string text = read(file);
  EXPECT_EQ(text.size(), out.bytes());
  EXPECT_EQ(text.back(), '\n');  // the partial line was cut back
  EXPECT_EQ((text.size() - 7) % 1001, 0u);
}

}  // namespace
