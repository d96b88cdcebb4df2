// Names the host may have mistyped: the edit distance between two names and the closest of a
// list of known names, for the "did you mean" hint of an unknown-name error.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lpm {

// Damerau-Levenshtein distance (optimal string alignment): the fewest insertions, deletions,
// substitutions and swaps of two adjacent characters that turn `a` into `b`. Bytes, case-sensitive.
std::size_t edit_distance(const std::string& a, const std::string& b);

// The first of `known` (in their order) nearest to `name`, if it is close: at most
// max(2, size/4) edits away and fewer edits than `name` has characters. "" when none is.
std::string closest_name(const std::string& name, const std::vector<std::string>& known);

// " (did you mean 'x'?)" with the closest known name, or "" when none is close.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& known);

}  // namespace lpm
