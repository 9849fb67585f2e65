#pragma once
// The gradient of a training step from its shards: each shard wrote its own buffer (convs,
// biases) or left its dense kernels' gradients for later (DenseWgrad); the sum is in shard
// order, so every element's sum has a fixed order whatever the thread count.
#include <cstddef>
#include <utility>
#include <vector>

#include "nn/passes.hpp"
#include "nn/workspace.hpp"

namespace efference::nn {

template <class T>
class ShardSum {
 public:
  // shards: the non-empty shards in order, each the same sequence of layer calls.
  // grads (layout.total) = the sum over them of every tensor's gradient.
  void run(const ParamLayout& L, const std::vector<const ShardWork<T>*>& shards, T* grads);

 private:
  // One dense kernel: its calls' indices in every shard's list, and its shape.
  struct Kernel {
    std::size_t w = 0;
    int in = 0, out = 0;
    std::vector<int> calls;
  };
  void group(const std::vector<DenseWgrad<T>>& calls);
  // The work items and buffer ranges, rebuilt only when the kernels change.
  void plan(const ParamLayout& L);
  void sum_kernel_rows(const std::vector<const ShardWork<T>*>& shards, const Kernel& k, int i0,
                       int rows, T* grads) const;

  std::vector<Kernel> kernels_;
  std::vector<std::size_t> planned_;  // the kernels' offsets the items below are for
  std::vector<std::pair<std::size_t, std::size_t>> dense_items_;    // (kernel, first row i)
  std::vector<std::pair<std::size_t, std::size_t>> buffer_ranges_;  // [lo, hi) of the rest
};

extern template class ShardSum<float>;
extern template class ShardSum<double>;

}  // namespace efference::nn
