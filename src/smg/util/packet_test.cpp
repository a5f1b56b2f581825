#include "smg/util/packet.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {
namespace {

struct Pair {  // 4 bytes of padding after a
  std::int32_t a = 0;
  double b = 0;
};
void pack(PacketWriter& out, const Pair& p) { out.put_fields(p.a, p.b); }
void unpack(PacketReader& in, Pair& p) { in.get_fields(p.a, p.b); }

struct Cell {  // no padding: packed as its bytes
  std::int32_t t = 0, level = 0;
};
static_assert(PackedAsBytes<Cell> && !PackedAsBytes<Pair> && PackedAsBytes<double> && !PackedAsBytes<std::string>);

// What is packed comes back in the same order with the same bits: NaN's payload, −0, the
// extremes, empty and non-empty strings, vectors and optionals, nested vectors.
TEST(Packet, EveryKindOfValueComesBackBitForBit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> numbers{-0.0, 5e-324, std::numeric_limits<double>::max(), nan, 1.0 / 3};
  const std::vector<std::vector<double>> nested{{}, {1, 2}, {3}};
  const std::vector<std::string> words{"", "NashConv", std::string("a\0b", 3)};
  PacketWriter out;
  out.put(std::int64_t{-7}), out.put(true), out.put(std::string("π ≈ 3.14")), out.put(numbers), out.put(nested);
  out.put(words), out.put(std::optional<double>{}), out.put(std::optional<double>{2.5});
  out.put(std::optional<std::string>{"x"}), out.put(Pair{3, -1.5}), out.put(std::vector<Pair>{{1, 2}, {3, 4}});

  PacketReader in(out.bytes());
  std::int64_t i = 0;
  bool flag = false;
  std::string text;
  std::vector<double> numbers_back;
  std::vector<std::vector<double>> nested_back;
  std::vector<std::string> words_back;
  std::optional<double> none = 1.0, some;
  std::optional<std::string> word;
  Pair pair;
  std::vector<Pair> pairs;
  in.get(i), in.get(flag), in.get(text), in.get(numbers_back), in.get(nested_back), in.get(words_back);
  in.get(none), in.get(some), in.get(word), in.get(pair), in.get(pairs);
  EXPECT_TRUE(in.done());
  EXPECT_EQ(i, -7);
  EXPECT_TRUE(flag);
  EXPECT_EQ(text, "π ≈ 3.14");
  ASSERT_EQ(numbers_back.size(), numbers.size());
  for (std::size_t k = 0; k < numbers.size(); ++k)
    EXPECT_EQ(std::memcmp(&numbers_back[k], &numbers[k], sizeof(double)), 0) << k;
  EXPECT_TRUE(std::signbit(numbers_back[0]));
  EXPECT_EQ(nested_back, nested);
  EXPECT_EQ(words_back, words);
  EXPECT_FALSE(none.has_value());
  EXPECT_EQ(some, 2.5);
  EXPECT_EQ(word, "x");
  EXPECT_EQ(pair.a, 3);
  EXPECT_EQ(pair.b, -1.5);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].a, 3);
  EXPECT_EQ(pairs[1].b, 4);
}

// The same value packs to the same bytes whatever its padding holds (a struct with padding is
// packed field by field), so a journal or a packet of equal results is the same file.
TEST(Packet, AStructWithPaddingPacksToTheSameBytesWhateverItsPaddingHolds) {
  alignas(Pair) unsigned char zeros[sizeof(Pair)], garbage[sizeof(Pair)];
  std::memset(zeros, 0, sizeof zeros);
  std::memset(garbage, 0xA5, sizeof garbage);
  Pair* clean = new (zeros) Pair;
  Pair* dirty = new (garbage) Pair;  // a's and b's initializers leave the padding's 0xA5
  clean->a = dirty->a = 7, clean->b = dirty->b = -2.5;
  PacketWriter one, other;
  one.put(*clean), one.put(std::vector<Pair>{*clean, *clean}), one.put(std::optional<Pair>{*clean});
  other.put(*dirty), other.put(std::vector<Pair>{*dirty, *dirty}), other.put(std::optional<Pair>{*dirty});
  EXPECT_EQ(one.bytes(), other.bytes());
  EXPECT_EQ(one.bytes().size(), sizeof(std::size_t) + 1 + 4 * (sizeof(std::int32_t) + sizeof(double)));

  PacketWriter cells;
  cells.put(std::vector<Cell>{{1, 2}, {3, 4}});
  PacketReader in(cells.bytes());
  std::vector<Cell> back;
  in.get(back);
  EXPECT_TRUE(in.done());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].t, 3);
  EXPECT_EQ(back[1].level, 4);
}

// A reader that asks for more than the packet holds, or for a length beyond it, fails loudly
// instead of reading past the end or allocating what the bytes claim.
TEST(Packet, ReadingPastTheEndOrAHugeLengthIsAnInternalError) {
  PacketWriter out;
  out.put(std::int32_t{1});
  PacketReader short_read(out.bytes());
  std::int64_t wide = 0;
  EXPECT_THROW(short_read.get(wide), InternalError);

  PacketWriter lying;
  lying.put(std::size_t{1} << 60);  // a vector's length with no elements behind it
  PacketReader in(lying.bytes());
  std::vector<double> v;
  EXPECT_THROW(in.get(v), InternalError);
  PacketReader again(lying.bytes());
  std::string s;
  EXPECT_THROW(again.get(s), InternalError);
}

// In a group of one the exchange hands back this process's packet, whatever its length
// (not a multiple of a double's 8 bytes included).
TEST(Packet, ExchangeInAGroupOfOneReturnsThePacket) {
  for (std::size_t length : {0u, 1u, 7u, 8u, 9u, 1000u}) {
    std::vector<std::byte> mine(length);
    for (std::size_t k = 0; k < length; ++k) mine[k] = static_cast<std::byte>(k * 37 + 11);
    const std::vector<std::vector<std::byte>> all = exchange_packets(processes(), mine);
    ASSERT_EQ(all.size(), 1u);
    EXPECT_EQ(all[0], mine) << length;
  }
}

/// Process `rank` of `size` whose other processes give the packets `theirs` (this process's
/// entry is ignored): each all_gather fills the others' parts as MPI would, the lengths on
/// the first call and the bytes on the second.
class PacketProcesses final : public ProcessGroup {
 public:
  PacketProcesses(int rank, std::vector<std::vector<std::byte>> theirs)
      : rank_(rank), theirs_(std::move(theirs)) {}
  int rank() const override { return rank_; }
  int size() const override { return static_cast<int>(theirs_.size()); }
  void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                  std::span<double> all) const override {
    const bool lengths = calls_++ == 0;
    std::size_t at = 0;
    for (std::size_t r = 0; r < theirs_.size(); at += counts[r], ++r) {
      if (static_cast<int>(r) == rank_) {
        std::copy(mine.begin(), mine.end(), all.begin() + static_cast<std::ptrdiff_t>(at));
      } else if (lengths) {
        all[at] = static_cast<double>(theirs_[r].size());
      } else {
        std::fill_n(all.begin() + static_cast<std::ptrdiff_t>(at), counts[r], 0.0);
        if (!theirs_[r].empty()) std::memcpy(all.data() + at, theirs_[r].data(), theirs_[r].size());
      }
    }
  }
  [[noreturn]] void abort(int) const override { throw InternalError("abort"); }
  void sum(std::span<std::int64_t>) const override { throw InternalError("not used by exchange_packets"); }
  void max(std::span<std::int64_t>) const override { throw InternalError("not used by exchange_packets"); }
  void gather_to_root(std::span<const std::byte>, std::span<const std::size_t>, std::span<std::byte>) const override {
    throw InternalError("not used by exchange_packets");
  }

 private:
  int rank_;
  std::vector<std::vector<std::byte>> theirs_;
  mutable int calls_ = 0;
};

// With several processes every packet arrives whole and in rank order, an empty one too.
TEST(Packet, ExchangeGivesEveryProcessesPacketInRankOrder) {
  const auto bytes = [](std::size_t n, int seed) {
    std::vector<std::byte> b(n);
    for (std::size_t k = 0; k < n; ++k) b[k] = static_cast<std::byte>(k * 13 + static_cast<std::size_t>(seed));
    return b;
  };
  const std::vector<std::vector<std::byte>> packets{bytes(13, 1), {}, bytes(8, 2), bytes(3, 3)};
  for (int rank = 0; rank < 4; ++rank) {
    const PacketProcesses group(rank, packets);
    EXPECT_EQ(exchange_packets(group, packets[static_cast<std::size_t>(rank)]), packets) << rank;
  }
}

}  // namespace
}  // namespace smg
