// Our side of a comparison with the paper, read from analyse's blocks.
#include "report/ours.hpp"

namespace efference::report {

const TestBlock* find_block(const Analysis& a, const PaperTest& t) {
  for (const TestBlock& b : t.what == "markers" ? a.markers : a.val_loss)
    if (b.experiment == t.experiment && (t.what != "markers" || b.phase == t.phase)) return &b;
  return nullptr;
}

const GroupStats* find_group(const TestBlock* b, const std::string& name) {
  if (!b) return nullptr;
  for (const GroupStats& g : b->groups)
    if (g.label == name) return &g;
  return nullptr;
}

Ours ours_test(const TestBlock* b, double alpha) {
  Ours o;
  if (!b) {
    o.why = "not in the reproduction";
  } else if (!b->tested) {
    o.why = "not tested: " + b->skipped;
  } else {
    o.available = true;
    o.has_p = true;
    o.p = b->omnibus.p_value;
    o.significant = o.p < alpha;
  }
  return o;
}

Ours ours_pair(const TestBlock* b, const std::string& x, const std::string& y, double alpha) {
  Ours o = ours_test(b, alpha);
  if (!o.available) return o;
  o.has_p = false;
  if (!o.significant) {
    o.why = "no post-hoc comparisons: our omnibus test is not significant";
    return o;
  }
  if (!b->posthoc_done) {
    o.available = false;
    o.why = "no post-hoc comparisons: " + b->posthoc_skipped;
    return o;
  }
  for (const stats::Comparison& c : b->posthoc.comparisons)
    if ((c.group1 == x && c.group2 == y) || (c.group1 == y && c.group2 == x)) {
      o.has_p = true;
      o.p = c.p_adjusted;
      o.significant = o.p < alpha;
      if (c.psihat != 0) o.larger = c.psihat > 0 ? c.group1 : c.group2;
      return o;
    }
  o.available = false;
  o.why = "no comparison of " + x + " and " + y + " in our analysis";
  return o;
}

}  // namespace efference::report
