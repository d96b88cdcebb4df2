// The scene: parameters by name, as text or numbers, checked one by one when they are set.
// Combinations are checked when a simulation is made from the scene (config.hpp).
#pragma once

#include "scene/parameters.hpp"

#include <map>
#include <string>
#include <vector>

namespace lpm {

class Scene {
public:
    // Both throw lpm::Error and leave the scene unchanged on failure.
    void set(const std::string& name, const std::string& text);
    void set_real(const std::string& name, double value);
    // Applies every "name = value" line of the text, or none of them.
    void apply_text(const std::string& text, const std::string& origin);
    void load_file(const std::string& path);

    bool is_set(const std::string& name) const { return values_.count(name) != 0; }
    // The value, or the default; throws Errc::missing_parameter when neither exists.
    double number(const std::string& name) const;
    std::string choice(const std::string& name) const;
    // Canonical text of the value ("" for an unset parameter without a default).
    std::string text(const std::string& name) const;
    // Every explicitly set parameter as "name = value" lines (sorted by name); apply_text of
    // this text rebuilds an equal scene.
    std::string to_text() const;
    // Back to its default (nothing to do when unset).
    void unset(const std::string& name) { values_.erase(name); }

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
