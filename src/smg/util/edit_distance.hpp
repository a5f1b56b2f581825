#pragma once
// Levenshtein distance, for "did you mean …?" suggestions on misspelt keys and keywords.

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace smg {

/// The least number of single-character insertions, deletions and substitutions turning `a` into `b`.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// The nearest of `names` to `word` within `max_edits` edits (the first of equally near ones),
/// or "" if none is that near: the "did you mean …?" of a misspelt command, flag or choice.
inline std::string nearest_name(std::string_view word, const std::vector<std::string>& names,
                                std::size_t max_edits = 2) {
  std::string best;
  std::size_t distance = max_edits + 1;
  for (const std::string& n : names)
    if (const std::size_t d = edit_distance(word, n); d < distance) {
      distance = d;
      best = n;
    }
  return best;
}

}  // namespace smg
