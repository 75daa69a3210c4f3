// The points CSV reader (include/sphns/io/csv_points.hpp): accepted format, exact conversion
// and every error with its position.
#include "sphns/io/csv_points.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "sphns/core/error.hpp"

namespace {

using sphns::InvalidInput;
using sphns::parse_points_csv;
using sphns::points_csv_columns;

const std::string data_dir = SPHNS_CLI_TEST_DATA;

// Expects parse_points_csv<Dim, Real>(text, "in.csv") to throw InvalidInput whose message
// contains `expected`.
template <int Dim, class Real = double>
void expect_error(std::string_view text, std::string_view expected) {
  try {
    (void)parse_points_csv<Dim, Real>(text, "in.csv");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string_view(e.what()).find(expected), std::string_view::npos)
        << "message: " << e.what() << "\nexpected to contain: " << expected;
  }
}

TEST(CsvPoints, HeaderCommentsBlankLinesSpacesAndCrlf) {
  const std::string text =
      "# a comment\n"
      " x , y \n"
      "\n"
      "0, 0\n"
      "   # an indented comment\n"
      " \t \n"
      "1.5,\t-2\r\n"
      "+3 ,4e-1";  // no final line end
  const auto cloud = parse_points_csv<2, double>(text, "in.csv");
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.n_moving, 3u);
  EXPECT_EQ(cloud.coord[0][0], 0.0);
  EXPECT_EQ(cloud.coord[1][0], 0.0);
  EXPECT_EQ(cloud.coord[0][1], 1.5);
  EXPECT_EQ(cloud.coord[1][1], -2.0);
  EXPECT_EQ(cloud.coord[0][2], 3.0);
  EXPECT_EQ(cloud.coord[1][2], 0.4);
}

TEST(CsvPoints, ThreeColumnsWithoutHeader) {
  const auto cloud = parse_points_csv<3, float>("1,2,3\n-4,5.25,6e2\n", "in.csv");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.coord[0][1], -4.0f);
  EXPECT_EQ(cloud.coord[1][1], 5.25f);
  EXPECT_EQ(cloud.coord[2][1], 600.0f);
  EXPECT_EQ(cloud.coord[2][0], 3.0f);
}

TEST(CsvPoints, DecimalValuesRoundToTheWorkingPrecision) {
  const auto d = parse_points_csv<2, double>("0.1,0.7\n", "in.csv");
  const auto f = parse_points_csv<2, float>("0.1,0.7\n", "in.csv");
  EXPECT_EQ(d.coord[0][0], 0.1);
  EXPECT_EQ(d.coord[1][0], 0.7);
  EXPECT_EQ(f.coord[0][0], 0.1f);
  EXPECT_EQ(f.coord[1][0], 0.7f);
}

TEST(CsvPoints, FloatIsReadDirectlyWithoutDoubleRounding) {
  // Just above the midpoint 1 + 2^-24 of two floats: correct rounding gives 1 + 2^-23. Read via
  // double it would become the midpoint exactly, then round to even: 1.
  const auto f = parse_points_csv<2, float>("1.000000059604644775390626,0\n", "in.csv");
  EXPECT_EQ(f.coord[0][0], std::nextafter(1.0f, 2.0f));
}

TEST(CsvPoints, TinyValuesBecomeZeroOrSubnormal) {
  const auto f = parse_points_csv<2, float>("1e-50,-1e-50\n1e-40,0.00001e-50\n", "in.csv");
  EXPECT_EQ(f.coord[0][0], 0.0f);
  EXPECT_EQ(f.coord[1][0], 0.0f);
  EXPECT_TRUE(std::signbit(f.coord[1][0]));
  EXPECT_GT(f.coord[0][1], 0.0f);  // subnormal, representable
  EXPECT_LT(f.coord[0][1], std::numeric_limits<float>::min());
  EXPECT_EQ(f.coord[1][1], 0.0f);
  const auto d = parse_points_csv<2, double>("1e-400,1e-99999999999999999999\n", "in.csv");
  EXPECT_EQ(d.coord[0][0], 0.0);
  EXPECT_EQ(d.coord[1][0], 0.0);
}

TEST(CsvPoints, OverflowIsAnErrorNamingLineAndColumn) {
  expect_error<2, float>("0,0\n1,1e39\n", "in.csv:2: column 2: '1e39' overflows float");
  expect_error<2, float>("0,0\n100000e34,1\n", "in.csv:2: column 1: '100000e34' overflows float");
  expect_error<2, double>("0,0\n1,-1e400\n", "in.csv:2: column 2: '-1e400' overflows double");
  expect_error<2, double>("1e99999999999999999999,0\n", "in.csv:1: column 1:");
  // The same values are fine in double.
  const auto d = parse_points_csv<2, double>("1e39,100000e34\n", "in.csv");
  EXPECT_EQ(d.coord[0][0], 1e39);
  EXPECT_EQ(d.coord[1][0], 1e39);
}

TEST(CsvPoints, NonFiniteValuesAreErrors) {
  expect_error<2>("0,0\nnan,1\n", "in.csv:2: column 1: 'nan' is not a finite number");
  expect_error<2>("0,0\n1, inf\n", "in.csv:2: column 2: 'inf' is not a finite number");
  expect_error<3>("0,0,-infinity\n", "in.csv:1: column 3: '-infinity' is not a finite number");
  expect_error<2, float>("0,0\n-NaN,1\n", "in.csv:2: column 1: '-NaN' is not a finite number");
}

TEST(CsvPoints, NonNumericFieldsAreErrors) {
  expect_error<2>("0,0\n1,abc\n", "in.csv:2: column 2: 'abc' is not a number");
  expect_error<2>("0,0\n1.5x,0\n", "in.csv:2: column 1: '1.5x' is not a number");
  expect_error<2>("0,0\n1 2,0\n", "in.csv:2: column 1: '1 2' is not a number");
  expect_error<2>("0,0\n0x1p3,0\n", "in.csv:2: column 1: '0x1p3' is not a number");
  expect_error<2>("0,0\n1e,0\n", "in.csv:2: column 1: '1e' is not a number");
  expect_error<2>("0,0\n++1,0\n", "in.csv:2: column 1: '++1' is not a number");
  expect_error<2>("0,0\n+-1,0\n", "in.csv:2: column 1: '+-1' is not a number");
  expect_error<2>("0,0\n-,0\n", "in.csv:2: column 1: '-' is not a number");
  expect_error<2>("0,0\n0,.\n", "in.csv:2: column 2: '.' is not a number");
  expect_error<2>("0,0\n1,2\nx,y\n", "in.csv:3: column 1: 'x' is not a number");  // late header
  expect_error<2>("x,1\n", "in.csv:1: column 1: 'x' is not a number");            // half a header
  expect_error<2>("0,0\n\n , 1\n", "in.csv:3: column 1: empty field");
  expect_error<2>("0,0\n1,\n", "in.csv:2: column 2: empty field");
  // A long field is shown cut, not in full.
  expect_error<2>("0,0\n1," + std::string(200, 'z') + "\n",
                  "column 2: '" + std::string(40, 'z') + "...' is not a number");
}

TEST(CsvPoints, ColumnCountErrors) {
  expect_error<2>("0,0\n1,1\n\n# c\n2,2,2\n", "in.csv:5: 3 columns, expected 2 as on line 1");
  expect_error<3>("# c\nx,y,z\n1,1,1\n2,2\n", "in.csv:4: 2 columns, expected 3 as on line 2");
  expect_error<2>("x,y\n1,1,1\n", "in.csv:2: 3 columns, expected 2 as on line 1");
  expect_error<2>("\n0\n1\n", "in.csv:2: 1 column; a points file has 2 (x, y) or 3 (x, y, z)");
  expect_error<2>("0,0,0,0\n", "in.csv:1: 4 columns; a points file has 2");
  expect_error<2>("a,b,c,d\n", "in.csv:1: header has 4 columns");
  expect_error<3>("0,0\n1,1\n", "in.csv: has 2 columns (line 1) but 3D points were requested");
  expect_error<2>("x,y,z\n0,0,0\n", "in.csv: has 3 columns (line 1) but 2D points");
}

TEST(CsvPoints, NoPointsIsAnError) {
  expect_error<2>("", "in.csv: no points");
  expect_error<2>("# only\n\n  \n# comments\n", "in.csv: no points");
  expect_error<2>("# c\nx,y\n# no data\n", "in.csv: no points (only a header on line 2)");
}

TEST(CsvPoints, ColumnDetection) {
  EXPECT_EQ(points_csv_columns("0,0\n", "in.csv"), 2);
  EXPECT_EQ(points_csv_columns("# c\n\nx,y,z\n0,0,0\n", "in.csv"), 3);
  EXPECT_EQ(points_csv_columns("1,2,3", "in.csv"), 3);
  EXPECT_THROW((void)points_csv_columns("# nothing\n", "in.csv"), InvalidInput);
  EXPECT_THROW((void)points_csv_columns("1,2,3,4\n", "in.csv"), InvalidInput);
  EXPECT_THROW((void)points_csv_columns("1\n", "in.csv"), InvalidInput);
}

TEST(CsvPoints, ReadsAFile) {
  const std::string path = data_dir + "/small3d.csv";
  EXPECT_EQ(sphns::points_csv_file_columns(path), 3);
  const auto cloud = sphns::read_points_csv<3, double>(path);
  ASSERT_EQ(cloud.size(), 8u);
  EXPECT_EQ(cloud.n_moving, 8u);
  EXPECT_EQ(cloud.coord[0][6], 0.25);
  EXPECT_EQ(cloud.coord[1][6], -0.5);
  EXPECT_EQ(cloud.coord[2][6], 0.25);
  EXPECT_EQ(cloud.coord[0][5], -5.0);
  const auto with_header = sphns::read_points_csv<2, float>(data_dir + "/small2d.csv");
  ASSERT_EQ(with_header.size(), 9u);
  EXPECT_EQ(with_header.coord[0][7], 0.9375f);
  EXPECT_EQ(with_header.coord[1][8], 1.75f);
}

TEST(CsvPoints, FileErrorsNameTheFile) {
  try {
    (void)sphns::read_points_csv<2, double>(data_dir + "/bad_field.csv");
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("bad_field.csv:5: column 2: 'abc' is not a number"),
              std::string::npos)
        << e.what();
  }
  try {
    (void)sphns::read_text_file(data_dir + "/no_such_file.csv");
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file.csv': No such file or directory"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)sphns::read_text_file(data_dir), InvalidInput);  // a directory
  EXPECT_THROW((void)sphns::points_csv_file_columns(data_dir + "/empty.csv"), InvalidInput);
}

}  // namespace
