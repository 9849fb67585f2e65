// The paper's qualitative claims as measured rows. Each quantity is computed per run (the
// mean over the epochs it covers), then its mean over runs is tested against zero: a paired
// t test when both sides come from the same models (the runs' training losses are
// identical, as in a job tested on several sets), else Welch's test over the two sets of
// runs. holds: the claimed sign, p < alpha; reversed: the opposite sign, p < alpha; does not
// hold: p >= alpha.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "report/findings.hpp"
#include "stats/stats.hpp"

namespace efference::report {
namespace {

// Exps. 4 and 5 train on DS1, DS3, DS1, DS1, DS3, DS3 in phases 0..5 (Table I).
const std::set<int> kDs3Phases = {1, 4, 5};
const std::set<int> kDs1Phases = {0, 2, 3};
const std::set<int> kAllPhases = {};  // empty: every phase

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%+.3g", v);
  return b;
}

// Per-epoch values by (experiment, metric, condition) -> (phase, run, epoch).
class Index {
 public:
  explicit Index(const std::vector<MetricRow>& rows) {
    for (const MetricRow& r : rows)
      v_[{r.experiment, r.metric, r.condition}][{r.phase, r.run, r.epoch}] = r.value;
  }

  // Per run: the mean over its epochs in `phases` (empty: all).
  std::map<int, double> per_run(const std::string& e, const std::string& metric,
                                const std::string& cond, const std::set<int>& phases) const {
    std::map<int, std::pair<double, int>> acc;
    const auto it = v_.find({e, metric, cond});
    if (it != v_.end())
      for (const auto& [key, value] : it->second)
        if (phases.empty() || phases.count(std::get<0>(key))) {
          auto& a = acc[std::get<1>(key)];
          a.first += value;
          a.second += 1;
        }
    std::map<int, double> out;
    for (const auto& [run, a] : acc) out[run] = a.first / a.second;
    return out;
  }

  // Whether two experiments' runs are the same models: identical training losses, every epoch.
  bool same_models(const std::string& a, const std::string& b) const {
    const auto x = v_.find({a, "train_loss", metrics::kNoCondition});
    const auto y = v_.find({b, "train_loss", metrics::kNoCondition});
    return x != v_.end() && y != v_.end() && x->second == y->second;
  }

 private:
  using Key = std::tuple<std::string, std::string, std::string>;
  std::map<Key, std::map<std::tuple<int, int, int>, double>> v_;
};

std::map<int, double> minus(const std::map<int, double>& a, const std::map<int, double>& b) {
  std::map<int, double> out;
  for (const auto& [run, v] : a)
    if (const auto it = b.find(run); it != b.end()) out[run] = v - it->second;
  return out;
}

struct Stat {
  int n = 0;
  double mean = 0, sd = 0;
};

Stat stat_of(const std::map<int, double>& x) {
  Stat s;
  s.n = static_cast<int>(x.size());
  for (const auto& [r, v] : x) s.mean += v / s.n;
  for (const auto& [r, v] : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(s.sd / (s.n - 1)) : 0;
  return s;
}

// One-sample t test of the mean against 0.
double one_sample_p(const Stat& s) {
  if (s.sd == 0) return s.mean == 0 ? 1.0 : 0.0;
  const double t = s.mean / (s.sd / std::sqrt(static_cast<double>(s.n)));
  return stats::f_upper_tail(t * t, 1, s.n - 1);
}

std::vector<double> values(const std::map<int, double>& x) {
  std::vector<double> v;
  v.reserve(x.size());
  for (const auto& [r, y] : x) v.push_back(y);
  return v;
}

// A claimed sign of an effect, the effect measured, and the verdict.
struct Measured {
  double value = 0;
  double p = 1;
  std::string text;  // ours
  std::string why;   // when there is no test
};

Verdict verdict_of(const Measured& m, int sign, double alpha) {
  if (!m.why.empty()) return Verdict::NoData;
  if (m.p >= alpha) return Verdict::DoesNotHold;
  return (m.value > 0) == (sign > 0) ? Verdict::Holds : Verdict::Reversed;
}

std::string runs_with_sign(const std::map<int, double>& d, int sign) {
  int k = 0;
  for (const auto& [r, v] : d) k += sign > 0 ? v > 0 : v < 0;
  return std::to_string(k) + " of " + std::to_string(d.size()) + " runs " +
         (sign > 0 ? "above" : "below") + " 0";
}

// The effect a - b, paired by run when `paired`, else between independent sets of runs.
Measured effect(const std::map<int, double>& a, const std::map<int, double>& b, bool paired,
                int sign) {
  Measured m;
  if (a.size() < 2 || b.size() < 2) {
    m.why = "fewer than 2 runs on a side";
    return m;
  }
  if (paired) {
    const std::map<int, double> d = minus(a, b);
    const Stat s = stat_of(d);
    if (s.n < 2) {
      m.why = "fewer than 2 runs in common";
      return m;
    }
    m.value = s.mean;
    m.p = one_sample_p(s);
    m.text = num(s.mean) + " (SD " + num(s.sd).substr(1) + " over " + std::to_string(s.n) +
             " runs of the same models; " + runs_with_sign(d, sign) + "; paired t test " +
             format_p(m.p) + ")";
    return m;
  }
  const Stat x = stat_of(a), y = stat_of(b);
  m.value = x.mean - y.mean;
  try {
    m.p = stats::yuen({"a", values(a)}, {"b", values(b)}, 0.0).p_value;
  } catch (const InputError&) {
    m.p = m.value == 0 ? 1.0 : 0.0;  // no variance on either side
  }
  m.text = num(m.value) + " (" + num(x.mean).substr(1) + " SD " + num(x.sd).substr(1) + " vs " +
           num(y.mean).substr(1) + " SD " + num(y.sd).substr(1) + ", " + std::to_string(x.n) +
           " and " + std::to_string(y.n) + " runs of models trained apart; Welch's test " +
           format_p(m.p) + ")";
  return m;
}

Finding claim_row(const std::string& test, const std::string& where, const std::string& item,
                  const std::string& paper, const Measured& m, int sign, double alpha) {
  Finding f;
  f.kind = FindingKind::Qualitative;
  f.test = test;
  f.where = where;
  f.item = item;
  f.paper = paper;
  f.direction = "-";
  f.ours = m.why.empty() ? m.text : "-";
  f.verdict = verdict_of(m, sign, alpha);
  f.note = m.why;
  return f;
}

const char* modality(const std::string& metric) {
  return metric == "miw_visual" ? "visual" : metric == "miw_proprio" ? "proprioceptive" : "motor";
}

void fig4(const Index& ix, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-A, 'From the trends depicted in Figure 4, ... the more the visual modality "
      "becomes noisy the more the model tends to rely ... on the motor modality'";
  for (const char* metric : {"miw_motor", "miw_proprio"})
    for (const char* e : {"2", "3"}) {
      const auto a = ix.per_run(e, metric, metrics::kNoCondition, kAllPhases);
      const auto b = ix.per_run("1", metric, metrics::kNoCondition, kAllPhases);
      const Measured m = effect(a, b, ix.same_models(e, "1"), +1);
      out.push_back(claim_row("Fig. 4", where,
                              std::string("MIW ") + modality(metric) + " weight, exp " + e +
                                  " (DS" + e + ") - exp 1 (DS1)",
                              std::string("higher on the noisier test set: > 0"), m, +1, alpha));
    }
}

void exps45(const Index& ix, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-B, 'When the visual modality becomes too noisy during training (DS3), as in "
      "phases 4 and 5, the model seems to rely more on the motor modality'";
  for (const char* e : {"4", "5"})
    for (const auto& [metric, sign] : {std::pair{"miw_visual", -1}, std::pair{"miw_motor", +1}}) {
      const auto a = ix.per_run(e, metric, metrics::kNoCondition, kDs3Phases);
      const auto b = ix.per_run(e, metric, metrics::kNoCondition, kDs1Phases);
      const Measured m = effect(a, b, true, sign);
      out.push_back(
          claim_row("Exps. 4/5", where,
                    std::string("exp ") + e + " MIW " + modality(metric) +
                        " weight, DS3 phases (1, 4, 5) - DS1 phases (0, 2, 3)",
                    sign < 0 ? "lower after DS3 phases: < 0" : "higher after DS3 phases: > 0", m,
                    sign, alpha));
    }
}

void fig7(const Index& ix, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-B, 'in exp. 4 the validation loss outstandingly outperforms the validation "
      "loss obtained in experiment 5' (Fig. 7)";
  const bool paired = ix.same_models("5", "4");
  for (int ph = 0; ph < 6; ++ph) {
    const auto a = ix.per_run("5", "val_loss", metrics::kNoCondition, {ph});
    const auto b = ix.per_run("4", "val_loss", metrics::kNoCondition, {ph});
    const Measured m = effect(a, b, paired, +1);
    out.push_back(claim_row("Fig. 7", where,
                            "val_loss exp 5 (DS3) - exp 4 (DS1), phase " + std::to_string(ph),
                            "exp 4 below exp 5 in every phase: > 0", m, +1, alpha));
  }
}

void fig8(const Index& ix, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-B, 'WS0 and WS1, tended to decrease their performance in phases 1, 4, and 5 "
      "... WS4 and WS5 ... tended to perform better in those phases' (Fig. 8)";
  const std::string miw = metrics::attenuated_conditions().front();
  for (const char* e : {"4", "5"})
    for (const auto& [set, sign] :
         {std::pair{"WS0", -1}, std::pair{"WS1", -1}, std::pair{"WS4", +1}, std::pair{"WS5", +1}}) {
      const std::string ws = set;
      auto gap = [&](const std::set<int>& phases) {
        return minus(ix.per_run(e, "markers", ws, phases), ix.per_run(e, "markers", miw, phases));
      };
      const Measured m = effect(gap(kDs3Phases), gap(kDs1Phases), true, sign);
      Finding f = claim_row(
          "Fig. 8", where,
          std::string("exp ") + e + " markers " + ws + " - MIW, DS3 phases - DS1 phases",
          sign < 0 ? "loses ground on MIW in DS3 phases: < 0" : "gains on MIW in DS3 phases: > 0",
          m, sign, alpha);
      const Stat mask = stat_of(ix.per_run(e, "main_masked", metrics::kNoCondition, kDs3Phases));
      if (mask.n > 0 && f.verdict != Verdict::NoData)
        f.note = "the model's mask share in the DS3 phases: " + num(mask.mean).substr(1);
      out.push_back(std::move(f));
    }
}

void exps67(const Index& ix, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-C, 'in exp. 7, ... the model tended to rely on proprioceptive and motor "
      "modalities to a greater extent'";
  const bool paired = ix.same_models("7", "6");
  for (const char* metric : {"miw_proprio", "miw_motor"}) {
    const auto a = ix.per_run("7", metric, metrics::kNoCondition, kAllPhases);
    const auto b = ix.per_run("6", metric, metrics::kNoCondition, kAllPhases);
    const Measured m = effect(a, b, paired, +1);
    out.push_back(claim_row("Exps. 6/7", where,
                            std::string("MIW ") + modality(metric) + " weight, exp 7 - exp 6",
                            "higher in exp 7: > 0", m, +1, alpha));
  }
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0;
}

void figs56(const std::vector<FrameSeries>& frames, double alpha, std::vector<Finding>& out) {
  const char* where =
      "Sec. III-A, 'as the robot arm incrementally occluded the objects ..., the proprioceptive "
      "and motor modalities weights were dynamically adjusted to be more influential' (Figs. 5, "
      "6)";
  const char* item = "per-frame correlation of the MIW visual weight with the arm's share";
  const char* paper = "the visual weight falls as the arm's share rises: r < 0";
  Measured m;
  std::map<int, double> r;
  std::string runs, sources;
  for (const FrameSeries& s : frames) {
    if (s.arm_share.size() < 3 || s.arm_share.size() != s.visual.size()) continue;
    const int k = static_cast<int>(r.size());
    r[k] = pearson(s.arm_share, s.visual);
    runs += (runs.empty() ? "" : ", ") + s.run + " r = " + num(r[k]) + " over " +
            std::to_string(s.arm_share.size()) + " frames";
    sources += (sources.empty() ? "" : ", ") + s.source;
  }
  if (r.empty()) {
    m.why = "needs per-frame weights: `efference sequence` (DIR/sequence/frames.csv)";
  } else if (r.size() == 1) {
    // One run: the correlation's own t test over its frames.
    const double n = static_cast<double>(frames.front().arm_share.size());
    const double rr = r.begin()->second;
    m.value = rr;
    m.p =
        std::abs(rr) >= 1 ? 0.0 : stats::f_upper_tail(rr * rr * (n - 2) / (1 - rr * rr), 1, n - 2);
    m.text = runs + " (test of r = 0 over the frames " + format_p(m.p) + ")";
  } else {
    const Stat s = stat_of(r);
    m.value = s.mean;
    m.p = one_sample_p(s);
    m.text = "mean r " + num(s.mean) + " (SD " + num(s.sd).substr(1) + "; " + runs +
             "; t test over runs " + format_p(m.p) + ")";
  }
  Finding f = claim_row("Figs. 5/6", where, item, paper, m, -1, alpha);
  if (!sources.empty()) f.note = "from " + sources;
  out.push_back(std::move(f));
}

}  // namespace

std::vector<Finding> qualitative_findings(const std::vector<MetricRow>& rows,
                                          const std::vector<FrameSeries>& frames, double alpha) {
  const Index ix(rows);
  std::vector<Finding> out;
  fig4(ix, alpha, out);
  exps45(ix, alpha, out);
  fig7(ix, alpha, out);
  fig8(ix, alpha, out);
  exps67(ix, alpha, out);
  figs56(frames, alpha, out);
  return out;
}

}  // namespace efference::report
