#pragma once
// What one process of a run hands the others (docs/parallel.md): a result packed into bytes
// (PacketWriter), sent to every process of the group (exchange_packets) and unpacked in the
// same order (PacketReader). Numbers travel as their bytes, so every process reads back the
// bits that were packed. Numbers, aggregates of numbers, strings, vectors and optionals of
// them are packed by put/get; any other type (with strings, vectors or padding inside) is
// packed field by field by its owner's free functions pack(PacketWriter&, const X&) and
// unpack(PacketReader&, X&) (found by argument-dependent lookup, also for vectors of X). So a
// value packs to the same bytes every time: no padding byte is ever copied.

#include <cstddef>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

/// A type packed as its bytes: a number, an enum, or a struct without padding (whose bytes are
/// all its value's, so that the same value always packs to the same bytes). A struct with
/// padding is packed field by field (pack/unpack).
template <class T>
concept PackedAsBytes = std::is_trivially_copyable_v<T> &&
                        (std::is_arithmetic_v<T> || std::is_enum_v<T> || std::has_unique_object_representations_v<T>);

class PacketWriter {
 public:
  /// A number, an enum or a struct without padding as its bytes; any other type by its
  /// owner's pack(PacketWriter&, const T&).
  template <class T>
  void put(const T& value) {
    if constexpr (PackedAsBytes<T>)
      append(&value, sizeof(T));
    else
      pack(*this, value);
  }
  void put(const std::string& text) {
    put(text.size());
    append(text.data(), text.size());
  }
  template <class T>
  void put(const std::vector<T>& values) {
    put(values.size());
    if constexpr (PackedAsBytes<T>) {
      append(values.data(), values.size() * sizeof(T));
    } else {
      for (const T& v : values) put(v);
    }
  }
  template <class T>
  void put(const std::optional<T>& value) {
    put(value.has_value());
    if (value) put(*value);
  }
  /// Each field in turn: what a pack() of a struct with padding says.
  template <class... F>
  void put_fields(const F&... fields) {
    (put(fields), ...);
  }
  const std::vector<std::byte>& bytes() const { return bytes_; }

 private:
  void append(const void* data, std::size_t size) {
    const auto* first = static_cast<const std::byte*>(data);
    bytes_.insert(bytes_.end(), first, first + size);
  }
  std::vector<std::byte> bytes_;
};

class PacketReader {
 public:
  explicit PacketReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  /// What PacketWriter::put wrote: as its bytes, or by the owner's unpack(PacketReader&, T&).
  template <class T>
  void get(T& value) {
    if constexpr (PackedAsBytes<T>)
      take(&value, sizeof(T));
    else
      unpack(*this, value);
  }
  void get(std::string& text) {
    text.resize(get_size(1));
    take(text.data(), text.size());
  }
  template <class T>
  void get(std::vector<T>& values) {
    values.resize(get_size(PackedAsBytes<T> ? sizeof(T) : 1));
    if constexpr (PackedAsBytes<T>) {
      take(values.data(), values.size() * sizeof(T));
    } else {
      for (T& v : values) get(v);
    }
  }
  template <class T>
  void get(std::optional<T>& value) {
    bool has = false;
    get(has);
    value.reset();
    if (!has) return;
    T v{};  // not value.emplace(): clang 14 finds a nested struct with member initializers not default-constructible
    get(v);
    value = std::move(v);
  }
  template <class... F>
  void get_fields(F&... fields) {
    (get(fields), ...);
  }
  /// Whether every byte was read (a packet read by the wrong reader is an InternalError).
  bool done() const { return at_ == bytes_.size(); }

 private:
  /// A length, checked against what is left (each element takes at least `least` bytes).
  std::size_t get_size(std::size_t least) {
    std::size_t n = 0;
    get(n);
    SMG_CHECK(n <= (bytes_.size() - at_) / least, "a packet says {} elements with {} bytes left", n,
              bytes_.size() - at_);
    return n;
  }
  void take(void* data, std::size_t size) {
    SMG_CHECK(size <= bytes_.size() - at_, "a packet read past its end ({} bytes at {} of {})", size, at_,
              bytes_.size());
    if (size > 0) std::memcpy(data, bytes_.data() + at_, size);
    at_ += size;
  }
  std::span<const std::byte> bytes_;
  std::size_t at_ = 0;
};

/// Collective: every process's packet to every process; element r is rank r's (a process
/// with nothing to give passes an empty packet). Built on ProcessGroup::all_gather (lengths,
/// then the bytes carried in doubles), so it needs nothing of a backend beyond it.
std::vector<std::vector<std::byte>> exchange_packets(const ProcessGroup& group, std::span<const std::byte> mine);

}  // namespace smg
