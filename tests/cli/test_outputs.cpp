// What the writing commands may write (issue 34's first classes): never
// through a link planted in an output's place, never onto their own input,
// an existing output only with --force (which empties what it replaces), and
// one run in a directory at a time.
//
// Each test runs the real `dragdem` binary in a fresh temporary directory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../support/command.hpp"
#include "../support/temp_dir.hpp"
#include "../support/text.hpp"
#include "../support/tiny_config.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using Result = dragdem::testing::CommandResult;
using dragdem::testing::slurp;

// The tiny run with every frame output on, so that every file a run can
// write is written.
const std::string kTiny =
    dragdem::testing::tiny_config("tiny", "dump_every = 200\nvtk_every = 400\ncontacts_every = 400\n");

class Outputs : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dragdem::testing::make_temp_dir("outputs");
    work = root_ / "work";
    fs::create_directory(work);
    put("tiny.toml", kTiny);
  }
  void TearDown() override { dragdem::testing::finish_temp_dir(root_, HasFailure()); }

  Result cli(const std::vector<std::string>& args) const {
    return dragdem::testing::run_in(work, DRAGDEM_CLI, args, root_ / "output.txt", 300);
  }
  fs::path put(const std::string& name, const std::string& bytes) const {
    EXPECT_TRUE(dragdem::testing::spit(work / name, bytes)) << name;
    return work / name;
  }
  // A file outside the run directory that a planted link points at.
  fs::path victim(const std::string& name) const {
    fs::create_directories(root_ / "victims");
    const fs::path p = root_ / "victims" / name;
    EXPECT_TRUE(dragdem::testing::spit(p, "precious " + name + "\n"));
    return p;
  }
  bool intact(const fs::path& v) const { return slurp(v) == "precious " + v.filename().string() + "\n"; }

  fs::path work;

 private:
  fs::path root_;
};

// Defect 2: every file a run writes, and its vtk/ and snapshots/
// directories, planted as links to files outside: none is written through.
TEST_F(Outputs, NoOutputIsWrittenThroughALinkPlantedInItsPlace) {
  const std::vector<std::string> files = {"config.toml", "series.csv", "series.csv.gz", "profile_theta.csv",
                                          "dump.lammpstrj", "contacts.dump", "frames.pvd", "summary.json",
                                          "final.ckpt"};
  fs::create_directories(work / "x");
  std::map<std::string, fs::path> victims;
  for (const auto& f : files) fs::create_symlink(victims[f] = victim(f), work / "x" / f);
  const fs::path elsewhere = work.parent_path() / "victims" / "dir";
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, work / "x" / "vtk");
  fs::create_directory_symlink(elsewhere, work / "x" / "snapshots");
  // summary.json and final.ckpt are there (as links): the run is replaced only with --force.
  const auto r = cli({"run", "tiny.toml", "-o", "x", "-q", "--force"});
  ASSERT_EQ(r.code, 0) << r;
  const auto s = cli({"snapshot", "x"});
  ASSERT_EQ(s.code, 0) << s;
  for (const auto& [f, v] : victims) EXPECT_TRUE(intact(v)) << f << " was written through its link";
  EXPECT_TRUE(fs::is_empty(elsewhere)) << "vtk/ or snapshots/ was written through its link";
  for (const auto& f : {"series.csv", "dump.lammpstrj", "contacts.dump", "frames.pvd", "summary.json", "final.ckpt"})
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(work / "x" / f))) << f;
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(work / "x" / "vtk")));
  EXPECT_TRUE(fs::exists(work / "x" / "snapshots" / "final.png"));
}

// A directory with no finished run in it needs no --force; its planted
// link is replaced all the same.
TEST_F(Outputs, AFreshRunReplacesALinkWithoutForce) {
  fs::create_directories(work / "y");
  const fs::path v = victim("series.csv");
  fs::create_symlink(v, work / "y" / "series.csv");
  const auto r = cli({"run", "tiny.toml", "-o", "y", "-q"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(intact(v));
  EXPECT_THAT(slurp(work / "y" / "series.csv"), HasSubstr("t,x,F_D"));
}


// Defect 4, for every command that writes a file of the user's naming: onto
// its own input it is refused even with --force (the input keeps its
// bytes); onto another existing file it is refused without --force and done
// with it.
TEST_F(Outputs, NoCommandWritesOntoItsInputOrAnExistingFileWithoutForce) {
  // A LAMMPS data file to import: the tiny bed, exported.
  ASSERT_EQ(cli({"export-lammps", "tiny.toml", "-q", "-o", "exported"}).code, 0);
  fs::create_directories(work / "e");
  fs::copy_file(work / "tiny.toml", work / "e" / "in.drag");  // a configuration where export writes its script
  struct Writer {
    std::string what;
    std::vector<std::string> args;  // without -o
    std::string input;              // the input file
    std::string onto_input;         // the -o that writes onto it
    std::string output;             // the -o of a fresh output
    std::string file;               // the file that output writes
  };
  const std::vector<Writer> writers = {
      {"prepare", {"prepare", "tiny.toml", "-q"}, "tiny.toml", "tiny.toml", "bed.ckpt", "bed.ckpt"},
      {"import",
       {"import", "exported/bed.data", "--grain-types", "1", "--wall-types", "2", "--intruder-types", "3", "-q"},
       "exported/bed.data", "exported/bed.data", "imported.ckpt", "imported.ckpt"},
      {"export-lammps", {"export-lammps", "e/in.drag", "-q"}, "e/in.drag", "e", "lmp", "lmp/in.drag"},
  };
  for (const auto& w : writers) {
    SCOPED_TRACE(w.what);
    const std::string before = slurp(work / w.input);
    auto args = w.args;
    args.insert(args.end(), {"-o", w.onto_input, "--force"});
    const auto onto = cli(args);
    EXPECT_EQ(onto.code, 1) << onto;
    EXPECT_THAT(onto.output, HasSubstr("is this command's input")) << onto;
    EXPECT_EQ(slurp(work / w.input), before);
    // An existing output: refused without --force (and kept), replaced with it.
    fs::create_directories((work / w.file).parent_path());
    EXPECT_TRUE(dragdem::testing::spit(work / w.file, "user's file\n"));
    args = w.args;
    args.insert(args.end(), {"-o", w.output});
    const auto refused = cli(args);
    EXPECT_EQ(refused.code, 1) << refused;
    EXPECT_THAT(refused.output, HasSubstr("exists: refusing to replace it")) << refused;
    EXPECT_THAT(refused.output, HasSubstr("--force")) << refused;
    EXPECT_EQ(slurp(work / w.file), "user's file\n");
    args.push_back("--force");
    const auto forced = cli(args);
    EXPECT_EQ(forced.code, 0) << forced;
    EXPECT_NE(slurp(work / w.file), "user's file\n");
  }
}


// Defect 6: --force empties what it replaces. A run with every frame output,
// its snapshots and a long run's series.csv.gz, replaced by a run without
// them: nothing of the old run is left to be read as the new one's, and a
// file of the user's stays. A bed inside the directory it would remove is
// refused, and nothing is removed.
TEST_F(Outputs, ForceLeavesNothingOfTheRunItReplaces) {
  ASSERT_EQ(cli({"run", "tiny.toml", "-o", "x", "-q"}).code, 0);
  ASSERT_EQ(cli({"snapshot", "x"}).code, 0);
  EXPECT_TRUE(dragdem::testing::spit(work / "x" / "series.csv.gz", "an older, longer run's series"));
  EXPECT_TRUE(dragdem::testing::spit(work / "x" / "notes.txt", "mine\n"));
  const auto refused = cli({"run", "tiny.toml", "-o", "x", "-q", "--force", "--bed", "x/final.ckpt"});
  EXPECT_EQ(refused.code, 1) << refused;
  EXPECT_THAT(refused.output, HasSubstr("which this run reads")) << refused;
  EXPECT_TRUE(fs::exists(work / "x" / "final.ckpt"));
  EXPECT_TRUE(fs::exists(work / "x" / "vtk"));
  const auto r = cli({"run", "tiny.toml", "-o", "x", "-q", "--force", "--set", "output.dump_every=0", "--set",
                      "output.vtk_every=0", "--set", "output.contacts_every=0"});
  ASSERT_EQ(r.code, 0) << r;
  for (const char* gone : {"series.csv.gz", "dump.lammpstrj", "contacts.dump", "frames.pvd", "vtk", "snapshots"})
    EXPECT_FALSE(fs::exists(fs::symlink_status(work / "x" / gone))) << gone << " of the replaced run is still there";
  for (const char* kept : {"series.csv", "summary.json", "final.ckpt", "config.toml", "notes.txt"})
    EXPECT_TRUE(fs::exists(work / "x" / kept)) << kept;
  EXPECT_EQ(slurp(work / "x" / "notes.txt"), "mine\n");
}

// Defect 5: while one run writes a directory, a second run and a resume of
// it are refused, naming the directory; the first run's outputs are its own.
TEST_F(Outputs, ASecondRunOnTheSameDirectoryIsRefusedWhileOneRuns) {
  const std::string cmd = "cd " + dragdem::testing::quote(work.string()) + " && exec " + DRAGDEM_CLI +
                          " run tiny.toml -o x -q --set intruder.travel=60 --set output.dump_every=0 --set "
                          "output.vtk_every=0 --set output.contacts_every=0 >first.log 2>&1";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // config.toml is written once the bed is there and the drag begins.
  for (int i = 0; i < 10000 && !fs::exists(work / "x" / "config.toml"); ++i) ::usleep(1000);
  ASSERT_TRUE(fs::exists(work / "x" / "run.lock"));
  const auto second = cli({"run", "tiny.toml", "-o", "x", "-q", "--force", "--set", "material.mu=0.5"});
  const auto resume = cli({"run", "--resume", "x", "-q"});
  int status = 0;
  const bool first_still_running = ::waitpid(pid, &status, WNOHANG) == 0;
  ::kill(pid, SIGINT);
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(first_still_running) << "the first run ended before the second was tried: make it longer";
  for (const auto& r : {second, resume}) {
    EXPECT_EQ(r.code, 1) << r;
    EXPECT_THAT(r.output, HasSubstr("another dragdem run")) << r;
    EXPECT_THAT(r.output, HasSubstr("x")) << r;
  }
  EXPECT_THAT(slurp(work / "x" / "config.toml"), HasSubstr("mu = 0.1"));
  // Once it has stopped, its directory is free again: the resume goes on.
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(work / "first.log");
  const auto later = cli({"run", "--resume", "x", "-q"});
  EXPECT_THAT(later.output, testing::Not(HasSubstr("another dragdem run"))) << later;
}

}  // namespace
