#include "smg/util/sha256.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

// The FIPS 180-2 test vectors.
TEST(Sha256, MatchesTheStandardTestVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, OfAFileIsOfItsBytes) {
  testing::TempDir dir;
  testing::write_text(dir / "f", std::string("a\0b\n", 4));
  EXPECT_EQ(file_sha256(dir / "f"), sha256_hex(std::string("a\0b\n", 4)));
  EXPECT_THROW(file_sha256(dir / "missing"), Error);
  // Read in chunks of 64 KiB: a file of several, and of one more byte.
  std::string bytes;
  for (std::size_t k = 0; k < 3 * 65536 + 1; ++k) bytes += static_cast<char>((k * 7919) % 251);
  testing::write_text(dir / "g", bytes);
  EXPECT_EQ(file_sha256(dir / "g"), sha256_hex(bytes));
}

}  // namespace
}  // namespace smg
