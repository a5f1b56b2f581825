#include "smg/util/packet.hpp"

#include <cstring>

namespace smg {

std::vector<std::vector<std::byte>> exchange_packets(const ProcessGroup& group, std::span<const std::byte> mine) {
  const auto size = static_cast<std::size_t>(group.size()), rank = static_cast<std::size_t>(group.rank());
  // The lengths first (exact in a double below 2^53 bytes), one number per process.
  const std::vector<std::size_t> ones(size, 1);
  std::vector<double> lengths(size, 0.0);
  const double my_length = static_cast<double>(mine.size());
  group.all_gather(std::span<const double>(&my_length, 1), ones, lengths);
  // Then the bytes, each process's rounded up to whole doubles.
  std::vector<std::size_t> words(size);
  for (std::size_t r = 0; r < size; ++r)
    words[r] = (static_cast<std::size_t>(lengths[r]) + sizeof(double) - 1) / sizeof(double);
  std::vector<double> my_words(words[rank], 0.0);
  if (!mine.empty()) std::memcpy(my_words.data(), mine.data(), mine.size());
  std::size_t total = 0;
  for (std::size_t w : words) total += w;
  std::vector<double> all(total);
  group.all_gather(my_words, words, all);
  std::vector<std::vector<std::byte>> packets(size);
  for (std::size_t r = 0, at = 0; r < size; at += words[r], ++r) {
    packets[r].resize(static_cast<std::size_t>(lengths[r]));
    if (!packets[r].empty()) std::memcpy(packets[r].data(), all.data() + at, packets[r].size());
  }
  return packets;
}

}  // namespace smg
