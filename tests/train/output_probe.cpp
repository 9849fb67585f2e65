// Not a test: a tool for the open learning problem (docs/model.md, "Learning on DS1").
// Trains one run on a dataset with the trainer's pieces and prints, at steps 0, 5, 10, 20,
// 50 and every EVERY steps, the main output's pre-activation on the test set (share of
// pixels above zero, mean, range, the last layer's bias) and the validation loss.
//   output_probe DATA.h5 EPOCHS [paper|as-coded] [SEED] [EVERY]
// The pre-activation is read by adding a large constant to the last bias, so the ReLU
// passes it unchanged, and subtracting it again.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "nn/model.hpp"
#include "train/adam.hpp"
#include "train/loader.hpp"
#include "train/samples.hpp"

using namespace efference;
using namespace efference::train;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: output_probe DATA.h5 EPOCHS [paper|as-coded] [SEED] [EVERY]\n");
    return 2;
  }
  const std::string ds = argv[1];
  const int epochs = std::atoi(argv[2]);
  const std::string variant = argc > 3 ? argv[3] : "paper";
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  const long every = argc > 5 ? std::atol(argv[5]) : 300;
  const TrainData data = TrainData::load({{ds}}, ds, Scaling::Limits);
  const SampleSet& tr = *data.view().phases[0];
  const SampleSet& te = data.test();
  const nn::ModelOptions opt =
      variant == "paper" ? nn::ModelOptions::paper() : nn::ModelOptions::as_coded();
  nn::Model m(opt, derive_seed(seed, "init"));
  // The main decoder's last bias: the only one-element tensor outside the aux heads.
  std::size_t bias = 0;
  for (const auto& t : m.tensors())
    if (t.size == 1 && t.name.find("aux") == std::string::npos) bias = t.offset;

  Adam adam(m.num_params(), AdamOptions{});
  std::vector<float> grads(m.num_params());
  BatchBuffer train_batch(32), eval_batch(256);
  std::vector<float> out(static_cast<std::size_t>(256) * kPixels);
  const auto probe = [&](long step, int epoch) {
    constexpr float kShift = 100.f;
    m.params()[bias] += kShift;
    double above = 0, sum = 0, lo = 1e9, hi = -1e9;
    for (std::int64_t f = 0; f < te.count; f += 256) {
      const int k = static_cast<int>(std::min<std::int64_t>(256, te.count - f));
      m.predict(eval_batch.range(te, f, k), out.data(), nullptr);
      for (int i = 0; i < k * kPixels; ++i) {
        const double a = out[static_cast<std::size_t>(i)] - kShift;
        above += a > 0;
        sum += a;
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
    }
    m.params()[bias] -= kShift;
    double main_se = 0, total = 0;
    for (std::int64_t f = 0; f < te.count; f += 256) {
      const int k = static_cast<int>(std::min<std::int64_t>(256, te.count - f));
      const nn::LossTerms l = m.evaluate(eval_batch.range(te, f, k), nn::kReferenceMaskThreshold);
      main_se += l.main_se;
      total += l.total;
    }
    const double n = static_cast<double>(te.count) * kPixels;
    std::printf(
        "epoch %d step %ld: pre-activation above 0 %.4f, mean %.3g, range [%.3g, %.3g], "
        "bias %.3g | val_main %.4g val_loss %.4g\n",
        epoch, step, above / n, sum / n, lo, hi, m.params()[bias], main_se / n, total / n);
    std::fflush(stdout);
  };
  long step = 0;
  probe(0, 0);
  for (int epoch = 0; epoch < epochs; ++epoch) {
    const auto perm = epoch_permutation(tr.count, seed, 0, epoch);
    for (std::size_t f = 0; f < perm.size(); f += 32) {
      const std::size_t k = std::min<std::size_t>(32, perm.size() - f);
      const nn::Batch b = train_batch.gather(tr, std::span<const std::int64_t>(perm.data() + f, k));
      m.train_step(b, derive_seed(seed, "dropout", {static_cast<std::uint64_t>(step)}), grads);
      adam.step(m.params(), grads);
      ++step;
      if (step == 5 || step == 10 || step == 20 || step == 50 || step % every == 0)
        probe(step, epoch);
    }
  }
  probe(step, epochs);
  return 0;
}
