#include "smg/util/sha256.hpp"

#include <openssl/evp.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg {

namespace {

std::string hex_digits(const unsigned char* digest, unsigned int length) {
  std::string hex;
  for (unsigned int k = 0; k < length; ++k) hex += fmt::format("{:02x}", digest[k]);
  return hex;
}

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  SMG_CHECK(EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) == 1, "{}",
            "OpenSSL's SHA-256 failed");
  return hex_digits(digest, length);
}

std::string file_sha256(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the file ({})", file.string(), std::strerror(errno)));
  // In chunks: a policy file may be larger than the memory it would take twice over.
  const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  SMG_CHECK(context && EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) == 1, "{}", "OpenSSL's SHA-256 failed");
  std::vector<char> chunk(std::size_t{1} << 16);
  while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0)
    SMG_CHECK(EVP_DigestUpdate(context.get(), chunk.data(), static_cast<std::size_t>(in.gcount())) == 1, "{}",
              "OpenSSL's SHA-256 failed");
  if (in.bad()) throw Error(fmt::format("{}: cannot read the file ({})", file.string(), std::strerror(errno)));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  SMG_CHECK(EVP_DigestFinal_ex(context.get(), digest, &length) == 1, "{}", "OpenSSL's SHA-256 failed");
  return hex_digits(digest, length);
}

}  // namespace smg
