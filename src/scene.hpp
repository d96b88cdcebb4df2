// The scene: parameters by name, as text or numbers, checked one by one when they are set.
// Combinations are checked when a simulation is made from the scene (config.hpp).
#pragma once

#include <map>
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

class Scene {
public:
    // Both throw lpm::Error and leave the scene unchanged on failure.
    void set(const std::string& name, const std::string& text);
    void set_real(const std::string& name, double value);
    // Applies every "name = value" line of the text, or none of them.
    void apply_text(const std::string& text, const std::string& origin);
    void load_file(const std::string& path);

    bool is_set(const std::string& name) const { return values_.count(name) != 0; }
    // The value, or the default; throws LPM_ERROR_MISSING_PARAMETER when neither exists.
    double number(const std::string& name) const;
    std::string choice(const std::string& name) const;
    // Canonical text of the value ("" for an unset parameter without a default).
    std::string text(const std::string& name) const;
    // Every explicitly set parameter as "name = value" lines (sorted by name); apply_text of
    // this text rebuilds an equal scene.
    std::string to_text() const;

private:
    struct Value {
        double number = 0.0;
        std::string text;
    };
    static Value parse(const ParamSpec& spec, const std::string& text);
    static Value from_number(const ParamSpec& spec, double value);
    std::map<std::string, Value> values_;
};

}  // namespace lpm
