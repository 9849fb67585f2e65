// The paper against itself. Every statement about a p is turned into the range of p it
// allows (a printed p: its rounding; "< 0.0001": below it; a mark: its band; a claim: below
// or above alpha), and two statements on one thing disagree when their ranges do not meet.
#include "report/paper_check.hpp"

#include <algorithm>
#include <cstdio>

#include "stats/stats.hpp"

namespace efference::report {
namespace {

// [lo, hi], or [lo, hi) when hi_open.
struct Range {
  double lo = 0, hi = 1;
  bool hi_open = false;
};

bool meet(const Range& a, const Range& b) {
  const double lo = std::max(a.lo, b.lo);
  const double hi = std::min(a.hi, b.hi);
  const bool open = (a.hi == hi && a.hi_open) || (b.hi == hi && b.hi_open);
  return lo < hi || (lo == hi && !open);
}

Range range_of(const Printed& p) { return {p.lo(), p.hi(), p.below}; }

// The bands of significance_mark().
Range range_of_mark(const std::string& m) {
  if (m == "***") return {0, 0.001, true};
  if (m == "**") return {0.001, 0.01, true};
  if (m == "*") return {0.01, 0.05, true};
  return {0.05, 1, false};
}

Range range_of_claim(bool significant, double alpha) {
  return significant ? Range{0, alpha, true} : Range{alpha, 1, false};
}

Range range_of(const PaperPair& s, double alpha) {
  if (s.p) return range_of(*s.p);
  if (!s.mark.empty()) return range_of_mark(s.mark);
  return range_of_claim(s.significant.value_or(false), alpha);
}

std::string p3(double p) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", p);
  return b;
}

// How a statement reads in a note: "p = 0.14 (Sec. III-B ...)".
std::string statement(const PaperPair& s) {
  std::string what;
  if (s.p)
    what = s.p->below ? "p " + s.p->text : "p = " + s.p->text;
  else if (!s.mark.empty())
    what = "'" + s.mark + "'";
  else
    what = *s.significant ? "'significant'" : "'not significant'";
  return what + " (" + s.where + ")";
}

bool same_pair(const PaperPair& x, const PaperPair& y) {
  return (x.a == y.a && x.b == y.b) || (x.a == y.b && x.b == y.a);
}

const PaperGroup* group(const PaperTest& t, const std::string& name) {
  for (const auto& g : t.groups)
    if (g.name == name) return &g;
  return nullptr;
}

void disagree(Check& c, const std::string& why) {
  c.consistent = false;
  c.note += (c.note.empty() ? "" : "; ") + why;
}

Check check_pair(const PaperTest& t, std::size_t i, double alpha) {
  const PaperPair& s = t.pairs[i];
  const Range r = range_of(s, alpha);
  Check c;
  for (std::size_t j = 0; j < t.pairs.size(); ++j) {
    const PaperPair& o = t.pairs[j];
    if (j == i || !same_pair(s, o)) continue;
    c.checked = true;
    if (!meet(r, range_of(o, alpha))) disagree(c, "disagrees with " + statement(o));
    if (!s.larger.empty() && !o.larger.empty() && s.larger != o.larger)
      disagree(c, "says " + s.larger + " is larger, " + o.where + " says " + o.larger);
  }
  const std::optional<bool> omnibus = test_significant(t, alpha);
  if (omnibus && !*omnibus) {
    c.checked = true;
    // The paper runs post-hoc comparisons only after a significant omnibus test.
    if (!meet(r, range_of_claim(false, alpha)))
      disagree(c, "significant, although the omnibus test is reported as not significant");
  }
  const PaperGroup* big = s.larger.empty() ? nullptr : group(t, s.larger);
  const PaperGroup* small = s.larger.empty() ? nullptr : group(t, s.larger == s.a ? s.b : s.a);
  if (big && small && big->M && small->M) {
    c.checked = true;
    if (big->M->hi() < small->M->lo())
      disagree(c, "says " + big->name + " is larger, but its M = " + big->M->text + " < " +
                      small->name + "'s M = " + small->M->text);
  }
  return c;
}

}  // namespace

TestCheck check_test(const PaperTest& t, double alpha) {
  TestCheck k;
  if (t.F && t.df1 && t.df2) {
    k.recomputed = true;
    // df1 is a count of groups minus one, printed exactly; F and df2 are rounded.
    const double df1 = t.df1->value;
    k.p_recomputed = stats::f_upper_tail(t.F->value, df1, t.df2->value);
    k.p_lo = 1;
    k.p_hi = 0;
    for (double F : {t.F->lo(), t.F->hi()})
      for (double df2 : {t.df2->lo(), t.df2->hi()}) {
        const double p = stats::f_upper_tail(F, df1, std::max(df2, 1e-9));
        k.p_lo = std::min(k.p_lo, p);
        k.p_hi = std::max(k.p_hi, p);
      }
    const std::string recomputed =
        "recomputed p = " + p3(k.p_recomputed) +
        (p3(k.p_lo) == p3(k.p_hi) ? "" : " (" + p3(k.p_lo) + " to " + p3(k.p_hi) + ")");
    if (t.p) {
      k.p.checked = true;
      k.p.note = recomputed;
      if (!meet(range_of(*t.p), {k.p_lo, k.p_hi, false}))
        disagree(k.p, "the printed p does not follow from F(" + t.df1->text + ", " + t.df2->text +
                          ") = " + t.F->text);
    }
    if (t.significant) {
      k.claim.checked = true;
      k.claim.note = recomputed;
      if ((k.p_recomputed < alpha) != *t.significant)
        disagree(k.claim, std::string("the text calls it ") +
                              (*t.significant ? "significant" : "not significant"));
    }
  }
  for (std::size_t i = 0; i < t.pairs.size(); ++i) k.pairs.push_back(check_pair(t, i, alpha));
  return k;
}

}  // namespace efference::report
