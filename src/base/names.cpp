#include "base/names.hpp"

#include <algorithm>

namespace lpm {

std::size_t edit_distance(const std::string& a, const std::string& b) {
    // three rows of the (|a|+1) x (|b|+1) table: i-2, i-1, i
    const std::size_t n = b.size();
    std::vector<std::size_t> before(n + 1), previous(n + 1), current(n + 1);
    for (std::size_t j = 0; j <= n; ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= n; ++j) {
            const std::size_t substitution = a[i - 1] == b[j - 1] ? 0 : 1;
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + substitution});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                current[j] = std::min(current[j], before[j - 2] + 1);  // adjacent swap
        }
        std::swap(before, previous);
        std::swap(previous, current);
    }
    return previous[n];
}

std::string closest_name(const std::string& name, const std::vector<std::string>& known) {
    const std::size_t limit = std::max<std::size_t>(2, name.size() / 4);
    std::string best;
    std::size_t best_distance = limit + 1;
    for (const std::string& candidate : known) {
        const std::size_t distance = edit_distance(name, candidate);
        if (distance < best_distance && distance < name.size()) {
            best = candidate;
            best_distance = distance;
        }
    }
    return best;
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& known) {
    const std::string closest = closest_name(name, known);
    return closest.empty() ? std::string() : " (did you mean '" + closest + "'?)";
}

}  // namespace lpm
