// ShardSum against what it replaces: every shard adding its dense layers' rank-S updates to
// its own gradient buffer (dense_backward, first call assigning), then the buffers summed
// element by element in shard order. Bit for bit.
#include "nn/shard_sum.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "core/rng.hpp"
#include "nn/kernels.hpp"

namespace efference::nn {
namespace {

std::vector<float> uniform(std::size_t n, std::uint64_t seed) {
  Rng r(seed);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(r.uniform() * 2 - 1);
  return v;
}

void sums_like_shard_buffers(AuxDecoder aux, const std::vector<int>& sizes) {
  const ParamLayout L(aux);
  // A step's dense calls: each kernel once or more (the encoder passes), in a mixed order.
  std::vector<ParamLayout::Dense> calls = {L.dec[1].fc, L.dec[2].fc, L.dec[3].fc, L.dec[0].fc,
                                           L.g2,        L.g1,        L.vfc,       L.vec[0][3],
                                           L.vec[0][0], L.vec[1][2], L.vfc,       L.vec[0][3],
                                           L.vec[0][0], L.vec[1][2], L.g1};
  const int cap = 8;
  std::vector<std::unique_ptr<ShardWork<float>>> work;
  std::vector<std::vector<float>> data;  // X and dY of every call of every shard
  std::vector<float> want(L.total, 0.0f);
  std::uint64_t seed = 1;
  for (std::size_t sh = 0; sh < sizes.size(); ++sh) {
    const int S = sizes[sh];
    work.push_back(std::make_unique<ShardWork<float>>(cap, L.total, false));
    ShardWork<float>& w = *work.back();
    w.begin_gradient(L);
    // The buffer's other tensors (convs, biases) as a shard leaves them.
    const auto rest = uniform(L.total, ++seed);
    std::copy(rest.begin(), rest.end(), w.grad);
    std::vector<float> own(rest);  // this shard's buffer as dense_backward would leave it
    std::vector<bool> fresh(L.total, true);
    for (const ParamLayout::Dense& d : calls) {
      const int ldx = d.in + 3, lddy = d.out + 1;
      data.push_back(uniform(static_cast<std::size_t>(S) * ldx, ++seed));
      const float* X = data.back().data();
      data.push_back(uniform(static_cast<std::size_t>(S) * lddy, ++seed));
      const float* dY = data.back().data();
      w.defer_wgrad(d, X, ldx, dY, lddy, S);
      std::vector<float> db(d.out);
      dense_backward(X, ldx, dY, lddy, S, d.in, d.out, static_cast<const float*>(nullptr),
                     own.data() + d.w, db.data(), static_cast<float*>(nullptr), 0, false,
                     static_cast<bool>(fresh[d.w]));
      fresh[d.w] = false;
    }
    for (std::size_t i = 0; i < L.total; ++i) want[i] = sh == 0 ? own[i] : want[i] + own[i];
  }
  std::vector<const ShardWork<float>*> shards;
  for (const auto& w : work) shards.push_back(w.get());
  std::vector<float> got(L.total, -1.0f);
  ShardSum<float> sum;
  sum.run(L, shards, got.data());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < L.total; ++i)
    differ += std::memcmp(&got[i], &want[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0u);
  // A second step on the same sum gives the same bits (its scratch is reused).
  std::vector<float> again(L.total, -1.0f);
  sum.run(L, shards, again.data());
  EXPECT_EQ(std::memcmp(again.data(), got.data(), L.total * sizeof(float)), 0);
}

TEST(ShardSum, IsTheShardBuffersSummedInOrder) {
  sums_like_shard_buffers(AuxDecoder::Separate, {8, 8, 8, 8});
  sums_like_shard_buffers(AuxDecoder::Shared, {3, 2, 2, 2});
  sums_like_shard_buffers(AuxDecoder::Separate, {1});
}

}  // namespace
}  // namespace efference::nn
