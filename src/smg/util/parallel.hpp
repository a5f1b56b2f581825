#pragma once
// OpenMP loops run in parallel only above this much work (elements): below it a parallel
// region costs more than it saves, and far more when the cores are shared.

#include <cstddef>

namespace smg {

inline constexpr std::size_t kParallelThreshold = std::size_t{1} << 15;

}  // namespace smg
