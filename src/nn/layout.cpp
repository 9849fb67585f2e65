// The flat parameter buffer: tensor names and offsets in the order Keras builds the layers.
#include <string>

#include "nn/passes.hpp"

namespace efference::nn {

ParamLayout::ParamLayout(AuxDecoder aux) {
  auto add = [&](const std::string& name, std::size_t n) {
    tensors.push_back({name, total, n});
    total += n;
    return tensors.back().offset;
  };
  auto conv = [&](const std::string& name, int cin, int cout) {
    Conv c;
    c.cin = cin;
    c.cout = cout;
    c.w = add(name + ".kernel", static_cast<std::size_t>(cout) * cin * 9);
    c.b = add(name + ".bias", cout);
    return c;
  };
  auto dense = [&](const std::string& name, int in, int out) {
    Dense d;
    d.in = in;
    d.out = out;
    d.w = add(name + ".kernel", static_cast<std::size_t>(in) * out);
    d.b = add(name + ".bias", out);
    return d;
  };
  for (int i = 0; i < kVisualConvs; ++i)
    vconv[i] =
        conv("visual.conv" + std::to_string(i + 1), kVisualChannels[i], kVisualChannels[i + 1]);
  vfc = dense("visual.dense", kVisualFlat, kFeature);
  const char* branch[2] = {"proprio", "motor"};
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < kVectorLayers; ++i)
      vec[b][i] = dense(std::string(branch[b]) + ".dense" + std::to_string(i + 1), kVectorWidths[i],
                        kVectorWidths[i + 1]);
  g1 = dense("gate.dense16", kFused, kGateHidden);
  g2 = dense("gate.dense3", kGateHidden, kModalities);
  const char* name[kDecoders] = {"decoder", "aux_visual.decoder", "aux_proprio.decoder",
                                 "aux_motor.decoder"};
  const int own = aux == AuxDecoder::Separate ? kDecoders : 1;
  for (int k = 0; k < own; ++k) {
    dec[k].fc = dense(std::string(name[k]) + ".dense", kFeature, kDecoderHidden);
    dec[k].c1 = conv(std::string(name[k]) + ".conv1", 1, kDecoderChannels);
    dec[k].c2 = conv(std::string(name[k]) + ".conv2", kDecoderChannels, 1);
  }
  for (int k = own; k < kDecoders; ++k) dec[k] = dec[0];
}

}  // namespace efference::nn
