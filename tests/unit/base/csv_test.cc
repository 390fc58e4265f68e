// CSV fields as RFC 4180 writes them.
#include "base/csv.h"

#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

TEST(Csv, PlainFieldsGoAsTheyAre) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("0.95"), "0.95");
  EXPECT_EQ(CsvField("0.95 [0.90; 1.00]"), "0.95 [0.90; 1.00]");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("semi;colon and 'single' quotes\t"), "semi;colon and 'single' quotes\t");
}

TEST(Csv, CommaQuoteCrAndLfAreQuoted) {
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("cr\r"), "\"cr\r\"");
  EXPECT_EQ(CsvField("crlf\r\n"), "\"crlf\r\n\"");
}

TEST(Csv, QuotesAreDoubled) {
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("\""), "\"\"\"\"");
  EXPECT_EQ(CsvField("\"\""), "\"\"\"\"\"\"");
}

}  // namespace
}  // namespace uavfarm::base
