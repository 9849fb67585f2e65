// The answers shared across a measure: raw crops of equal bytes share a class, and an answer
// is recorded once per (board, class, bits).
#include "attenuate/crop_answers.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace efference::attenuate {
namespace {

// Four 8x6 images; board 0 covers columns 0-3, board 1 columns 4-7.
DetectionImages four_images() {
  DetectionImages d;
  d.width = 8, d.height = 6, d.count = 4;
  d.frames.assign(static_cast<std::size_t>(d.count) * 8 * 6, 10);
  d.background.assign(8 * 6, 10);
  const auto set = [&](std::int64_t i, int x, int y, std::uint8_t v) {
    d.frames[static_cast<std::size_t>(i) * 48 + static_cast<std::size_t>(y * 8 + x)] = v;
  };
  set(1, 1, 2, 200);  // image 1 differs from image 0 in board 0 only
  set(2, 1, 2, 200);  // image 2 equals image 1
  set(3, 6, 5, 90);   // image 3: board 0 as image 0, board 1 its own
  return d;
}

TEST(CropClasses, EqualCropsShareTheirFirstImage) {
  const DetectionImages d = four_images();
  const std::vector<BoardCrop> boards = {{0, 0, 0, 4, 6}, {1, 4, 0, 4, 6}};
  const std::vector<std::int64_t> cls = crop_classes(d, boards);
  // Per image: board 0's class, board 1's class.
  const std::vector<std::int64_t> want = {0, 0, 1, 0, 1, 0, 0, 3};
  EXPECT_EQ(cls, want);
}

TEST(CropAnswers, OneAnswerPerBoardClassAndBits) {
  CropAnswers answers(2);
  const std::vector<std::uint64_t> a = {0b1011}, b = {0b0011}, longer = {0b1011, 0};
  EXPECT_FALSE(answers.find(0, 5, a).has_value());
  EXPECT_TRUE(answers.add(0, 5, a, true));
  EXPECT_FALSE(answers.add(0, 5, a, false));  // recorded already: the first answer stays
  EXPECT_EQ(answers.find(0, 5, a), std::optional<bool>(true));
  EXPECT_FALSE(answers.find(1, 5, a).has_value());       // another board
  EXPECT_FALSE(answers.find(0, 6, a).has_value());       // another class
  EXPECT_FALSE(answers.find(0, 5, b).has_value());       // other bits
  EXPECT_FALSE(answers.find(0, 5, longer).has_value());  // other pixels
  EXPECT_TRUE(answers.add(0, 5, b, false));
  EXPECT_EQ(answers.find(0, 5, b), std::optional<bool>(false));
}

// Threads recording the same answers at once: each is new exactly once.
TEST(CropAnswers, EachAnswerIsNewOnceAcrossThreads) {
  CropAnswers answers(1);
  std::vector<int> added(4, 0);
  std::vector<std::thread> threads;
  threads.reserve(4);
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::uint64_t k = 0; k < 500; ++k)
        added[static_cast<std::size_t>(t)] += answers.add(0, 1, {k}, k % 3 == 0);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(added[0] + added[1] + added[2] + added[3], 500);
  for (std::uint64_t k = 0; k < 500; ++k)
    EXPECT_EQ(answers.find(0, 1, {k}), std::optional<bool>(k % 3 == 0));
}

}  // namespace
}  // namespace efference::attenuate
