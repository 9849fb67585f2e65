// The findings of analysis/paper.toml, one row per claim: an omnibus test, a pair (its text
// and table statements together), a validation-loss ordering; each with the paper's claim,
// ours and a verdict, and the ceiling test of the markers rows.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include "report/findings.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>

#include "report/ours.hpp"

namespace efference::report {
namespace {

std::string fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string sig_text(bool significant) { return significant ? "significant" : "not significant"; }

// What the markers rows of one experiment and phase detect, before the baseline is taken off:
// each condition's mean over runs and epochs, and each condition's mean mask share: its own
// main_masked rows, or for MIW the trainer's (condition "-") where a file has no others.
struct Level {
  using Sums = std::map<std::string, std::pair<double, int>>;  // condition -> sum, count
  Sums markers, masks;
  static double mean_of(const Sums& s, const std::string& c) {
    const auto it = s.find(c);
    return it == s.end() || it->second.second == 0 ? -1 : it->second.first / it->second.second;
  }
  double mean(const std::string& c) const { return mean_of(markers, c); }
  double mask_share(const std::string& c) const {
    const double own = mean_of(masks, c);
    if (own >= 0 || c != metrics::attenuated_conditions().front()) return own;
    return mean_of(masks, metrics::kNoCondition);
  }
};

using Levels = std::map<std::pair<std::string, int>, Level>;

Levels levels_of(const std::vector<MetricRow>& rows) {
  Levels out;
  for (const MetricRow& r : rows) {
    if (r.metric == "markers") {
      auto& s = out[{r.experiment, r.phase}].markers[r.condition];
      s.first += r.value;
      s.second += 1;
    } else if (r.metric == "main_masked") {
      auto& s = out[{r.experiment, r.phase}].masks[r.condition];
      s.first += r.value;
      s.second += 1;
    }
  }
  return out;
}

// Whether every one of `conds` sits at the ceiling: it detects within the margin of the
// background's count or its mask (where measured; for MIW at least the trainer's) covers at
// least the rule's share of the image. The note gives the numbers.
struct CeilingCheck {
  bool at = false;
  std::string why;
};

CeilingCheck ceiling_of(const Levels& levels, const PaperTest& t,
                        const std::vector<std::string>& conds, const CeilingRule& rule) {
  CeilingCheck c;
  const auto it = levels.find({t.experiment, t.phase});
  if (it == levels.end()) return c;
  const Level& l = it->second;
  std::string counts;
  for (const auto& k : conds) {
    const double m = l.mean(k);
    if (m < 0) return c;
    const bool by_count = rule.background - m <= rule.margin;
    const double share = l.mask_share(k);
    const bool by_mask = share >= 0 && share >= rule.mask_share;
    if (!by_count && !by_mask) return c;
    counts += (counts.empty() ? "" : ", ") + k + " " + fixed(m, 2) +
              (by_count ? "" : " (mask share " + fixed(share, 3) + ")");
  }
  c.at = true;
  c.why = counts + " against the background's " + fixed(rule.background, 0) + " (within " +
          fixed(rule.margin, 1) + ", or a mask share >= " + fixed(rule.mask_share, 1) + ")";
  return c;
}

std::string test_name(const PaperTest& t, bool phased) {
  if (t.what == "val_loss") return "val_loss, exps " + t.experiment;
  return "exp " + t.experiment + (phased ? " ph " + std::to_string(t.phase) : "") + " markers";
}

std::string paper_omnibus(const PaperTest& t, double alpha) {
  std::string s;
  if (t.F && t.df1 && t.df2) s = "F(" + t.df1->text + ", " + t.df2->text + ") = " + t.F->text;
  if (t.p) s += (s.empty() ? "p " : ", p ") + std::string(t.p->below ? "" : "= ") + t.p->text;
  const std::optional<bool> sig = test_significant(t, alpha);
  return s + (s.empty() ? "" : ": ") + (sig ? sig_text(*sig) : "no claim");
}

std::string ours_omnibus(const TestBlock& b, double alpha) {
  return "F(" + fixed(b.omnibus.df1, 0) + ", " + fixed(b.omnibus.df2, 3) +
         ") = " + fixed(b.omnibus.F, 3) + ", " + format_p(b.omnibus.p_value) + ": " +
         sig_text(b.omnibus.p_value < alpha);
}

// The verdict of a claim with a significance and, perhaps, a direction.
Verdict verdict_of(bool paper_sig, const std::string& paper_larger, const Ours& o) {
  if (!o.available) return Verdict::NoData;
  if (paper_sig != o.significant) return Verdict::DoesNotHold;
  if (paper_sig && !paper_larger.empty() && !o.larger.empty() && o.larger != paper_larger)
    return Verdict::Reversed;
  return Verdict::Holds;
}

// The statements on one pair of groups, in the numbers file's order.
struct PairClaim {
  std::string a, b;
  std::vector<const PaperPair*> statements;
};

std::vector<PairClaim> pair_claims(const PaperTest& t) {
  std::vector<PairClaim> out;
  for (const PaperPair& s : t.pairs) {
    PairClaim* c = nullptr;
    for (auto& x : out)
      if ((x.a == s.a && x.b == s.b) || (x.a == s.b && x.b == s.a)) c = &x;
    if (!c) c = &out.emplace_back(PairClaim{s.a, s.b, {}});
    c->statements.push_back(&s);
  }
  return out;
}

std::string statement_text(const PaperPair& s) {
  std::string v;
  if (s.p)
    v = s.p->below ? "p " + s.p->text : "p = " + s.p->text;
  else if (!s.mark.empty())
    v = s.mark;
  else
    v = *s.significant ? "significant" : "not significant";
  return v + " (" + s.where + ")";
}

const PaperGroup* paper_group(const PaperTest& t, const std::string& name) {
  for (const PaperGroup& g : t.groups)
    if (g.name == name) return &g;
  return nullptr;
}

class Builder {
 public:
  Builder(const PaperNumbers& paper, const Analysis& a, const std::vector<MetricRow>& rows,
          const CeilingRule& rule)
      : paper_(paper), a_(a), levels_(levels_of(rows)), rule_(rule) {}

  void add(const PaperTest& t) {
    const bool phased = phased_test(t);
    const TestBlock* b = find_block(a_, t);
    add_omnibus(t, b, phased);
    for (const PairClaim& c : pair_claims(t)) add_pair(t, c, b, phased);
  }

  std::vector<Finding> rows;

 private:
  bool phased_test(const PaperTest& t) const {
    for (const PaperTest& x : paper_.tests)
      if (x.what == t.what && x.experiment == t.experiment && x.phase > 0) return true;
    return false;
  }

  Finding& row(FindingKind kind, const PaperTest& t, bool phased, const std::string& item,
               const std::string& where) {
    Finding f;
    f.kind = kind;
    f.where = where;
    f.test = test_name(t, phased);
    f.item = item;
    f.direction = "-";
    rows.push_back(std::move(f));
    return rows.back();
  }

  void add_omnibus(const PaperTest& t, const TestBlock* b, bool phased) {
    const std::optional<bool> sig = test_significant(t, paper_.alpha);
    if (!sig) return;
    Finding& f = row(FindingKind::Omnibus, t, phased, "omnibus", t.where);
    f.paper = paper_omnibus(t, paper_.alpha);
    const Ours o = ours_test(b, paper_.alpha);
    f.ours = o.available ? ours_omnibus(*b, paper_.alpha) : "-";
    if (o.available) f.effect = b->omnibus.F;
    f.verdict = verdict_of(*sig, "", o);
    f.note = o.available ? "" : o.why;
    if (o.available && t.what == "markers") apply_ceiling(f, t, metrics::attenuated_conditions());
  }

  void apply_ceiling(Finding& f, const PaperTest& t, const std::vector<std::string>& conds) {
    const CeilingCheck c = ceiling_of(levels_, t, conds, rule_);
    if (!c.at) return;
    f.note = "ceiling: " + c.why + "; the test alone: " + to_string(f.verdict);
    f.verdict = Verdict::Ceiling;
  }

  // The paper's direction of a significant pair: stated, implied, or from its means.
  static std::pair<std::string, const char*> paper_direction(const PaperTest& t,
                                                             const PairClaim& c) {
    for (const PaperPair* s : c.statements)
      if (!s->larger.empty()) return {s->larger, kDirectionStated};
    for (const PaperPair* s : c.statements)
      if (!s->implied.empty()) return {s->implied, kDirectionImplied};
    const PaperGroup* ga = paper_group(t, c.a);
    const PaperGroup* gb = paper_group(t, c.b);
    if (ga && gb && ga->M && gb->M && ga->M->value != gb->M->value)
      return {ga->M->value > gb->M->value ? c.a : c.b, kDirectionMeans};
    return {"", kDirectionNone};
  }

  std::string paper_side(const PaperTest& t, const PairClaim& c, bool sig,
                         const std::string& larger) const {
    std::string s;
    for (const PaperPair* x : c.statements) s += (s.empty() ? "" : "; ") + statement_text(*x);
    s = sig_text(sig) + ": " + s;
    if (!larger.empty()) s += "; " + larger + " larger";
    for (const std::string& g : {c.a, c.b}) {
      const PaperGroup* pg = paper_group(t, g);
      if (pg && pg->M) s += "; " + g + " M = " + pg->M->text;
    }
    return s;
  }

  std::string ours_side(const PaperTest& t, const PairClaim& c, const TestBlock* b,
                        const Ours& o) const {
    std::string s = sig_text(o.significant);
    if (o.has_p) s += ": Holm p " + format_p(o.p).substr(2) + " (" + significance_mark(o.p) + ")";
    if (o.significant && !o.larger.empty()) s += "; " + o.larger + " larger";
    const bool markers = t.what == "markers";
    for (const std::string& g : {c.a, c.b})
      if (const GroupStats* gs = find_group(b, g))
        s += "; " + g + " M = " + (markers ? fixed(gs->mean, 3) : format_e(gs->mean));
    return s;
  }

  static std::string format_e(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }

  void add_pair(const PaperTest& t, const PairClaim& c, const TestBlock* b, bool phased) {
    const double alpha = paper_.alpha;
    const bool markers = t.what == "markers";
    std::string where;
    for (const PaperPair* s : c.statements)
      if (where.find(s->where) == std::string::npos)
        where += (where.empty() ? "" : "; ") + s->where;
    const std::string item = markers ? c.a + " vs " + c.b : c.a + " vs " + c.b + " (val_loss)";
    Finding& f =
        row(markers ? FindingKind::Pair : FindingKind::ValLossOrder, t, phased, item, where);
    const bool sig = pair_significant(*c.statements.front(), alpha);
    std::string disagree;
    for (const PaperPair* s : c.statements)
      if (pair_significant(*s, alpha) != sig)
        disagree = "the paper's statements disagree on its significance; the first is taken";
    // A direction is part of the claim only where the paper finds a difference.
    const auto [larger, source] =
        sig ? paper_direction(t, c) : std::pair<std::string, const char*>{"", "-"};
    f.direction = source;
    f.paper = paper_side(t, c, sig, larger);
    const Ours o = ours_pair(b, c.a, c.b, alpha);
    f.ours = o.available ? ours_side(t, c, b, o) : "-";
    const GroupStats* ga = o.available ? find_group(b, c.a) : nullptr;
    const GroupStats* gb = o.available ? find_group(b, c.b) : nullptr;
    if (ga && gb) f.effect = ga->mean - gb->mean;
    f.verdict = verdict_of(sig, larger, o);
    f.note = o.has_p ? "" : o.why;  // absent, or no post-hoc comparisons (and why)
    const std::string& miw = metrics::attenuated_conditions().front();
    if (markers && sig && o.available && o.significant && larger.empty() && !o.larger.empty() &&
        o.larger != miw)
      f.note = "the paper gives no direction; ours has " + o.larger + " above " + miw;
    if (!disagree.empty()) f.note += (f.note.empty() ? "" : "; ") + disagree;
    if (o.available && markers) apply_ceiling(f, t, {c.a, c.b});
  }

  const PaperNumbers& paper_;
  const Analysis& a_;
  Levels levels_;
  CeilingRule rule_;
};

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Holds:
      return "holds";
    case Verdict::Reversed:
      return "reversed";
    case Verdict::DoesNotHold:
      return "does not hold";
    case Verdict::Ceiling:
      return "ceiling";
    case Verdict::NoData:
      break;
  }
  return "no data";
}

const char* to_string(FindingKind k) {
  switch (k) {
    case FindingKind::Omnibus:
      return "omnibus";
    case FindingKind::Pair:
      return "MIW vs WS";
    case FindingKind::ValLossOrder:
      return "val_loss ordering";
    case FindingKind::Qualitative:
      break;
  }
  return "qualitative";
}

std::vector<Finding> paper_findings(const PaperNumbers& paper, const Analysis& ours,
                                    const std::vector<MetricRow>& rows, const CeilingRule& c) {
  Builder b(paper, ours, rows, c);
  for (const PaperTest& t : paper.tests) b.add(t);
  return std::move(b.rows);
}

Findings findings(const PaperNumbers& paper, const Analysis& ours,
                  const std::vector<MetricRow>& rows, const std::vector<std::string>& inputs,
                  const std::vector<FrameSeries>& frames) {
  Findings f;
  f.paper_name = std::filesystem::path(paper.source).filename().string();
  f.paper_hash = paper.hash;
  f.inputs = inputs;
  f.options = ours.options;
  f.alpha = paper.alpha;
  f.rows = paper_findings(paper, ours, rows, f.ceiling);
  for (Finding& q : qualitative_findings(rows, frames, paper.alpha)) f.rows.push_back(std::move(q));
  return f;
}

Tally tally(const Findings& f) {
  Tally t;
  for (const Finding& r : f.rows) {
    ++t.total;
    ++t.by_verdict[static_cast<int>(r.verdict)];
    ++t.by_kind[static_cast<int>(r.kind)][static_cast<int>(r.verdict)];
  }
  return t;
}

std::string tally_line(const Tally& t) {
  std::string s = std::to_string(t.total) + " findings:";
  for (std::size_t v = 0; v < std::size(kVerdicts); ++v)
    s += (v ? ", " : " ") + std::to_string(t.by_verdict[v]) + " " + to_string(kVerdicts[v]);
  return s;
}

}  // namespace efference::report
