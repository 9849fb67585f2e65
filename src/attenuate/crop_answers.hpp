#pragma once
// The board-crop answers of one measure, shared by its threads.
//
// An attenuated crop is its raw crop with the masked changed pixels replaced by the
// background's, so the raw crop's bytes and the mask's bits on its changed pixels fix the
// attenuated crop's bytes, and a crop's answer depends only on its bytes. Raw crops of equal
// bytes share a class (crop_classes): the arm holds still between its moves, so frames
// repeat, and a board's crop repeats even more often. A crop is therefore detected once per
// (board, raw class, mask bits), across every frame and condition of the measure.
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "attenuate/board_crops.hpp"
#include "attenuate/detection_images.hpp"

namespace efference::attenuate {

// Per (image, board) at index image * boards + board: the first image whose crop of that
// board has the same bytes.
std::vector<std::int64_t> crop_classes(const DetectionImages& images,
                                       std::span<const BoardCrop> boards);

class CropAnswers {
 public:
  explicit CropAnswers(std::size_t boards) : boards_(boards) {}

  // The answer recorded for the crop, if any.
  std::optional<bool> find(std::size_t board, std::int64_t raw_class,
                           const std::vector<std::uint64_t>& bits);
  // Records the answer. Returns whether it is new: two threads may detect the same crop at
  // once, and only the first to record it counts, so the count of new answers does not
  // depend on the thread count.
  bool add(std::size_t board, std::int64_t raw_class, const std::vector<std::uint64_t>& bits,
           bool found);

 private:
  struct Entry {
    std::int64_t raw_class;
    std::vector<std::uint64_t> bits;
    bool found;
  };
  struct Board {
    std::mutex lock;
    std::unordered_multimap<std::uint64_t, Entry> entries;  // by key_hash
  };
  static std::uint64_t key_hash(std::int64_t raw_class, const std::vector<std::uint64_t>& bits);
  const Entry* lookup(Board& b, std::uint64_t h, std::int64_t raw_class,
                      const std::vector<std::uint64_t>& bits) const;

  std::vector<Board> boards_;
};

}  // namespace efference::attenuate
