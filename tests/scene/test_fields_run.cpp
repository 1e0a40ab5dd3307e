// [fields] in a drag run (issue 35): fields.csv and fields.vti beside the
// profile, described in summary.json; the same bits on one thread and two,
// and after a stop and a resume; the VTK image read back by an XML parser
// (Debian's meshio, the reader of the .vtu tests, has no ImageData reader).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/atomic_file.hpp"
#include "io/table.hpp"
#include "run/drag_run.hpp"
#include "run_to.hpp"
#include "tiny_bed.hpp"

namespace {

using namespace dragdem;
namespace fs = std::filesystem;

const fs::path kRoot = fs::temp_directory_path() / ("dragdem-fields-run-test-" + std::to_string(getpid()));

config::Config with_fields(int threads) {
  auto c = dragdem::testing::tiny_bed("fields");
  c.run.threads = threads;
  c.intruder.travel = 3;
  c.output.checkpoint_every = 0;
  c.fields.every = 4;
  c.fields.x_min = -6;
  c.fields.x_max = 6;
  c.fields.y_min = -5;
  c.fields.y_max = 5;
  return c;
}

using dragdem::testing::run_to;

class FieldsRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kRoot);
    straight_ = run_to(with_fields(1), kRoot / "one");
  }
  static void TearDownTestSuite() { fs::remove_all(kRoot); }
  static nlohmann::json straight_;
};
nlohmann::json FieldsRun::straight_;

TEST_F(FieldsRun, TheRunWritesItsFieldsAndDescribesThem) {
  const fs::path dir = kRoot / "one";
  ASSERT_TRUE(fs::exists(dir / "fields.csv"));
  ASSERT_TRUE(fs::exists(dir / "fields.vti"));
  const auto& f = straight_.at("fields");
  EXPECT_EQ(f.at("grid").at("nx"), 25);
  EXPECT_EQ(f.at("grid").at("ny"), 21);
  EXPECT_GT(f.at("field_samples").get<int>(), 10);
  EXPECT_GE(f.at("blocks").get<int>(), 2) << "the errors need blocks to scatter";
  // The body's outline to draw: the 4 x 4 S3 disk's, about its centre.
  for (const auto& p : f.at("outline")) EXPECT_NEAR(std::hypot(p[0].get<double>(), p[1].get<double>()), 2.0, 1e-9);
  // The void behind the body, measured at the run's end (observe/void_measure.hpp).
  const auto& v = f.at("void");
  ASSERT_FALSE(v.contains("error")) << v.dump();
  EXPECT_DOUBLE_EQ(v.at("share").get<double>(), 0.5);
  EXPECT_GT(v.at("bulk_packing").get<double>(), 0.0);
  EXPECT_GE(v.at("points").get<int>(), 0);
  const auto t = io::read_table(dir / "fields.csv");
  EXPECT_EQ(t.rows(), 25u * 21u);
  // The grains fill the grid outside the body: a bed's packing fraction somewhere.
  const auto& packing = t.data.at(2);
  double top = 0;
  for (double p : packing) top = std::max(top, p);
  EXPECT_GT(top, 0.6);
  EXPECT_LT(top, 0.95);
}

TEST_F(FieldsRun, TheFieldsAreTheSameOnTwoThreadsAndAfterAResume) {
  (void)run_to(with_fields(2), kRoot / "two");
  EXPECT_EQ(io::read_file(kRoot / "two" / "fields.csv"), io::read_file(kRoot / "one" / "fields.csv"));
  const fs::path dir = kRoot / "stopped";
  EXPECT_THROW(run_to(with_fields(1), dir, 3000), run::Interrupted);
  run::RunOptions o;
  o.resume = dir;
  o.quiet = true;
  (void)run::run_drag({}, o);
  EXPECT_EQ(io::read_file(dir / "fields.csv"), io::read_file(kRoot / "one" / "fields.csv"));
  EXPECT_EQ(io::read_file(dir / "fields.vti"), io::read_file(kRoot / "one" / "fields.vti"));
}

TEST_F(FieldsRun, TheImageReadsBackAsImageDataOfTheGrid) {
  const std::string py = "import sys, xml.etree.ElementTree as E\n"
                         "r = E.parse(sys.argv[1]).getroot(); i = r.find('ImageData')\n"
                         "assert r.get('type') == 'ImageData' and i.get('WholeExtent') == '0 24 0 20 0 0'\n"
                         "o = [float(x) for x in i.get('Origin').split()]; assert o[:2] == [-6.0, -5.0]\n"
                         "a = {d.get('Name'): d.text.split() for d in i.iter('DataArray')}\n"
                         "assert all(len(v) == 525 for v in a.values()) and 'packing' in a and 'pressure_err' in a\n";
  const fs::path script = kRoot / "read_vti.py";
  io::write_file_atomically(script, py);
  const std::string cmd = "python3 " + script.string() + " " + (kRoot / "one" / "fields.vti").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
