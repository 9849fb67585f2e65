#include "nn/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/huge_pages.hpp"
#include "core/rng.hpp"
#include "nn/passes.hpp"

namespace efference::nn {

ModelOptions ModelOptions::paper() {
  ModelOptions o;
  o.aux_decoder = AuxDecoder::Shared;
  o.regulariser = Regulariser::Paper;
  o.aux_weight_gradient = true;
  o.custom_fusion_pass = false;
  return o;
}

ModelOptions ModelOptions::as_coded() {
  ModelOptions o;
  o.aux_decoder = AuxDecoder::Separate;
  o.regulariser = Regulariser::AsCoded;
  o.aux_weight_gradient = false;
  o.custom_fusion_pass = true;
  return o;
}

ModelOptions ModelOptions::variant(const std::string& name) {
  if (name == kVariants[0]) return paper();
  if (name == kVariants[1]) return as_coded();
  throw InputError("variant '" + name + "': expected paper or as-coded");
}

struct Model::Impl {
  ModelOptions opts;
  ParamLayout layout;
  HugeVector<float> params;
  Passes<float> passes;
  Impl(const ModelOptions& o)
      : opts(o), layout(o.aux_decoder), params(layout.total, 0.0f), passes(o, layout) {}
};

namespace {
BatchT<float> to_batch(const Batch& b) {
  return {b.size, b.image, b.joints, b.commands, b.flow, b.source};
}
}  // namespace

Model::Model(const ModelOptions& opts, std::uint64_t init_seed)
    : impl_(std::make_unique<Impl>(opts)) {
  // Glorot-uniform kernels (Keras: fan_in = k*k*cin, fan_out = k*k*cout), zero biases.
  const ParamLayout& L = impl_->layout;
  auto init = [&](std::size_t off, double fan_in, double fan_out, std::uint64_t index,
                  double gain = 1.0) {
    Rng rng(init_seed, "nn.init", {index});
    const double lim = gain * std::sqrt(6.0 / (fan_in + fan_out));
    for (const auto& t : L.tensors)
      if (t.offset == off)
        for (std::size_t i = 0; i < t.size; ++i)
          impl_->params[off + i] = static_cast<float>(rng.uniform(-lim, lim));
  };
  std::uint64_t idx = 0;
  auto conv = [&](const ParamLayout::Conv& c, double gain = 1.0) {
    init(c.w, 9.0 * c.cin, 9.0 * c.cout, idx++, gain);
  };
  auto dense = [&](const ParamLayout::Dense& d) { init(d.w, d.in, d.out, idx++); };
  for (const auto& c : L.vconv) conv(c);
  dense(L.vfc);
  for (const auto& b : L.vec)
    for (const auto& d : b) dense(d);
  dense(L.g1);
  dense(L.g2);
  const int ndec = opts.aux_decoder == AuxDecoder::Separate ? 4 : 1;
  for (int k = 0; k < ndec; ++k) {
    dense(L.dec[k].fc);
    conv(L.dec[k].c1);
    conv(L.dec[k].c2, opts.output_init);
  }
}

Model::~Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;

const ModelOptions& Model::options() const { return impl_->opts; }
std::size_t Model::num_params() const { return impl_->layout.total; }
std::span<float> Model::params() { return impl_->params; }
std::span<const float> Model::params() const { return impl_->params; }
const std::vector<Model::Tensor>& Model::tensors() const { return impl_->layout.tensors; }

LossTerms Model::train_step(const Batch& batch, std::uint64_t dropout_seed,
                            std::span<float> grads) {
  return impl_->passes.train_step(impl_->params.data(), to_batch(batch), dropout_seed,
                                  grads.data());
}

LossTerms Model::evaluate(const Batch& batch, float mask_threshold) {
  return impl_->passes.evaluate(impl_->params.data(), to_batch(batch), mask_threshold);
}

void Model::predict(const Batch& batch, float* flow_out, float* miw_out,
                    const std::array<float, 3>* weights) {
  const Weighting w{weights};
  predict_each(batch, {&w, 1}, {&flow_out, 1}, miw_out);
}

void Model::predict_each(const Batch& batch, std::span<const Weighting> weights,
                         std::span<float* const> flow_out, float* miw_out) {
  if (weights.size() != flow_out.size())
    throw std::invalid_argument("Model::predict_each: " + std::to_string(weights.size()) +
                                " weightings but " + std::to_string(flow_out.size()) + " outputs");
  impl_->passes.predict(impl_->params.data(), to_batch(batch), weights, flow_out, miw_out);
}

double Model::train_flops_per_sample() const { return train_flops(impl_->opts); }
double Model::predict_flops_per_sample() const { return predict_flops(); }
std::size_t Model::workspace_bytes() const { return impl_->passes.workspace_bytes(); }

}  // namespace efference::nn
