#include "smg/util/large_buffer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

namespace smg {
namespace {

TEST(LargeBuffer, SmallAndHugePageSizedBuffersHoldWhatIsWritten) {
  for (const std::size_t size : {std::size_t{1}, std::size_t{1000}, std::size_t{3} << 20, (std::size_t{5} << 20) + 3}) {
    LargeBuffer<std::uint32_t> b(size);
    ASSERT_EQ(b.size(), size);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % 64, 0u);
    std::iota(b.begin(), b.end(), 7u);
    EXPECT_EQ(b[0], 7u);
    EXPECT_EQ(b[size - 1], static_cast<std::uint32_t>(size - 1 + 7));
    const LargeBuffer<std::uint32_t> copy = b;
    EXPECT_EQ(copy, b);
    LargeBuffer<std::uint32_t> moved = std::move(b);
    EXPECT_TRUE(b.empty());  // NOLINT(bugprone-use-after-move): a moved-from buffer is empty
    EXPECT_EQ(moved, copy);
    moved = LargeBuffer<std::uint32_t>(2);
    EXPECT_EQ(moved.size(), 2u);
  }
}

TEST(LargeBuffer, EmptyBufferHasNoStorage) {
  const LargeBuffer<double> b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.data(), nullptr);
  EXPECT_EQ(LargeBuffer<double>(0).data(), nullptr);
}

}  // namespace
}  // namespace smg
