// Round-trip CSV numbers (services/csv.hpp) and `srq srq-curve` printing them: a consumer that
// recomputes g(s) from the printed s gets the printed g exactly.
#include "srq/services/csv.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "srq/risk/srq.hpp"

namespace srq::services {
namespace {

TEST(Csv, NumbersReadBackExactly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 20000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = formatRoundTrip(x);
    EXPECT_EQ(std::stod(text), x) << text;
  }
  EXPECT_EQ(formatRoundTrip(0.1), "0.1");  // shortest, not 0.10000000000000001
  EXPECT_EQ(formatRoundTrip(12.5), "12.5");
  EXPECT_EQ(formatRoundTrip(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(formatRoundTrip(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Csv, LineJoinsCells) {
  EXPECT_EQ(csvLine({std::string_view("a"), 1.5, 7LL}), "a,1.5,7\n");
  EXPECT_EQ(csvLine({}), "\n");
}

TEST(SrqCurveCommand, PrintedColumnsAreConsistentToTheLastBit) {
  const std::string cmd =
      std::string(SRQ_BINARY) + " srq-curve --ss 3 --se 17.3 --vmax 12.5 --t-pred 3 --step 0.33";
  std::FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) {
    text += buf.data();
  }
  ASSERT_EQ(pclose(pipe), 0) << text;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "s,g,o");
  int rows = 0;
  double peak = 0.0;
  while (std::getline(in, line)) {
    const auto c1 = line.find(',');
    const auto c2 = line.find(',', c1 + 1);
    ASSERT_NE(c2, std::string::npos) << line;
    const double s = std::stod(line.substr(0, c1));
    const double g = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
    const double o = std::stod(line.substr(c2 + 1));
    EXPECT_EQ(g, risk::srqG(s, 3.0, 17.3, 12.5, 3.0)) << line;
    EXPECT_EQ(o, risk::srqO(s, 3.0, 17.3, 12.5, 3.0)) << line;
    peak = std::max(peak, g);
    ++rows;
  }
  // From s_s = 3 m to s_e + v_max T = 54.8 m in steps of 0.33 m: rows 0..156 (the last at
  // 54.48 m) plus the support's end.
  EXPECT_EQ(rows, 158);
  EXPECT_GT(peak, 0.0);
}

}  // namespace
}  // namespace srq::services
