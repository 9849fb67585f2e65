// FLOPs per sample, 2 x the multiply-accumulates bench/torch_peer.py counts (its
// flops_per_sample), so `bench train --peer` compares the same work.
#include "nn/passes.hpp"

namespace efference::nn {
namespace {

// One sample's forward MACs: all encoders (E), the gate (G), one decoder (D), and the layers
// whose input gradient is never needed (`first`: conv1 and the first vector denses).
struct Macs {
  double E, G, D, first;
};

Macs macs() {
  auto conv = [](double side, double ci, double co) { return side * side * co * ci * 9; };
  auto dense = [](double in, double out) { return in * out; };
  const double full = kImage, half = full / 2, quarter = full / 4;
  const int* c = kVisualChannels;
  const double visual = conv(full, c[0], c[1]) + conv(full, c[1], c[2]) + conv(half, c[2], c[3]) +
                        conv(half, c[3], c[4]) + conv(quarter, c[4], c[5]) +
                        dense(kVisualFlat, kFeature);
  double vector = 0;
  for (int i = 0; i < kVectorLayers; ++i) vector += dense(kVectorWidths[i], kVectorWidths[i + 1]);
  const double gate = dense(kFused, kGateHidden) + dense(kGateHidden, kModalities);
  const double decoder = dense(kFeature, kDecoderHidden) + conv(half, 1, kDecoderChannels) +
                         conv(full, kDecoderChannels, 1);
  const double first = conv(full, c[0], c[1]) + 2 * dense(kVectorWidths[0], kVectorWidths[1]);
  return {visual + 2 * vector, gate, decoder, first};
}

}  // namespace

double train_flops(const ModelOptions& o) {
  const Macs m = macs();
  if (!o.custom_fusion_pass) {
    const double fwd = m.E + m.G + 4 * m.D;
    return 2 * (3 * fwd - m.first);
  }
  const double fwd = 3 * m.E + 2 * m.G + 5 * m.D;
  double bwd = 2 * (3 * m.E + m.G + 5 * m.D) - 3 * m.first;
  if (o.aux_weight_gradient) bwd += 2 * m.G;  // the dropout-off gate is differentiated too
  return 2 * (fwd + bwd);
}

double predict_flops() {
  const Macs m = macs();
  return 2 * (m.E + m.G + m.D);
}

}  // namespace efference::nn
