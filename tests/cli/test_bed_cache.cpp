// The files of the bed cache that a run, `prepare`, a sweep (and so a Slurm
// bed task, which runs `prepare`) read back (issue 34, defect 20): a bed
// bed-<key>.ckpt, a shared bed bed-base-<key>.ckpt and an interrupted pour
// bed-<key>.pour.ckpt. Each kind, damaged each way (a flipped byte, cut
// short, not a checkpoint, another bed's), is moved aside as
// <name>.corrupt-<n>, byte for byte, and the bed poured again to the same
// drag; nothing kept before is touched. (Python's readers go through the
// same obtain_bed: tests/python/test_hardening.py.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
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
using dragdem::testing::spit;

class BedCache : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dragdem::testing::make_temp_dir("bed-cache");
    work = root_ / "work";
    fs::create_directory(work);
  }
  void TearDown() override { dragdem::testing::finish_temp_dir(root_, HasFailure()); }

  Result cli(const std::vector<std::string>& args) const {
    return dragdem::testing::run_in(work, DRAGDEM_CLI, args, root_ / "output.txt", 300);
  }
  // The tiny run with its beds cached in work/beds; `bed_extra` goes under [bed].
  void config(const std::string& bed_extra = "") const {
    std::string t = dragdem::testing::tiny_config("tiny");
    t = std::regex_replace(t, std::regex("cache = \"\""), "cache = \"beds\"\n" + bed_extra);
    ASSERT_TRUE(spit(work / "tiny.toml", t));
  }
  // The cache's files named like `pattern` (a regex on the file name).
  std::vector<fs::path> cached(const std::string& pattern) const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(work / "beds"))
      if (std::regex_match(e.path().filename().string(), std::regex(pattern))) out.push_back(e.path());
    return out;
  }
  // Runs the drag to `dir`: its series, or "" after a failure.
  std::string drag(const std::string& dir, Result* out = nullptr) const {
    const Result r = cli({"run", "tiny.toml", "-o", dir, "-q"});
    if (out) *out = r;
    EXPECT_EQ(r.code, 0) << r;
    return r.code == 0 ? slurp(work / dir / "series.csv") : "";
  }

  fs::path work;

 private:
  fs::path root_;
};

// "run3", "bed.ckpt.corrupt-3": a name and a number (appended, not `"run" +`,
// which gcc 12 warns about wrongly: -Wrestrict).
std::string numbered(std::string name, int n) { return name.append(std::to_string(n)); }

// The ways a cached file is found damaged; `other` is a valid checkpoint of another bed.
std::vector<std::pair<std::string, std::string>> damaged(const std::string& good, const std::string& other) {
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  return {{"a flipped byte", flipped},
          {"cut short", good.substr(0, good.size() / 2)},
          {"not a checkpoint", "\x1b[31mnot a checkpoint at all\n"},
          {"another bed's", other}};
}

TEST_F(BedCache, ACachedBedThatCannotBeUsedIsMovedAsideAndPouredAgain) {
  config();
  const std::string straight = drag("first");
  ASSERT_FALSE(straight.empty());
  const auto beds = cached(R"(bed-[0-9a-f]+\.ckpt)");
  ASSERT_EQ(beds.size(), 1u);
  const fs::path bed = beds.front();
  ASSERT_EQ(cli({"prepare", "tiny.toml", "--set", "run.seed=2", "-o", "other.ckpt", "-q"}).code, 0);
  int n = 0;
  for (const auto& [how, bytes] : damaged(slurp(bed), slurp(work / "other.ckpt"))) {
    ASSERT_TRUE(spit(bed, bytes));
    Result r;
    EXPECT_EQ(drag(numbered("run", ++n), &r), straight) << how;
    const fs::path kept = numbered(bed.string() + ".corrupt-", n);
    EXPECT_THAT(r.output, HasSubstr("moved aside as beds/" + kept.filename().string())) << how << r;
    EXPECT_THAT(r.output, HasSubstr("poured from the start")) << how;
    EXPECT_EQ(slurp(kept), bytes) << how << ": not kept byte for byte";
    EXPECT_EQ(cached(R"(.*\.corrupt-\d+)").size(), static_cast<std::size_t>(n)) << how << ": a kept copy went";
  }
  EXPECT_EQ(drag("cached"), straight);
}

// `prepare` (what a sweep and a Slurm bed task run) and a run, given an
// interrupted pour they cannot continue: it is kept aside and the pour starts again.
TEST_F(BedCache, AnInterruptedPourThatCannotBeContinuedIsMovedAsideAndPouredAgain) {
  config();
  const std::string straight = drag("first");
  const fs::path bed = cached(R"(bed-[0-9a-f]+\.ckpt)").at(0);
  const fs::path pour = std::regex_replace(bed.string(), std::regex(R"(\.ckpt$)"), ".pour.ckpt");
  const std::string good = slurp(bed);  // a checkpoint, but a bed's, not a pour's
  int n = 0;
  for (const auto& [how, bytes] : damaged(good, good)) {
    fs::remove(bed);
    ASSERT_TRUE(spit(pour, bytes));
    const bool by_prepare = ++n % 2 == 1;
    const Result r =
        by_prepare ? cli({"prepare", "tiny.toml", "-q"}) : cli({"run", "tiny.toml", "-o", numbered("r", n), "-q"});
    EXPECT_EQ(r.code, 0) << how << r;
    const fs::path kept = numbered(pour.string() + ".corrupt-", n);
    EXPECT_THAT(r.output, HasSubstr("an interrupted pour of this bed")) << how << r;
    EXPECT_EQ(slurp(kept), bytes) << how;
    EXPECT_FALSE(fs::exists(pour)) << how;
    EXPECT_TRUE(fs::exists(bed)) << how;
  }
  EXPECT_EQ(drag("cached"), straight);
}

TEST_F(BedCache, ASharedBedThatCannotBeUsedIsMovedAsideAndPouredAgain) {
  config("placement = \"inserted\"\n");
  const std::string straight = drag("first");
  const auto base = cached(R"(bed-base-[0-9a-f]+\.ckpt)");
  ASSERT_EQ(base.size(), 1u);
  const std::string good = slurp(base.front());
  int n = 0;
  for (const auto& [how, bytes] : damaged(good, slurp(cached(R"(bed-[0-9a-f]+\.ckpt)").at(0)))) {
    for (const auto& b : cached(R"(bed-[0-9a-f]+\.ckpt)")) fs::remove(b);  // the carved bed: carved again
    ASSERT_TRUE(spit(base.front(), bytes));
    Result r;
    EXPECT_EQ(drag(numbered("run", ++n), &r), straight) << how;
    EXPECT_THAT(r.output, HasSubstr("the cached shared bed")) << how << r;
    EXPECT_EQ(slurp(numbered(base.front().string() + ".corrupt-", n)), bytes) << how;
  }
}

// A sweep's cases read the bed through `dragdem run`: a damaged bed fails no case.
TEST_F(BedCache, ASweepsCasesPourADamagedBedAgainAndNoneFails) {
  const std::string campaign = R"([campaign]
name = "cache"
output = "camp"
[base]
bed.width = 12
bed.grains = 60
bed.settle_max_time = 2
bed.allow_unsettled = true
intruder.length_x = 2
intruder.length_y = 2
intruder.travel = 0.2
[[grid]]
name = "g"
shapes = ["S3"]
mu = [0.1]
velocities = [VS]
depths = [2]
)";
  ASSERT_TRUE(spit(work / "c.toml", std::regex_replace(campaign, std::regex("VS"), "1")));
  ASSERT_EQ(cli({"sweep", "c.toml", "-q"}).code, 0);
  std::vector<fs::path> beds;
  for (const auto& e : fs::directory_iterator(work / "camp" / "beds"))
    if (std::regex_match(e.path().filename().string(), std::regex(R"(bed-[0-9a-f]+\.ckpt)"))) beds.push_back(e.path());
  ASSERT_EQ(beds.size(), 1u);
  ASSERT_TRUE(spit(beds[0], slurp(beds[0]).substr(0, 100)));
  ASSERT_TRUE(spit(work / "c.toml", std::regex_replace(campaign, std::regex("VS"), "1, 2")));
  const Result r = cli({"sweep", "c.toml", "-q"});
  EXPECT_EQ(r.code, 0) << r;
  EXPECT_EQ(slurp(beds[0].string() + ".corrupt-1").size(), 100u);
  std::size_t done = 0;
  for (const auto& e : fs::recursive_directory_iterator(work / "camp" / "cases"))
    done += e.path().filename() == "summary.json";
  EXPECT_EQ(done, 2u);
}

}  // namespace
