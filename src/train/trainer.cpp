#include "train/trainer.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace efference::train {

std::uint64_t layout_hash(const nn::Model& m) {
  std::string s;
  for (const auto& t : m.tensors())
    s += t.name + ":" + std::to_string(t.offset) + "+" + std::to_string(t.size) + ";";
  return fnv1a(s);
}

nn::Model model_from_checkpoint(const Checkpoint& c, const std::filesystem::path& path,
                                std::string* variant) {
  for (const char* v : nn::kVariants) {
    nn::Model m(nn::ModelOptions::variant(v), 1);
    if (layout_hash(m) != c.layout_hash || m.num_params() != c.params.size()) continue;
    std::copy(c.params.begin(), c.params.end(), m.params().begin());
    if (variant) *variant = v;
    return m;
  }
  throw InputError(path.string() + ": holds neither the paper's nor the as-coded model layout");
}

namespace {

class ModelAdapter final : public LoopModel {
 public:
  explicit ModelAdapter(nn::Model& m) : m_(m), layout_(train::layout_hash(m)) {}
  std::span<float> params() override { return m_.params(); }
  std::uint64_t layout_hash() const override { return layout_; }
  nn::LossTerms train_step(const nn::Batch& b, std::uint64_t seed,
                           std::span<float> grads) override {
    return m_.train_step(b, seed, grads);
  }
  nn::LossTerms evaluate(const nn::Batch& b, float mask_threshold) override {
    return m_.evaluate(b, mask_threshold);
  }

 private:
  nn::Model& m_;
  std::uint64_t layout_;
};

}  // namespace

EpochMetrics evaluate_epoch(nn::Model& model, const SampleSet& test, int batch,
                            float mask_threshold) {
  ModelAdapter adapter(model);
  // train_sum 0 over one sample: train_loss 0, which the caller replaces.
  return evaluate_test(test, adapter, batch, mask_threshold, 0, 1);
}

RunResult train_run(const RunSpec& spec, const TrainData& data,
                    const std::function<void(EpochEnd&)>& on_epoch, Progress* progress) {
  nn::Model model(spec.model, derive_seed(spec.seed, "init"));
  ModelAdapter adapter(model);
  std::function<void(LoopEpoch&)> hook;
  if (on_epoch)
    hook = [&](LoopEpoch& e) {
      const SampleSet& test = e.test == 0 ? data.test() : data.also_test(e.test - 1);
      EpochEnd end{e.phase, e.epoch, e.experiment, spec, model, test, e.metrics, e.rows};
      on_epoch(end);
    };
  RunResult r;
  r.loop = run_loop(spec, data.view(), adapter, hook, progress);
  const auto p = model.params();
  r.params.assign(p.begin(), p.end());
  return r;
}

}  // namespace efference::train
