// The CSV rules of spec/interchange.md ("CSV rules"), one test per rule, on format::CsvReader.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <overcast/format/csv.hpp>

namespace overcast::format {
namespace {

// Every record of `text` as (line, cells); the header is read first by `rule`.
struct Read {
  std::optional<CsvHeader> header;
  std::vector<CsvRecord> records;
};
Read read_all(std::string_view text, CsvHeaderRule rule) {
  CsvReader reader(text, "t.csv");
  auto h = reader.read_header(rule);
  EXPECT_TRUE(h.ok()) << h.error().message;
  Read out;
  if (h) out.header = *h;
  CsvRecord rec;
  while (reader.next(rec)) out.records.push_back(rec);
  return out;
}

std::vector<std::string> cells(const CsvRecord& r) { return {r.cells.begin(), r.cells.end()}; }

TEST(Csv, BlankAndCommentLinesAreSkippedButCounted) {
  const std::string text = "a,b\n\n   \t\n# comment, with a comma\n  # indented comment\n1,2\n\n3,4";
  const Read r = read_all(text, CsvHeaderRule::kRequired);
  ASSERT_TRUE(r.header);
  EXPECT_EQ(r.header->line, 1u);
  ASSERT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.records[0].line, 6u);
  EXPECT_EQ(r.records[1].line, 8u);  // no final line break
  EXPECT_EQ(cells(r.records[1]), (std::vector<std::string>{"3", "4"}));
}

TEST(Csv, CellsAreTrimmedAndCrlfIsOneLineBreak) {
  const Read r = read_all(" X , Sh0_R\t\r\n 1 ,\t2 \r\n,,\r\n", CsvHeaderRule::kRequired);
  ASSERT_TRUE(r.header);
  EXPECT_EQ(r.header->names, (std::vector<std::string>{"x", "sh0_r"}));  // lower-cased
  EXPECT_EQ(r.header->find("sh0_r"), std::optional<std::size_t>(1));
  EXPECT_FALSE(r.header->find("y"));
  ASSERT_EQ(r.records.size(), 2u);
  EXPECT_EQ(cells(r.records[0]), (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(cells(r.records[1]), (std::vector<std::string>{"", "", ""}));  // empty cells are kept
  EXPECT_EQ(r.records[0].text, " 1 ,\t2 ");
}

TEST(Csv, OptionalHeaderIsAFirstRecordWhoseFirstCellIsNotANumber) {
  const Read named = read_all("# points\npx, py\n1,2\n", CsvHeaderRule::kOptional);
  ASSERT_TRUE(named.header);
  EXPECT_EQ(named.header->line, 2u);
  EXPECT_EQ(named.records.size(), 1u);
  const Read bare = read_all("1,2\n3,4\n", CsvHeaderRule::kOptional);
  EXPECT_FALSE(bare.header);
  ASSERT_EQ(bare.records.size(), 2u);  // the first data record is not lost
  EXPECT_EQ(bare.records[0].line, 1u);
  EXPECT_FALSE(read_all("", CsvHeaderRule::kOptional).header);
}

TEST(Csv, RequiredHeaderRefusesAnEmptyFileAndDuplicateColumns) {
  CsvReader empty("# only a comment\n\n", "e.csv");
  auto h = empty.read_header(CsvHeaderRule::kRequired);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(h.error().message.rfind("e.csv: empty file", 0), 0u) << h.error().message;
  CsvReader dup("\nx,y,X\n", "d.csv");
  auto d = dup.read_header(CsvHeaderRule::kRequired);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "d.csv:2: the header names the column 'x' twice");
}

TEST(Csv, NumbersAreFiniteFromCharsDecimals) {
  EXPECT_EQ(parse_csv_number("1"), 1.0);
  EXPECT_EQ(parse_csv_number("-2.5e1"), -25.0);
  EXPECT_EQ(parse_csv_number("+0.5"), 0.5);
  EXPECT_EQ(parse_csv_number(".5"), 0.5);
  EXPECT_EQ(parse_csv_number("1e-400"), std::nullopt);  // outside the double range
  for (const char* bad : {"", "+", "+-1", "++1", "1.5x", "1,5", " 1", "0x10", "inf", "-inf", "nan", "NaN",
                          "infinity", "1e400", "one"}) {
    EXPECT_EQ(parse_csv_number(bad), std::nullopt) << bad;
  }
  EXPECT_EQ(parse_csv_float("3.4e38"), 3.4e38f);
  EXPECT_EQ(parse_csv_float("-1e39"), std::nullopt);  // finite as a double, not as a float
  EXPECT_EQ(parse_csv_float("1e-50"), 0.0f);          // tiny values round, they are not refused
}

TEST(Csv, FixedWidthRowsNameTheFileLineAndField) {
  CsvReader reader("x,y,z\n1,2,3\n\n1,2\n", "p.csv");
  ASSERT_TRUE(reader.read_header(CsvHeaderRule::kOptional).ok());
  CsvRecord rec;
  float v[3];
  ASSERT_TRUE(reader.next(rec));
  ASSERT_TRUE(csv_floats(reader, rec, v, "x,y,z").ok());
  EXPECT_EQ(v[2], 3.0f);
  ASSERT_TRUE(reader.next(rec));
  auto r = csv_floats(reader, rec, v, "x,y,z");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "p.csv:4: expected x,y,z (3 finite numbers), got '1,2'");
  EXPECT_FALSE(reader.next(rec));

  CsvReader far("0,1e39,0\n1,2,3,\n1,2,nan\n", "far.csv");
  ASSERT_TRUE(far.read_header(CsvHeaderRule::kOptional).ok());
  ASSERT_TRUE(far.next(rec));
  r = csv_floats(far, rec, v, "x,y,z");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "far.csv:1: y is out of range (beyond 3.4e38): '0,1e39,0'");
  ASSERT_TRUE(far.next(rec));
  EXPECT_FALSE(csv_floats(far, rec, v, "x,y,z").ok());  // a trailing comma is a fourth, empty cell
  ASSERT_TRUE(far.next(rec));
  EXPECT_FALSE(csv_floats(far, rec, v, "x,y,z").ok());
}

TEST(Csv, LongLinesAreShortenedInMessages) {
  const std::string line(200, '7');
  const std::string text = line + "\n";  // the reader keeps views into it
  CsvReader reader(text, "l.csv");
  ASSERT_TRUE(reader.read_header(CsvHeaderRule::kOptional).ok());
  CsvRecord rec;
  ASSERT_TRUE(reader.next(rec));
  float v[2];
  auto r = csv_floats(reader, rec, v, "a,b");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(std::string(80, '7') + "...'"), std::string::npos);
  EXPECT_EQ(r.error().message.find(std::string(81, '7')), std::string::npos);
}

}  // namespace
}  // namespace overcast::format
