#include "nn/shard_sum.hpp"

#include <algorithm>
#include <cassert>

#include "nn/simd.hpp"

namespace efference::nn {
namespace {

using simd::loadu;
using simd::storeu;
using simd::Vec;

constexpr std::size_t kBlock = 4096;  // elements of a buffer range per work item
constexpr int kRowBlock = 8;          // rows i of a dense kernel per work item

// Rows [i0, i0 + NB) and columns [o0, o0 + NV lanes) of the kernel whose calls are `calls`:
// per shard, sum_{calls in order} sum_{s in order} X[s][i] dY[s][o] from zero (what the
// shard's buffer held when each call added its rank-S update), then the shards in order.
template <class T, int NB, int NV>
void kernel_block(const std::vector<const ShardWork<T>*>& shards, const std::vector<int>& calls,
                  int i0, int o0, T* dK, int out) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  V total[NB][NV] = {};  // the first shard's part replaces it
  for (std::size_t sh = 0; sh < shards.size(); ++sh) {
    V part[NB][NV];
    for (int b = 0; b < NB; ++b)
      for (int v = 0; v < NV; ++v) part[b][v] = V{};
    for (int j : calls) {
      const DenseWgrad<T>& g = shards[sh]->wgrads[static_cast<std::size_t>(j)];
      for (int s = 0; s < g.S; ++s) {
        const T* dy = g.dY + static_cast<std::size_t>(s) * g.lddy + o0;
        const T* x = g.X + static_cast<std::size_t>(s) * g.ldx + i0;
        V d[NV];
        for (int v = 0; v < NV; ++v) {
          d[v] = loadu<V>(dy + v * VL);
#ifdef __AVX512F__
          // Kept in a register: GCC would otherwise load it again for every FMA (NB loads
          // instead of one), and the loop is bound by loads. (Without AVX-512, V is two
          // registers, which the constraint cannot name.)
          asm("" : "+v"(d[v]));
#endif
        }
        for (int b = 0; b < NB; ++b) {
          const T xb = x[b];
          for (int v = 0; v < NV; ++v) part[b][v] += xb * d[v];
        }
      }
    }
    for (int b = 0; b < NB; ++b)
      for (int v = 0; v < NV; ++v) total[b][v] = sh == 0 ? part[b][v] : total[b][v] + part[b][v];
  }
  for (int b = 0; b < NB; ++b)
    for (int v = 0; v < NV; ++v)
      storeu(dK + static_cast<std::size_t>(i0 + b) * out + o0 + v * VL, total[b][v]);
}

}  // namespace

template <class T>
void ShardSum<T>::group(const std::vector<DenseWgrad<T>>& calls) {
  std::size_t n = 0;
  for (std::size_t j = 0; j < calls.size(); ++j) {
    const DenseWgrad<T>& c = calls[j];
    std::size_t k = 0;
    while (k < n && kernels_[k].w != c.w) ++k;
    if (k == n) {
      if (n == kernels_.size()) kernels_.emplace_back();
      Kernel& fresh = kernels_[n++];
      fresh.w = c.w;
      fresh.in = c.in;
      fresh.out = c.out;
      fresh.calls.clear();  // keeps its capacity: a step allocates nothing
    }
    kernels_[k].calls.push_back(static_cast<int>(j));
  }
  kernels_.resize(n);
}

template <class T>
void ShardSum<T>::plan(const ParamLayout& L) {
  bool same = planned_.size() == kernels_.size();
  for (std::size_t k = 0; same && k < kernels_.size(); ++k) same = planned_[k] == kernels_[k].w;
  if (same) return;  // every step of a model makes the same calls
  planned_.clear();
  dense_items_.clear();
  for (std::size_t k = 0; k < kernels_.size(); ++k) {
    planned_.push_back(kernels_[k].w);
    for (int i0 = 0; i0 < kernels_[k].in; i0 += kRowBlock)
      dense_items_.emplace_back(k, static_cast<std::size_t>(i0));
  }
  // Every tensor that is not a deferred dense kernel comes from the shards' buffers.
  buffer_ranges_.clear();
  for (const Model::Tensor& t : L.tensors) {
    if (std::find(planned_.begin(), planned_.end(), t.offset) != planned_.end()) continue;
    for (std::size_t lo = t.offset; lo < t.offset + t.size; lo += kBlock)
      buffer_ranges_.emplace_back(lo, std::min(t.offset + t.size, lo + kBlock));
  }
}

template <class T>
void ShardSum<T>::run(const ParamLayout& L, const std::vector<const ShardWork<T>*>& shards,
                      T* grads) {
  assert(!shards.empty());
  group(shards.front()->wgrads);
  for ([[maybe_unused]] const ShardWork<T>* w : shards) {
    assert(w->wgrads.size() == shards.front()->wgrads.size());
  }
  plan(L);
  const auto nbuf = static_cast<std::ptrdiff_t>(buffer_ranges_.size());
  const auto ndense = static_cast<std::ptrdiff_t>(dense_items_.size());
#pragma omp parallel
  {
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t r = 0; r < nbuf; ++r) {
      const auto [lo, hi] = buffer_ranges_[static_cast<std::size_t>(r)];
      for (std::size_t i = lo; i < hi; ++i) {
        T acc = shards[0]->grad[i];
        for (std::size_t sh = 1; sh < shards.size(); ++sh) acc += shards[sh]->grad[i];
        grads[i] = acc;
      }
    }
#pragma omp for schedule(dynamic, 4)
    for (std::ptrdiff_t it = 0; it < ndense; ++it) {
      const auto [k, i0] = dense_items_[static_cast<std::size_t>(it)];
      sum_kernel_rows(shards, kernels_[k], static_cast<int>(i0),
                      std::min(kRowBlock, kernels_[k].in - static_cast<int>(i0)), grads);
    }
  }
}

template <class T>
void ShardSum<T>::sum_kernel_rows(const std::vector<const ShardWork<T>*>& shards, const Kernel& k,
                                  int i0, int rows, T* grads) const {
  constexpr int VL = Vec<T>::lanes;
  const int ov = k.out / VL * VL;
  T* dK = grads + k.w;
  int o0 = 0;
  for (; o0 + 2 * VL <= ov; o0 += 2 * VL)
    simd::with_count<kRowBlock>(rows, [&](auto r) {
      kernel_block<T, decltype(r)::value, 2>(shards, k.calls, i0, o0, dK, k.out);
    });
  for (; o0 < ov; o0 += VL)
    simd::with_count<kRowBlock>(rows, [&](auto r) {
      kernel_block<T, decltype(r)::value, 1>(shards, k.calls, i0, o0, dK, k.out);
    });
  // The columns left over (out = 3 of the gate), element by element in the same order.
  for (int i = i0; i < i0 + rows; ++i)
    for (int o = ov; o < k.out; ++o) {
      T total = 0;
      for (std::size_t sh = 0; sh < shards.size(); ++sh) {
        T part = 0;
        for (int j : k.calls) {
          const DenseWgrad<T>& g = shards[sh]->wgrads[static_cast<std::size_t>(j)];
          for (int s = 0; s < g.S; ++s)
            part += g.X[static_cast<std::size_t>(s) * g.ldx + i] *
                    g.dY[static_cast<std::size_t>(s) * g.lddy + o];
        }
        total = sh == 0 ? part : total + part;
      }
      dK[static_cast<std::size_t>(i) * k.out + o] = total;
    }
}

template class ShardSum<float>;
template class ShardSum<double>;

}  // namespace efference::nn
