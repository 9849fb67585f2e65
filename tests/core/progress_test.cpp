// The progress line's pace and ETA: work found already done (a resumed run) is counted as
// done but not as this call's pace.
#include <gtest/gtest.h>

#include "core/progress.hpp"

namespace efference {
namespace {

TEST(Progress, PaceCountsOnlyTheWorkThisCallDid) {
  // 100 of 1000 units ran in 10 s after 500 were found done: 10 units/s, 400 left, 40 s.
  EXPECT_DOUBLE_EQ(progress_rate(600, 500, 10.0), 10.0);
  EXPECT_DOUBLE_EQ(progress_eta(600, 500, 1000, 10.0), 40.0);
  // Without the skip the same line would claim 60 units/s and 6.7 s.
  EXPECT_DOUBLE_EQ(progress_eta(600, 0, 1000, 10.0), 400.0 / 60.0);
}

TEST(Progress, NoPaceYetGivesNoEta) {
  EXPECT_DOUBLE_EQ(progress_eta(500, 500, 1000, 3.0), -1.0);  // only skipped work so far
  EXPECT_DOUBLE_EQ(progress_eta(0, 0, 1000, 0.0), -1.0);
  EXPECT_DOUBLE_EQ(progress_eta(1000, 0, 1000, 5.0), 0.0);  // all done
  EXPECT_EQ(format_duration(-1.0), "?");
}

}  // namespace
}  // namespace efference
