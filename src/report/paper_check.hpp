#pragma once
// The paper against itself: does each printed p follow from its printed F and df (allowing
// every number the rounding of its last digit), and do the text, the tables and the printed
// means agree on each comparison.
#include <string>
#include <vector>

#include "report/paper_numbers.hpp"

namespace efference::report {

// Whether the paper's statements agree: `consistent` false with the reason in `note`.
struct Check {
  bool checked = false;  // false: nothing to check the value against
  bool consistent = true;
  std::string note;
};

// The checks of one test, parallel to its fields.
struct TestCheck {
  bool recomputed = false;    // F, df1 and df2 are all printed
  double p_recomputed = 1;    // upper tail of F(df1, df2) at the printed values
  double p_lo = 0, p_hi = 1;  // its range over the rounding of F and df2
  Check p;                    // the printed p against p_lo..p_hi
  Check claim;                // the claimed significance against the recomputed p
  // Per pair statement: its p (printed, or the range a mark or claim implies) against the
  // other statements on the same two groups and the omnibus test; its `larger` against the
  // printed Ms and the other statements' `larger`.
  std::vector<Check> pairs;
};

TestCheck check_test(const PaperTest& t, double alpha);

}  // namespace efference::report
