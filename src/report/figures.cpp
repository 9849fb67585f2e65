// The paper's per-epoch figures from the metrics rows: means over runs of each epoch, the
// phases of exps 4-5 one after another on the x axis (Figs. 3, 4, 7, 9).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "metrics/metrics.hpp"
#include "report/plot.hpp"
#include "report/report.hpp"

namespace efference::report {

namespace {

struct Curves {
  int epochs_per_phase = 0, phases = 0;
  // (metric, condition) -> (phase, epoch) -> values over runs
  std::map<std::pair<std::string, std::string>, std::map<std::pair<int, int>, std::vector<double>>>
      values;
};

Series mean_series(const Curves& c, const std::string& metric, const std::string& condition,
                   const std::string& label, int colour) {
  Series s{label, {}, {}, palette(colour)};
  auto it = c.values.find({metric, condition});
  if (it == c.values.end()) return s;
  for (const auto& [pe, v] : it->second) {
    double sum = 0;
    for (double x : v) sum += x;
    s.x.push_back(pe.first * c.epochs_per_phase + pe.second + 1);
    s.y.push_back(sum / static_cast<double>(v.size()));
  }
  return s;
}

}  // namespace

std::vector<std::filesystem::path> write_figures(const std::vector<MetricRow>& rows,
                                                 const std::filesystem::path& dir) {
  std::map<std::string, Curves, decltype(&metrics::experiment_less)> by_exp(
      &metrics::experiment_less);
  for (const MetricRow& r : rows) {
    Curves& c = by_exp[r.experiment];
    c.epochs_per_phase = std::max(c.epochs_per_phase, r.epoch + 1);
    c.phases = std::max(c.phases, r.phase + 1);
    c.values[{r.metric, r.condition}][{r.phase, r.epoch}].push_back(r.value);
  }
  const auto f = dir / "figures";
  std::error_code ec;
  std::filesystem::create_directories(f, ec);
  if (ec) throw IoError("cannot create " + f.string() + ": " + ec.message());
  std::vector<std::filesystem::path> written;
  const auto put = [&](const std::string& name, const PlotSpec& spec,
                       const std::vector<Series>& series) {
    bool any = false, finite = false;
    for (const Series& s : series) {
      any |= !s.x.empty();
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        finite |= std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
    }
    if (!any) return;
    if (!finite) {  // a figure that cannot be drawn is left out, not the whole analysis
      std::fprintf(stderr, "note: %s not drawn: no finite value to plot\n", name.c_str());
      return;
    }
    std::string png;
    try {
      png = line_plot_png(spec, series);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "note: %s not drawn: %s\n", name.c_str(), e.what());
      return;
    }
    write_file_atomic(f / name, png);
    written.push_back(f / name);
  };
  for (const auto& [e, c] : by_exp) {
    const std::string x = c.phases > 1 ? "epoch (phases one after another)" : "epoch";
    put("loss_exp" + e + ".png",
        {"Exp. " + e + ": loss and validation loss, mean over runs", x, "loss"},
        {mean_series(c, "train_loss", "-", "loss", 0),
         mean_series(c, "val_loss", "-", "val_loss", 1)});
    std::vector<Series> m;
    const auto& conds = metrics::condition_names();
    for (std::size_t k = 0; k < conds.size(); ++k)
      m.push_back(mean_series(c, "markers", conds[k], k == 0 ? "raw (baseline)" : conds[k],
                              static_cast<int>(k)));
    // The soft conditions only where a job had them, so other figures keep their bytes.
    for (const std::string& soft : metrics::soft_condition_names())
      if (c.values.count({"markers", soft}))
        m.push_back(mean_series(c, "markers", soft, soft, static_cast<int>(m.size())));
    // The schedules likewise, in name order.
    for (const auto& [key, v] : c.values)
      if (key.first == "markers" && metrics::parse_schedule_name(key.second))
        m.push_back(mean_series(c, "markers", key.second, key.second, static_cast<int>(m.size())));
    put("markers_exp" + e + ".png",
        {"Exp. " + e + ": markers detected per image, mean over runs", x, "markers"}, m);
    put("miw_exp" + e + ".png",
        {"Exp. " + e + ": learned integration weights (test-set mean), mean over runs", x, "w"},
        {mean_series(c, "miw_visual", "-", "visual", 0),
         mean_series(c, "miw_proprio", "-", "proprio", 1),
         mean_series(c, "miw_motor", "-", "motor", 2)});
    put("self_other_exp" + e + ".png",
        {"Exp. " + e + ": main output's squared error per pixel by what moved, mean over runs", x,
         "squared error"},
        {mean_series(c, "err_self", "-", "arm pixels (err_self)", 0),
         mean_series(c, "err_other", "-", "ball pixels (err_other)", 1)});
    put("active_exp" + e + ".png",
        {"Exp. " + e + ": share of test pixels the output predicts above zero", x, "main_active"},
        {mean_series(c, "main_active", "-", "mean over runs", 3)});
  }
  return written;
}

}  // namespace efference::report
