#include "attenuate/crop_answers.hpp"

#include <cstring>
#include <string_view>

namespace efference::attenuate {

namespace {

// Whether board b's crop is the same bytes in images i and j.
bool same_crop(const DetectionImages& images, const BoardCrop& b, std::int64_t i, std::int64_t j) {
  const int w = images.width;
  const std::uint8_t *p = images.frame(i), *q = images.frame(j);
  for (int y = b.y0; y < b.y0 + b.height; ++y)
    if (std::memcmp(p + y * w + b.x0, q + y * w + b.x0, static_cast<std::size_t>(b.width)) != 0)
      return false;
  return true;
}

std::uint64_t crop_hash(const DetectionImages& images, const BoardCrop& b, std::int64_t i) {
  const int w = images.width;
  const std::uint8_t* p = images.frame(i);
  std::uint64_t h = 0;
  for (int y = b.y0; y < b.y0 + b.height; ++y) {
    const std::string_view row(reinterpret_cast<const char*>(p + y * w + b.x0),
                               static_cast<std::size_t>(b.width));
    h = h * 0x100000001b3ULL ^ std::hash<std::string_view>{}(row);
  }
  return h;
}

}  // namespace

std::vector<std::int64_t> crop_classes(const DetectionImages& images,
                                       std::span<const BoardCrop> boards) {
  const std::int64_t n = images.count;
  const std::size_t nb = boards.size();
  std::vector<std::int64_t> cls(static_cast<std::size_t>(n) * nb);
  for (std::size_t b = 0; b < nb; ++b) {
    std::unordered_multimap<std::uint64_t, std::int64_t> first;  // hash -> a class's image
    for (std::int64_t i = 0; i < n; ++i) {
      const std::uint64_t h = crop_hash(images, boards[b], i);
      std::int64_t c = i;
      const auto [lo, hi] = first.equal_range(h);
      for (auto it = lo; it != hi; ++it)
        if (same_crop(images, boards[b], it->second, i)) {
          c = it->second;
          break;
        }
      if (c == i) first.emplace(h, i);
      cls[static_cast<std::size_t>(i) * nb + b] = c;
    }
  }
  return cls;
}

std::uint64_t CropAnswers::key_hash(std::int64_t raw_class,
                                    const std::vector<std::uint64_t>& bits) {
  const std::string_view words(reinterpret_cast<const char*>(bits.data()),
                               bits.size() * sizeof(std::uint64_t));
  return std::hash<std::string_view>{}(words) ^
         static_cast<std::uint64_t>(raw_class) * 0x9e3779b97f4a7c15ULL;
}

const CropAnswers::Entry* CropAnswers::lookup(Board& b, std::uint64_t h, std::int64_t raw_class,
                                              const std::vector<std::uint64_t>& bits) const {
  const auto [lo, hi] = b.entries.equal_range(h);
  for (auto it = lo; it != hi; ++it)
    if (it->second.raw_class == raw_class && it->second.bits == bits) return &it->second;
  return nullptr;
}

std::optional<bool> CropAnswers::find(std::size_t board, std::int64_t raw_class,
                                      const std::vector<std::uint64_t>& bits) {
  Board& b = boards_[board];
  const std::uint64_t h = key_hash(raw_class, bits);
  const std::lock_guard<std::mutex> hold(b.lock);
  if (const Entry* e = lookup(b, h, raw_class, bits)) return e->found;
  return std::nullopt;
}

bool CropAnswers::add(std::size_t board, std::int64_t raw_class,
                      const std::vector<std::uint64_t>& bits, bool found) {
  Board& b = boards_[board];
  const std::uint64_t h = key_hash(raw_class, bits);
  const std::lock_guard<std::mutex> hold(b.lock);
  if (lookup(b, h, raw_class, bits)) return false;
  b.entries.emplace(h, Entry{raw_class, bits, found});
  return true;
}

}  // namespace efference::attenuate
