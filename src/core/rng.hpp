#pragma once
// Randomness whose bytes do not depend on the standard library: std::*_distribution output
// is implementation-defined, so the transforms are written here.
#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

namespace efference {

// SplitMix64 finaliser: a bijective 64-bit mixer. U is std::uint64_t or a GCC vector of
// them, which mixes every lane alike (the dropout masks hash 8 elements at a time).
template <class U>
constexpr U mix64_lanes(U x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
constexpr std::uint64_t mix64(std::uint64_t x) { return mix64_lanes(x); }

// FNV-1a, for turning a purpose name into a stream key.
constexpr std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// fnv1a(s) as 16 hex digits: the configuration hashes of jobs and datasets.
std::string fnv1a_hex(std::string_view s);

// Independent streams derive from (seed, purpose, indices...) by hashing, so a stream never
// depends on how many numbers another stream drew or on the thread that draws it.
std::uint64_t derive_seed(std::uint64_t seed, std::string_view purpose,
                          std::initializer_list<std::uint64_t> indices = {});

// xoshiro256** with explicit, serialisable state (checkpoints store it).
class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;
  explicit Rng(std::uint64_t seed = 0);
  Rng(std::uint64_t seed, std::string_view purpose,
      std::initializer_list<std::uint64_t> indices = {});

  std::uint64_t next_u64();
  // [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Unbiased integer in [0, n) (Lemire's method with rejection).
  std::uint64_t below(std::uint64_t n);
  // Standard normal by Box-Muller, using libm's log/cos/sin (correctly rounded enough on
  // glibc to be identical across runs of the same binary).
  double normal();
  // Fisher-Yates with below(): deterministic permutation.
  template <class It>
  void shuffle(It first, It last) {
    auto n = static_cast<std::uint64_t>(last - first);
    for (std::uint64_t i = n; i > 1; --i) {
      std::uint64_t j = below(i);
      std::swap(first[i - 1], first[j]);
    }
  }

  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }

 private:
  State s_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace efference
