#include "attenuate/condition_masks.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

#include "attenuate/schedule.hpp"

namespace efference::attenuate {
namespace {

constexpr int kChunk = 256;  // samples predicted at once

struct Counts {
  std::int64_t cells = 0, masked = 0, target = 0, both = 0, arm = 0, arm_masked = 0;
  double se = 0;
};

// One chunk's cells: P (k,32,32), Y (k,32,32), source (k,32,32) or null.
void count(const float* P, const float* Y, const std::uint8_t* source, std::int64_t cells,
           float threshold, Counts& c) {
  for (std::int64_t i = 0; i < cells; ++i) {
    const bool m = P[i] > threshold, t = Y[i] > threshold;
    const double d = static_cast<double>(P[i]) - static_cast<double>(Y[i]);
    c.se += d * d;
    c.masked += m, c.target += t, c.both += m && t;
    if (source && source[i] == 1) c.arm += 1, c.arm_masked += m;
  }
  c.cells += cells;
}

ConditionMask finish(const Counts& c) {
  ConditionMask m;
  const double n = static_cast<double>(c.cells);
  m.main_masked = static_cast<double>(c.masked) / n;
  m.val_main = c.se / n;
  const std::int64_t uni = c.masked + c.target - c.both;
  m.flow_iou = uni > 0 ? static_cast<double>(c.both) / static_cast<double>(uni) : 0.0;
  if (c.arm > 0)
    m.arm_iou =
        static_cast<double>(c.arm_masked) / static_cast<double>(c.masked + c.arm - c.arm_masked);
  return m;
}

}  // namespace

std::vector<std::optional<ConditionMask>> condition_masks(nn::Model& model,
                                                          const train::SampleSet& test,
                                                          const std::vector<Condition>& conditions,
                                                          float threshold,
                                                          std::span<const double> positions) {
  // The distinct predictions: every attenuated condition but the soft ones (MIW's).
  std::vector<std::size_t> predicted;
  std::vector<bool> wanted(conditions.size(), false);
  for (std::size_t c = 0; c < conditions.size(); ++c)
    if (conditions[c].attenuated && !conditions[c].soft()) {
      predicted.push_back(c);
      wanted[c] = true;
    }
  std::vector<Counts> counts(predicted.size());
  std::vector<std::vector<float>> pred(conditions.size());
  std::vector<float*> outs(conditions.size(), nullptr);
  std::vector<std::int64_t> samples;
  ConditionPredictor predictor(conditions, positions, threshold);
  train::BatchBuffer buf(kChunk);
  for (std::int64_t first = 0; first < test.count; first += kChunk) {
    const int k = static_cast<int>(std::min<std::int64_t>(kChunk, test.count - first));
    const nn::Batch batch = buf.range(test, first, k);
    const std::int64_t cells = static_cast<std::int64_t>(k) * train::kPixels;
    samples.resize(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) samples[static_cast<std::size_t>(j)] = first + j;
    for (std::size_t c : predicted) {
      pred[c].resize(static_cast<std::size_t>(cells));
      outs[c] = pred[c].data();
    }
    predictor.predict(model, batch, samples, wanted, outs);
    for (std::size_t i = 0; i < predicted.size(); ++i)
      count(pred[predicted[i]].data(), batch.flow, batch.source, cells, threshold, counts[i]);
  }
  std::vector<std::optional<ConditionMask>> out(conditions.size());
  std::optional<ConditionMask> miw;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    out[predicted[i]] = finish(counts[i]);
    if (conditions[predicted[i]].learned()) miw = out[predicted[i]];
  }
  for (std::size_t c = 0; c < conditions.size(); ++c)
    if (conditions[c].soft()) {
      if (!miw) {
        Condition learned;
        learned.name = "MIW";
        miw = condition_masks(model, test, {learned}, threshold)[0];
      }
      out[c] = miw;
    }
  return out;
}

void append_mask_rows(const ConditionMask& m, const metrics::MetricRow& key,
                      std::vector<metrics::MetricRow>& rows) {
  const auto add = [&](const char* metric, double value) {
    metrics::MetricRow r = key;
    r.metric = metric;
    r.value = value;
    rows.push_back(std::move(r));
  };
  const auto& name = metrics::condition_mask_metrics();  // in this order
  add(name[0].c_str(), m.main_masked);
  add(name[1].c_str(), m.flow_iou);
  if (m.arm_iou) add(name[2].c_str(), *m.arm_iou);
  add(name[3].c_str(), m.val_main);
}

}  // namespace efference::attenuate
