#pragma once
// SHA-256 digests (OpenSSL's libcrypto) that identify an input in a result's metadata: the
// scenario file, a policy file, a time series.

#include <filesystem>
#include <string>
#include <string_view>

namespace smg {

/// The SHA-256 of `bytes` as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// The SHA-256 of a file's contents. Throws smg::Error naming the file if it cannot be read.
std::string file_sha256(const std::filesystem::path& file);

}  // namespace smg
