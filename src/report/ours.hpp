#pragma once
// What our analysis says about one of the paper's tests or pairs: the block analyse computed
// for it, its groups, and its significance and direction at the paper's alpha. The one
// lookup that the per-number table (compare) and the findings table share.
#include <string>

#include "report/paper_numbers.hpp"
#include "report/report.hpp"

namespace efference::report {

// The analyse block of the paper's test (the same what, experiment and, for markers, phase).
const TestBlock* find_block(const Analysis& a, const PaperTest& t);
const GroupStats* find_group(const TestBlock* b, const std::string& name);

// Absent (with why), or a significance, a direction and the numbers.
struct Ours {
  bool available = false;
  std::string why;  // when not available, or a remark
  bool significant = false;
  std::string larger;  // the group with the larger trimmed mean; empty if equal or unknown
  double p = 1;
  bool has_p = false;
};

Ours ours_test(const TestBlock* b, double alpha);
// A post-hoc pair (Holm-adjusted). After a non-significant omnibus test it is available and
// not significant without a p: as the paper does, no post-hoc comparisons then.
Ours ours_pair(const TestBlock* b, const std::string& x, const std::string& y, double alpha);

}  // namespace efference::report
