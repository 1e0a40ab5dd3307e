#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "temp_dir.hpp"

using ::testing::HasSubstr;

namespace dragdem::io {
namespace {

using iotest::slurp;
using iotest::spit;

class AtomicFile : public iotest::TempDirTest {
 protected:
  // Every name in the directory (temporaries are hidden dot files).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

TEST_F(AtomicFile, CreatesAndReplacesContent) {
  const auto target = dir / "state.bin";
  write_file_atomically(target, "first version, rather long\n");
  EXPECT_EQ(read_file(target), "first version, rather long\n");
  const std::string binary("a\0b\xff\n", 5);
  write_file_atomically(target, binary);
  EXPECT_EQ(read_file(target), binary);
  EXPECT_EQ(names(), std::vector<std::string>{"state.bin"});
}

TEST_F(AtomicFile, WritesEmptyFileAndRelativePath) {
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  write_file_atomically("plain.txt", "");
  std::filesystem::current_path(cwd);
  EXPECT_TRUE(std::filesystem::exists(dir / "plain.txt"));
  EXPECT_EQ(read_file(dir / "plain.txt"), "");
  EXPECT_EQ(names(), std::vector<std::string>{"plain.txt"});
}

TEST_F(AtomicFile, KeepsThePermissionsOfTheReplacedFile) {
  const auto target = dir / "config.json";
  write_file_atomically(target, "{}");
  std::filesystem::permissions(target, std::filesystem::perms::owner_read |
                                           std::filesystem::perms::owner_write |
                                           std::filesystem::perms::group_read);
  write_file_atomically(target, "{\"a\": 1}");
  struct stat st {};
  ASSERT_EQ(::stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST_F(AtomicFile, ParentIsARegularFile) {
  spit(dir / "plainfile", "x");
  const auto target = dir / "plainfile" / "out.txt";
  try {
    write_file_atomically(target, "data");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(target.string()));
    EXPECT_THAT(e.what(), HasSubstr("Not a directory"));
  }
  EXPECT_EQ(slurp(dir / "plainfile"), "x");
  EXPECT_EQ(names(), std::vector<std::string>{"plainfile"});
}

TEST_F(AtomicFile, ParentDoesNotExist) {
  const auto target = dir / "no" / "such" / "dir" / "out.txt";
  EXPECT_THROW(write_file_atomically(target, "data"), Error);
  EXPECT_TRUE(names().empty());
}

TEST_F(AtomicFile, FailsInsideProc) {
  // /proc refuses new files even to root.
  const std::filesystem::path target = "/proc/dragdem-io-test-file";
  try {
    write_file_atomically(target, "data");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(target.string()));
  }
  EXPECT_FALSE(std::filesystem::exists(target));
}

// Issue 34, defect 17: every reader goes through read_file, which refuses a
// device or a pipe at once instead of reading /dev/zero until memory runs out.
TEST_F(AtomicFile, ReadersRefuseADeviceAtOnce) {
  for (const char* device : {"/dev/zero", "/dev/null"}) {
    for (auto read : {&read_file, &read_text_file}) {
      try {
        (void)read(device);
        FAIL() << "read " << device;
      } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr(device));
        EXPECT_THAT(e.what(), HasSubstr("not a regular file"));
      }
    }
  }
}

TEST_F(AtomicFile, TargetIsADirectoryKeepsItAndLeavesNoTemporary) {
  std::filesystem::create_directory(dir / "sub");
  spit(dir / "sub" / "inside", "keep");
  try {
    write_file_atomically(dir / "sub", "data");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("sub"));
    EXPECT_THAT(e.what(), HasSubstr("rename"));
  }
  EXPECT_EQ(slurp(dir / "sub" / "inside"), "keep");
  EXPECT_EQ(names(), std::vector<std::string>{"sub"});
}

TEST_F(AtomicFile, ReadOnlyDirectoryKeepsTheOldFile) {
  const auto target = dir / "bed.chk";
  write_file_atomically(target, "old");
  std::filesystem::permissions(
      dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  if (::geteuid() == 0 || ::access(dir.c_str(), W_OK) == 0)
    GTEST_SKIP() << "running as root: directory permissions do not stop writes (the other "
                    "failure tests cover this path)";
  EXPECT_THROW(write_file_atomically(target, "new"), Error);
  EXPECT_EQ(read_file(target), "old");
  EXPECT_EQ(names(), std::vector<std::string>{"bed.chk"});
}

// A full disk, simulated with the file size limit: write() fails with EFBIG
// part way, which works as root too.
TEST_F(AtomicFile, FailedWriteKeepsTheOldFileAndRemovesTheTemporary) {
  const auto target = dir / "big.bin";
  write_file_atomically(target, "old content");
  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomically(target, std::string(1 << 20, 'z'));
  } catch (const Error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_THAT(message, HasSubstr(target.string()));
  EXPECT_THAT(message, HasSubstr("write"));
  EXPECT_THAT(message, HasSubstr("File too large"));
  EXPECT_EQ(read_file(target), "old content");
  EXPECT_EQ(names(), std::vector<std::string>{"big.bin"});
}

TEST_F(AtomicFile, StaleTemporariesOfDeadProcessesAreRemovedOthersKept) {
  // A process that has exited (and been reaped): its pid runs nothing now.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string dead = ".checkpoint.ckpt.tmp-" + std::to_string(child) + "-3d69708d-2";
  const std::string alive = ".checkpoint.ckpt.tmp-" + std::to_string(::getpid()) + "-3d69708d-0";
  for (const std::string& name : {dead, alive, std::string("checkpoint.ckpt"), std::string(".notes.tmp-x-1"),
                                  std::string(".a.tmp-") + std::to_string(child)})
    spit(dir / name, "bytes");
  EXPECT_EQ(remove_stale_temporaries(dir), std::vector<std::string>{dead});
  std::vector<std::string> kept{alive, std::string(".a.tmp-") + std::to_string(child), ".notes.tmp-x-1",
                                "checkpoint.ckpt"};
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(names(), kept);
  EXPECT_EQ(remove_stale_temporaries(dir / "missing"), std::vector<std::string>{});
}

TEST_F(AtomicFile, ReadFileMissingNamesThePath) {
  const auto missing = dir / "missing.txt";
  try {
    (void)read_file(missing);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing.string()));
    EXPECT_THAT(e.what(), HasSubstr("No such file"));
  }
  EXPECT_THROW((void)read_file(dir), Error);  // a directory
}

TEST_F(AtomicFile, OutputFileGzipRoundTripAndTruncation) {
  const auto gz = dir / "text.gz";
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "line " + std::to_string(i) + "\n";
  {
    OutputFile out(gz, OutputFile::Compression::gzip);
    out.write(text.substr(0, 1000));
    out.write(text.substr(1000));
    out.close();
  }
  const std::string raw = read_file(gz);
  ASSERT_GE(raw.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(raw[0]), 0x1f);
  EXPECT_LT(raw.size(), text.size());
  EXPECT_EQ(read_text_file(gz), text);

  // Two concatenated gzip members read as one stream.
  spit(dir / "two.gz", raw + raw);
  EXPECT_EQ(read_text_file(dir / "two.gz"), text + text);

  spit(dir / "cut.gz", raw.substr(0, raw.size() / 2));
  try {
    (void)read_text_file(dir / "cut.gz");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cut.gz"));
    EXPECT_THAT(e.what(), HasSubstr("truncated"));
  }
  // A plain file passes through unchanged.
  spit(dir / "plain.txt", "abc\n");
  EXPECT_EQ(read_text_file(dir / "plain.txt"), "abc\n");
}

TEST_F(AtomicFile, OutputFileReportsUnwritablePath) {
  spit(dir / "f", "x");
  EXPECT_THROW(OutputFile(dir / "f" / "g", OutputFile::Compression::none), Error);
  EXPECT_THROW(OutputFile(dir / "f" / "g.gz", OutputFile::Compression::gzip), Error);
}

// The class of issue 34's defect 2: a link already in an output's place
// (planted in a run directory) must be replaced, never written through.
// Every way the io layer writes a file is tried against a symbolic link and
// a hard link to a victim; the victim keeps its bytes and its mode.
TEST_F(AtomicFile, NoWriterWritesThroughALinkInItsPlace) {
  const auto victim = dir / "victim.txt";
  const std::vector<std::pair<std::string, std::function<void(const std::filesystem::path&)>>> writers = {
      {"write_file_atomically", [](const auto& p) { write_file_atomically(p, "new\n"); }},
      {"OutputFile", [](const auto& p) {
         OutputFile f(p, OutputFile::Compression::none);
         f.write("new\n");
         f.close();
       }},
      {"OutputFile gzip", [](const auto& p) {
         OutputFile f(p, OutputFile::Compression::gzip);
         f.write("new\n");
         f.close();
       }},
  };
  for (const auto& [what, write] : writers) {
    for (const bool hard : {false, true}) {
      SCOPED_TRACE(what + (hard ? " over a hard link" : " over a symbolic link"));
      spit(victim, "precious\n");
      ::chmod(victim.c_str(), 0600);
      const auto link = dir / "output.txt";
      std::filesystem::remove(link);
      if (hard)
        std::filesystem::create_hard_link(victim, link);
      else
        std::filesystem::create_symlink(victim, link);
      write(link);
      EXPECT_EQ(read_file(victim), "precious\n");
      EXPECT_FALSE(std::filesystem::is_symlink(link));
      EXPECT_EQ(read_text_file(link), "new\n");
      struct stat st {};
      ASSERT_EQ(::stat(victim.c_str(), &st), 0);
      EXPECT_EQ(st.st_mode & 0777, 0600u);
      EXPECT_EQ(st.st_nlink, 1u);
    }
  }
  // A directory of outputs: a link in its place becomes a real directory.
  std::filesystem::create_directory(dir / "elsewhere");
  std::filesystem::create_directory_symlink(dir / "elsewhere", dir / "vtk");
  make_output_subdirectory(dir / "vtk");
  EXPECT_FALSE(std::filesystem::is_symlink(dir / "vtk"));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "vtk"));
  write_file_atomically(dir / "vtk" / "frame.vtu", "x");
  EXPECT_TRUE(std::filesystem::is_empty(dir / "elsewhere"));
  make_output_subdirectory(dir / "vtk");  // an existing directory stays
  EXPECT_TRUE(std::filesystem::exists(dir / "vtk" / "frame.vtu"));
  spit(dir / "plain", "x");
  EXPECT_THROW(make_output_subdirectory(dir / "plain"), Error);
}

TEST(ParseNumbers, StrictWholeField) {
  double v = 0;
  EXPECT_TRUE(parse_double("1.5e3", v));
  EXPECT_EQ(v, 1500.0);
  EXPECT_TRUE(parse_double("+2", v));
  EXPECT_EQ(v, 2.0);
  EXPECT_TRUE(parse_double("-0.25", v));
  EXPECT_EQ(v, -0.25);
  EXPECT_FALSE(parse_double("", v));
  EXPECT_FALSE(parse_double("1.2.3", v));
  EXPECT_FALSE(parse_double("12abc", v));
  EXPECT_FALSE(parse_double("++1", v));
  EXPECT_FALSE(parse_double("1e999", v));
  std::int64_t i = 0;
  EXPECT_TRUE(parse_int64("-42", i));
  EXPECT_EQ(i, -42);
  EXPECT_TRUE(parse_int64("+7", i));
  EXPECT_EQ(i, 7);
  EXPECT_FALSE(parse_int64("4.0", i));
  EXPECT_FALSE(parse_int64("x", i));
  // One sign at most (issue 34): "+-2" was read as -2.
  for (const char* two_signs : {"+-2", "-+2", "++2", "--2", "+-", "+", "-", "+ 2"}) {
    EXPECT_FALSE(parse_double(two_signs, v)) << two_signs;
    EXPECT_FALSE(parse_int64(two_signs, i)) << two_signs;
  }
}

}  // namespace
}  // namespace dragdem::io
