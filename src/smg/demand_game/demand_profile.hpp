#pragma once
// A pure profile of the demand game G2 over all its stage games: d_i(t, e) per user and
// stage game, stage-major (s·n + i, s = t·L + level). Stored in the narrowest integer that
// holds every D_i: one byte when every dmax ≤ 255 (the common case: 10^7 users over 120
// stage games in 1.2 GB), two bytes up to 65535, else four. The storage is not zero-filled:
// whoever builds a profile writes every entry.

#include <cstddef>
#include <cstdint>
#include <span>

#include "smg/util/large_buffer.hpp"

namespace smg {

class DemandProfile {
 public:
  DemandProfile() = default;
  /// Room for `stage_games` × `users` demands in 0..max_demand (≥ 0), not initialised.
  DemandProfile(std::size_t stage_games, std::size_t users, std::int32_t max_demand);
  /// A copy of stage-major demands (s·n + i), e.g. FIP's working profile.
  static DemandProfile from_values(std::span<const std::int32_t> demands, std::size_t stage_games, std::size_t users);

  /// Bytes per demand for demands in 0..max_demand: 1, 2 or 4.
  static std::size_t bytes_per_demand(std::int32_t max_demand);

  std::size_t stage_games() const { return stage_games_; }
  std::size_t users() const { return users_; }
  bool empty() const { return stage_games_ * users_ == 0; }
  std::size_t bytes_per_demand() const { return width_; }

  /// d_i at stage game s.
  std::int32_t operator()(std::size_t s, std::size_t i) const {
    const std::size_t k = s * users_ + i;
    switch (width_) {
      case 1:
        return bytes_[k];
      case 2:
        return reinterpret_cast<const std::uint16_t*>(bytes_.data())[k];
      default:
        return reinterpret_cast<const std::int32_t*>(bytes_.data())[k];
    }
  }

  /// Calls f(p) with p the typed storage (std::uint8_t*, std::uint16_t* or std::int32_t*,
  /// stage-major) and returns what f returns.
  template <class F>
  decltype(auto) visit(F&& f) {
    switch (width_) {
      case 1:
        return f(bytes_.data());
      case 2:
        return f(reinterpret_cast<std::uint16_t*>(bytes_.data()));
      default:
        return f(reinterpret_cast<std::int32_t*>(bytes_.data()));
    }
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    switch (width_) {
      case 1:
        return f(static_cast<const std::uint8_t*>(bytes_.data()));
      case 2:
        return f(reinterpret_cast<const std::uint16_t*>(bytes_.data()));
      default:
        return f(reinterpret_cast<const std::int32_t*>(bytes_.data()));
    }
  }

  /// Same shape and demands (the storage width may differ).
  bool operator==(const DemandProfile& other) const;

 private:
  LargeBuffer<std::uint8_t> bytes_;
  std::size_t stage_games_ = 0, users_ = 0;
  std::uint8_t width_ = 1;
};

}  // namespace smg
