#include "srq/services/progress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace srq::services {
namespace {

TEST(FormatDuration, MinutesSecondsAndHours) {
  EXPECT_EQ(formatDuration(0.0), "0:00");
  EXPECT_EQ(formatDuration(59.4), "0:59");
  EXPECT_EQ(formatDuration(61.0), "1:01");
  EXPECT_EQ(formatDuration(3600.0 + 62.0), "1:01:02");
  EXPECT_EQ(formatDuration(-1.0), "--:--");
  EXPECT_EQ(formatDuration(NAN), "--:--");
}

TEST(FormatProgressBar, FillRateAndRemainingTime) {
  // 4 of 10 done after 2 s: 2 fps, 6 left -> 3 s; 4/10 of 20 cells = 8 filled.
  EXPECT_EQ(formatProgressBar(4, 10, 2.0, 20),
            "[########------------]  4/10 frames  2.0 fps  ETA 0:03");
  EXPECT_EQ(formatProgressBar(0, 3, 0.0, 4), "[----] 0/3 frames  -- fps  ETA --:--");
  EXPECT_EQ(formatProgressBar(3, 3, 1.5, 4), "[####] 3/3 frames  2.0 fps  ETA 0:00");
}

TEST(Progress, PlainLinesWhenNotATerminal) {
  std::ostringstream out;
  Progress p(2, out, false);
  p.update(1, "frame 1/2");
  p.message("frame 2/2: error");
  p.update(2, "frame 2/2");
  p.finish();
  EXPECT_EQ(out.str(), "frame 1/2\nframe 2/2: error\nframe 2/2\n");
}

TEST(Progress, BarRedrawnInPlaceOnATerminal) {
  std::ostringstream out;
  Progress p(2, out, true);
  p.update(1, "ignored");
  p.message("warning");
  p.finish();
  const std::string s = out.str();
  EXPECT_EQ(s.find("ignored"), std::string::npos);
  EXPECT_NE(s.find("\r\033[Kwarning\n"), std::string::npos);
  EXPECT_NE(s.find("1/2 frames"), std::string::npos);
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(s.find('\n'), s.find("warning\n") + 7);  // only the message and finish break lines
}

}  // namespace
}  // namespace srq::services
