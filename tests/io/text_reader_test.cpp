// read_text_columns: XYZ / PTS / CSV layouts and every malformed row.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "io/scan_reader.h"
#include "io_test_util.h"

namespace bodyskin::iotest {
namespace {

// Rows "x<sep>y<sep>z[<sep>i]" with %.17g coordinates and %.9g intensities.
std::string rows(const PointCloud& c, const std::string& sep, const std::string& eol = "\n") {
  std::string s;
  for (std::size_t i = 0; i < c.size(); ++i) {
    s += g17(c.positions[i].x()) + sep + g17(c.positions[i].y()) + sep + g17(c.positions[i].z());
    if (c.has_intensity()) s += sep + g9(c.intensity[i]);
    s += eol;
  }
  return s;
}

TEST(TextReader, WhitespaceXyzRoundTripsExactly) {
  TempDir tmp;
  const PointCloud want = random_cloud(1000, false);
  const std::string p = tmp.write("scan.xyz", rows(want, " "));
  auto r = read_text_columns(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
  EXPECT_FALSE(r->has_intensity());
}

TEST(TextReader, FourColumnsGiveIntensityWithTabsAndRuns) {
  TempDir tmp;
  const PointCloud want = random_cloud(300, true);
  const std::string p =
      tmp.write("scan.asc", "# exported by a scanner\n// second comment\n\n" + rows(want, " \t  "));
  auto r = read_text_columns(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(TextReader, LeadingPlusAndExponents) {
  TempDir tmp;
  const std::string p = tmp.write("plus.txt", "+1.5 -2 +3e2\n  4 +5.25e-1 6  \n");
  auto r = read_text_columns(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1.5, -2, 300));
  EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, 0.525, 6));
}

TEST(TextReader, CsvWithoutHeaderCrLfAndSpacesAroundFields) {
  TempDir tmp;
  const PointCloud want = random_cloud(200, true);
  const std::string p = tmp.write("scan.csv", rows(want, " , ", "\r\n"));
  auto r = read_text_columns(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(TextReader, CsvWithHeaderMapsColumnsByName) {
  TempDir tmp;
  const PointCloud want = random_cloud(100, true);
  std::string s = "\"Intensity\",red,Z,Y,X\n";
  for (std::size_t i = 0; i < want.size(); ++i) {
    s += g9(want.intensity[i]) + ",255," + g17(want.positions[i].z()) + "," +
         g17(want.positions[i].y()) + "," + g17(want.positions[i].x()) + "\n";
  }
  auto r = read_text_columns(tmp.write("hdr.csv", s));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(TextReader, WhitespaceHeaderAndEachIntensityAlias) {
  TempDir tmp;
  for (const char* alias : {"Intensity", "CONFIDENCE", "scalar_intensity", "quality"}) {
    SCOPED_TRACE(alias);
    const std::string p =
        tmp.write("hdr.txt", std::string("X Y Z ") + alias + "\n1 2 3 0.5\n4 5 6 0.25\n");
    auto r = read_text_columns(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->size(), 2u);
    ASSERT_TRUE(r->has_intensity());
    EXPECT_EQ(r->intensity[1], 0.25f);
    EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, 5, 6));
  }
}

TEST(TextReader, HeaderWithoutIntensityColumnMeansNoIntensity) {
  TempDir tmp;
  const std::string p = tmp.write("hdr.csv", "x,y,z,r,g,b\n1,2,3,10,20,30\n");
  auto r = read_text_columns(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->has_intensity());
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 3));
}

TEST(TextReader, PtsWithCountLineAndColours) {
  TempDir tmp;
  const PointCloud want = random_cloud(250, true);
  std::string s = "250\n";
  for (std::size_t i = 0; i < want.size(); ++i) {
    s += g17(want.positions[i].x()) + " " + g17(want.positions[i].y()) + " " +
         g17(want.positions[i].z()) + " " + g9(want.intensity[i]) + " 12 34 56\n";
    if (i == 100) s += "\n# a comment in the middle\n";
  }
  auto r = read_text_columns(tmp.write("scan.pts", s));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(TextReader, PtsWithSeveralBlocks) {
  TempDir tmp;
  auto r = read_text_columns(tmp.write("blocks.pts", "2\n1 2 3 0.5\n4 5 6 0.5\n1\n7 8 9 0.5\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ(r->positions[2], Eigen::Vector3d(7, 8, 9));
}

TEST(TextReader, LargeFileSpanningChunks) {
  TempDir tmp;
  const PointCloud want = random_cloud(60000, true, 3);  // ~4 MB of text
  auto r = read_text_columns(tmp.write("big.xyz", rows(want, " ")));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

TEST(TextReader, LastLineWithoutNewline) {
  TempDir tmp;
  auto r = read_text_columns(tmp.write("nonl.xyz", "1 2 3\n4 5 6"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->positions[1], Eigen::Vector3d(4, 5, 6));
}

TEST(TextReader, Utf8ByteOrderMarkIsIgnored) {
  TempDir tmp;
  auto r = read_text_columns(tmp.write("bom.csv", "\xEF\xBB\xBFX,Y,Z,Intensity\n1,2,3,0.5\n"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->positions[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(r->intensity[0], 0.5f);
  auto q = read_scan(tmp.write("bom2.xyz",
                               "\xEF\xBB\xBF"
                               "1 2 3\n"));
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_EQ(q->positions[0], Eigen::Vector3d(1, 2, 3));
}

// ---- errors ---------------------------------------------------------------

TEST(TextReaderErrors, PtsFewerPointsThanPromised) {
  TempDir tmp;
  const std::string p = tmp.write("few.pts", "10\n1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_TRUE(IsInputError(
      read_text_columns(p), p,
      {"line 4: ", "the count on line 1 promises 10 points but the file ends after 3"}));
}

TEST(TextReaderErrors, PtsMorePointsThanPromised) {
  TempDir tmp;
  const std::string p = tmp.write("more.pts", "2\n1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p,
                           {"line 4: ", "more points than the 2 promised by the count on line 1"}));
}

TEST(TextReaderErrors, MixedSeparatorsCommaThenBlanks) {
  TempDir tmp;
  const std::string p = tmp.write("mixed.csv", "1,2,3\n4,5,6\n7 8 9\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p,
                           {"line 3: ", "mixed separators: expected ','", "line 1"}));
  const std::string q = tmp.write("mixed2.csv", "1,2,3\n4,5 6\n");
  EXPECT_TRUE(IsInputError(read_text_columns(q), q, {"line 2: ", "mixed separators"}));
}

TEST(TextReaderErrors, MixedSeparatorsBlanksThenComma) {
  TempDir tmp;
  const std::string p = tmp.write("mixed.xyz", "# c\n1 2 3\n4 5 6\n7,8,9\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p,
                           {"line 4: ", "mixed separators: expected blanks", "line 2"}));
}

TEST(TextReaderErrors, ColumnCountChanges) {
  TempDir tmp;
  const std::string p = tmp.write("cols.xyz", "1 2 3 4\n5 6 7 8\n9 10 11\n");
  EXPECT_TRUE(
      IsInputError(read_text_columns(p), p, {"line 3: ", "3 columns, expected 4 as on line 1"}));
  const std::string q = tmp.write("cols.csv", "1,2,3\n5,6,7,8\n");
  EXPECT_TRUE(
      IsInputError(read_text_columns(q), q, {"line 2: ", "4 columns, expected 3 as on line 1"}));
}

TEST(TextReaderErrors, FewerThanThreeColumns) {
  TempDir tmp;
  const std::string p = tmp.write("two.xyz", "\n1 2\n3 4\n");
  EXPECT_TRUE(
      IsInputError(read_text_columns(p), p, {"line 2: ", "2 columns: a point needs at least 3"}));
}

TEST(TextReaderErrors, FieldNotANumber) {
  TempDir tmp;
  const std::string p = tmp.write("word.xyz", "1 2 3\n4 5 six\n");
  EXPECT_TRUE(
      IsInputError(read_text_columns(p), p, {"line 2: ", "column 3 (z)", "'six' is not a number"}));
  const std::string q = tmp.write("word.csv", "x,y,z,label\n1,2,3,4\n1,2,3,head\n");
  EXPECT_TRUE(IsInputError(read_text_columns(q), q,
                           {"line 3: ", "column 4 (label)", "'head' is not a number"}));
  const std::string e = tmp.write("empty_field.csv", "1,2,3\n1,,3\n");
  EXPECT_TRUE(IsInputError(read_text_columns(e), e, {"line 2: ", "column 2 (y) is empty"}));
  const std::string pm = tmp.write("plusminus.xyz", "1 +-2 3\n");
  EXPECT_TRUE(
      IsInputError(read_text_columns(pm), pm, {"line 1: ", "column 2", "'+-2' is not a number"}));
}

TEST(TextReaderErrors, OutOfRange) {
  TempDir tmp;
  const std::string p = tmp.write("range.xyz", "1 2 3e999\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p, {"line 1: ", "column 3", "is out of range"}));
}

TEST(TextReaderErrors, NonFiniteCoordinate) {
  TempDir tmp;
  for (const char* bad : {"nan", "inf", "-Infinity"}) {
    const std::string p = tmp.write("nan.xyz", std::string("1 2 3\n4 ") + bad + " 6\n");
    EXPECT_TRUE(
        IsInputError(read_text_columns(p), p, {"line 2: ", "point 1 has a non-finite coordinate"}));
  }
}

TEST(TextReaderErrors, HeaderWithoutZ) {
  TempDir tmp;
  const std::string p = tmp.write("noz.csv", "x,y,intensity\n1,2,3\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p, {"line 1: ", "names no 'z' column"}));
}

TEST(TextReaderErrors, HeaderColumnCountDiffersFromRows) {
  TempDir tmp;
  const std::string p = tmp.write("hdrcols.csv", "x,y,z,intensity\n1,2,3\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p,
                           {"line 2: ", "3 columns but the header on line 1 names 4"}));
}

TEST(TextReaderErrors, NoPoints) {
  TempDir tmp;
  const std::string p = tmp.write("comments.xyz", "# only\n// comments\n\n");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p, {"line 3: ", "no points"}));
  const std::string q = tmp.write("hdronly.csv", "x,y,z\n");
  EXPECT_TRUE(IsInputError(read_text_columns(q), q, {"line 1: ", "a header but no points"}));
}

TEST(TextReaderErrors, EmptyAndMissing) {
  TempDir tmp;
  const std::string p = tmp.write("empty.xyz", "");
  EXPECT_TRUE(IsInputError(read_text_columns(p), p, {"file is empty"}));
  const std::string q = tmp.path("missing.xyz");
  EXPECT_TRUE(IsInputError(read_text_columns(q), q, {"cannot open", "No such file"}));
}

TEST(TextReaderErrors, HugeCountLineDoesNotAllocate) {
  TempDir tmp;
  const std::string p = tmp.write("huge.pts", "100000000000000\n1 2 3\n");
  reset_max_allocation();
  auto r = read_text_columns(p);
  EXPECT_LT(max_allocation(), std::size_t{8} << 20);
  EXPECT_TRUE(IsInputError(
      r, p, {"line 2: ", "promises 100000000000000 points but the file ends after 1"}));
}

}  // namespace
}  // namespace bodyskin::iotest

namespace bodyskin::iotest {
namespace {

// Issue 11, 17: old Mac files end each line with a lone '\r'; they read as one point.
TEST(TextReader, CrOnlyLineEndsAreLineEnds) {
  TempDir tmp;
  const PointCloud want = random_cloud(500, true);
  auto r = read_text_columns(tmp.write("mac.xyz", rows(want, " ", "\r")));
  ASSERT_TRUE(r.ok()) << r.error().message;
  expect_same_cloud(r.value(), want);
}

// Lone '\r', "\r\n" and '\n' mixed, a "\r\n" split across the 1 MiB chunk boundary, and
// the line numbers of errors counted the same way.
TEST(TextReader, MixedLineEndsAcrossChunksAndTheirLineNumbers) {
  TempDir tmp;
  std::string text;
  int row = 0;
  while (text.size() < (std::size_t{3} << 20)) {
    static const char* kEnds[] = {"\r", "\r\n", "\n"};
    text += std::to_string(row) + " 1 2" + kEnds[row % 3];
    ++row;
  }
  auto r = read_text_columns(tmp.write("mixed.xyz", text));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), static_cast<std::size_t>(row));
  for (int i = 0; i < row; i += 997) EXPECT_EQ(r->positions[i].x(), i);
  auto bad = read_text_columns(tmp.write("bad.xyz", "1 2 3\r4 5 6\r\n7 x 9\r"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("line 3: column 2 (y): 'x' is not a number"),
            std::string::npos)
      << bad.error().message;
}

// Issue 11, 12: a FIFO without a writer hung open() for ever.
TEST(ScanReader, FifoIsRefusedWithoutBlocking) {
  TempDir tmp;
  const std::string p = tmp.path("pipe.xyz");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  auto r = read_scan(p);  // would block here before the fix
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ExitCode::kInput);
  EXPECT_NE(r.error().message.find("pipe.xyz: not a regular file (a FIFO)"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace bodyskin::iotest
