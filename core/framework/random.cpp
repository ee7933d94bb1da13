#include "core/framework/random.h"

namespace counterpoise {
namespace {

// FNV-1a: a stable hash of the stream name (std::hash may differ between library versions).
std::uint64_t HashName(const std::string& name) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// SplitMix64 finaliser, to decorrelate neighbouring seeds.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

std::mt19937_64 RandomStreams::Stream(const std::string& name) const {
  const std::uint64_t a = Mix(seed_ ^ Mix(HashName(name)));
  std::seed_seq seq{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(a >> 32),
                    static_cast<std::uint32_t>(seed_), static_cast<std::uint32_t>(seed_ >> 32)};
  return std::mt19937_64(seq);
}

}  // namespace counterpoise
