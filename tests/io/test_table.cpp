#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/table.hpp"
#include "temp_dir.hpp"

using ::testing::HasSubstr;

namespace dragdem::io {
namespace {

using iotest::slurp;
using iotest::spit;

class TableTest : public iotest::TempDirTest {};

const std::vector<std::vector<double>> kRows = {
    {0.0, 0.1, 1.0 / 3.0},
    {-2.5e300, 1e-300, 5e-324},
    {123456789.123456789, -0.0, std::nextafter(1.0, 2.0)},
    {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
     std::numeric_limits<double>::quiet_NaN()},
};

void write_rows(const std::filesystem::path& path, bool gzip) {
  TableWriter w(path, {"t", "drag", "lift"}, gzip);
  for (const auto& r : kRows) w.row(r);
  w.row({7.0, 8.0, 9.0});
  EXPECT_EQ(w.rows_written(), kRows.size() + 1);
  w.close();
}

void expect_rows(const Table& t) {
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t", "drag", "lift"}));
  ASSERT_EQ(t.rows(), kRows.size() + 1);
  for (std::size_t r = 0; r < kRows.size(); ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      const double want = kRows[r][c];
      const double got = t.data[c][r];
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got));
      } else {
        EXPECT_EQ(got, want) << "row " << r << " column " << c;
        EXPECT_EQ(std::signbit(got), std::signbit(want));
      }
    }
  EXPECT_EQ(t.column("lift").back(), 9.0);
}

TEST_F(TableTest, PlainRoundTripIsExact) {
  const auto path = dir / "series.csv";
  write_rows(path, false);
  const std::string text = slurp(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,drag,lift");
  EXPECT_THAT(text, HasSubstr("0,0.10000000000000001,0.33333333333333331\n"));
  expect_rows(read_table(path));
}

TEST_F(TableTest, GzipRoundTripIsExact) {
  const auto path = dir / "series.csv.gz";
  write_rows(path, true);
  const std::string raw = slurp(path);
  ASSERT_GE(raw.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(raw[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(raw[1]), 0x8b);
  expect_rows(read_table(path));
}

TEST_F(TableTest, ChosenPrecision) {
  const auto path = dir / "p.csv";
  {
    TableWriter w(path, {"a"}, false, 6);
    w.row({1.0 / 3.0});
    w.close();
  }
  EXPECT_EQ(slurp(path), "a\n0.333333\n");
  EXPECT_THROW(TableWriter(dir / "q.csv", {"a"}, false, 0), Error);
  EXPECT_THROW(TableWriter(dir / "q.csv", {"a"}, false, 18), Error);
}

TEST_F(TableTest, MissingColumnNamesColumnAndFile) {
  const auto path = dir / "series.csv";
  write_rows(path, false);
  const Table t = read_table(path);
  EXPECT_TRUE(t.has_column("drag"));
  EXPECT_FALSE(t.has_column("torque"));
  try {
    (void)t.column("torque");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("torque"));
    EXPECT_THAT(e.what(), HasSubstr("series.csv"));
  }
}

TEST_F(TableTest, WriterRejectsBadUse) {
  EXPECT_THROW(TableWriter(dir / "a.csv", {"x", "x"}, false), Error);
  EXPECT_THROW(TableWriter(dir / "a.csv", {"x,y"}, false), Error);
  EXPECT_THROW(TableWriter(dir / "a.csv", {}, false), Error);
  EXPECT_THROW(TableWriter(dir / "a.csv", {"x"}, true), Error);      // gzip, plain name
  EXPECT_THROW(TableWriter(dir / "a.csv.gz", {"x"}, false), Error);  // plain, .gz name
  TableWriter w(dir / "b.csv", {"x", "y"}, false);
  try {
    w.row({1.0});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.csv"));
    EXPECT_THAT(e.what(), HasSubstr("1 values"));
  }
  w.close();
  EXPECT_THROW(w.row({1.0, 2.0}), Error);
}

TEST_F(TableTest, FlushMakesRowsVisible) {
  const auto path = dir / "live.csv";
  TableWriter w(path, {"step", "e"}, false);
  w.row({1, 0.5});
  w.row({2, 0.25});
  EXPECT_EQ(read_table(path).rows(), 0u);  // the header is there at once, the rows buffered
  w.flush();
  const Table t = read_table(path);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.column("e")[1], 0.25);
  w.close();
}

TEST_F(TableTest, ReaderErrorsNameFileLineAndColumn) {
  spit(dir / "bad.csv", "a,b\n1,2\n3,oops\n");
  try {
    (void)read_table(dir / "bad.csv");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.csv:3"));
    EXPECT_THAT(e.what(), HasSubstr("'b'"));
    EXPECT_THAT(e.what(), HasSubstr("oops"));
  }
  spit(dir / "short.csv", "a,b\n1,2\n3");
  try {
    (void)read_table(dir / "short.csv");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("short.csv:3"));
    EXPECT_THAT(e.what(), HasSubstr("1 fields"));
  }
  spit(dir / "empty.csv", "");
  EXPECT_THROW((void)read_table(dir / "empty.csv"), Error);
  EXPECT_THROW((void)read_table(dir / "absent.csv"), Error);
}

TEST_F(TableTest, ReaderAcceptsCrlfSpacesAndBlankLines) {
  spit(dir / "win.csv", "a, b\r\n1, 2\r\n\r\n 3 ,4\r\n");
  const Table t = read_table(dir / "win.csv");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.column("a"), (std::vector<double>{1, 3}));
  EXPECT_EQ(t.column("b"), (std::vector<double>{2, 4}));
}

}  // namespace
}  // namespace dragdem::io
