// The parameters a scene knows, by name: the one table that the scene checks values against
// and that docs/parameters.md lists.
#pragma once

#include <string>
#include <vector>

namespace lpm {

enum class ParamKind { Real, Integer, Choice };

struct ParamSpec {
    const char* name;
    ParamKind kind;
    // Real/Integer: allowed interval; `lower_open` excludes the lower end (e.g. dt > 0).
    double lower;
    double upper;
    bool lower_open;
    // Real/Integer: default when `has_default`; Choice: the first choice is the default.
    bool has_default;
    double default_value;
    std::vector<const char*> choices;
    const char* meaning;
};

// The table of every parameter the library knows, in documentation order.
const std::vector<ParamSpec>& parameter_table();
const ParamSpec* find_parameter(const std::string& name);

// "real", "integer" or "choice".
const char* kind_name(ParamKind kind);
// The values a parameter takes, as text: a choice's choices joined by '|' (default first), a
// number's range ("> 0", ">= 0", "[0, 1]", "(0, 1]", "finite"), each bound in the shortest
// text that reads back as the same double.
std::string allowed_text(const ParamSpec& spec);

}  // namespace lpm
