#include "jobs/charts/chart_cd.h"

#include <gtest/gtest.h>

namespace sievebench::jobs {
namespace {

Benchmark three_models() {
  Benchmark b;
  b.score = "cross_seed";
  b.n_points = 12;
  b.n_blocks = 36;
  b.nemenyi_cd = 0.55;
  auto m = [](std::string name, double r, int g) {
    ModelBenchmark x;
    x.model = std::move(name);
    x.mean_rank = r;
    x.mean_rank_lo = r - 0.2;
    x.mean_rank_hi = r + 0.3;
    x.group = g;
    return x;
  };
  b.models = {m("weibull", 1.4, 0), m("two_stage", 1.7, 0), m("first_order", 2.9, 1)};
  b.groups = {{{"weibull", "two_stage"}, 0.31}, {{"first_order"}, fitting::kNaN}};
  return b;
}

std::size_t rows_with(const ChartTable& t, const std::string& col, const std::string& v) {
  std::size_t n = 0;
  for (const auto& r : t.rows) n += r[t.column(col)] == v;
  return n;
}

TEST(ChartCd, ModelsOnTheRankAxisGroupsJoinedCdDrawn) {
  const Chart c = cd_chart("demo", three_models());
  EXPECT_EQ(c.kind, "cd");
  EXPECT_EQ(c.stem, "cd_demo");
  EXPECT_EQ(rows_with(c.data, "series", "model"), 3u);
  EXPECT_EQ(rows_with(c.data, "series", "group"), 1u);  // only groups of >= 2 models get a bar
  EXPECT_EQ(rows_with(c.data, "series", "cd"), 1u);
  const auto& bar = c.data.rows[3];
  EXPECT_EQ(bar[c.data.column("x")], "1.4");
  EXPECT_EQ(bar[c.data.column("dx")], csv_number(1.7 - 1.4));
  EXPECT_EQ(bar[c.data.column("label")], "group 0, p = 0.31");
  EXPECT_EQ(c.data.rows[0][c.data.column("y")], "3");  // best model on the top row
  EXPECT_NE(c.plot.find("with xerrorbars"), std::string::npos);
  EXPECT_NE(c.plot.find("with vectors nohead"), std::string::npos);
  EXPECT_NE(c.plot.find("set xrange [0.5:3.5]"), std::string::npos);
}

TEST(ChartCd, SweepNameIsQuotedNotCode) {
  const Chart c = cd_chart("x\" ; system('rm -rf /') ; \"\nset", three_models());
  EXPECT_EQ(c.stem.find_first_of("\"'; /\n"), std::string::npos);
  // The title reaches the script only through gnuplot_string: the injected text occurs once, inside
  // the quoted literal, and no raw newline ends the literal early.
  const std::string q = gnuplot_string(c.title);
  const auto at = c.plot.find(q);
  ASSERT_NE(at, std::string::npos);
  // A single quote inside a single-quoted gnuplot string is written doubled: the name's text is
  // there once, escaped, and its raw form (which would close the literal) nowhere.
  const auto hit = c.plot.find("system(''rm");
  ASSERT_NE(hit, std::string::npos);
  EXPECT_GT(hit, at);
  EXPECT_LT(hit, at + q.size());
  EXPECT_EQ(c.plot.find("system(''rm", hit + 1), std::string::npos);
  EXPECT_EQ(c.plot.find("system('rm"), std::string::npos);
  EXPECT_EQ(q.find('\n'), std::string::npos);
  EXPECT_THROW(cd_chart("s", Benchmark{}), std::invalid_argument);
}

}  // namespace
}  // namespace sievebench::jobs
