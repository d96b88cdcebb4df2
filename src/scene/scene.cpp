#include "scene/scene.hpp"

#include "base/error.hpp"
#include "base/names.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace lpm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format_number(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

std::string trim(const std::string& text) {
    const char* space = " \t\r\n\f\v";
    const auto first = text.find_first_not_of(space);
    if (first == std::string::npos) return "";
    const auto last = text.find_last_not_of(space);
    return text.substr(first, last - first + 1);
}

// strtod of the whole text, C locale digits only; no nan/inf spelled out.
bool parse_double(const std::string& text, double& value) {
    if (text.empty()) return false;
    for (char c : text) {
        if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' ||
              c == 'e' || c == 'E'))
            return false;
    }
    errno = 0;
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    return end == text.c_str() + text.size() && errno != ERANGE;
}

}  // namespace

static const ParamSpec& require_parameter(const std::string& name) {
    const ParamSpec* spec = find_parameter(name);
    if (!spec) {
        std::vector<std::string> known;
        for (const ParamSpec& each : parameter_table()) known.emplace_back(each.name);
        fail(Errc::unknown_name, "unknown scene parameter '", name, "'", did_you_mean(name, known));
    }
    return *spec;
}

Scene::Value Scene::from_number(const ParamSpec& spec, double value) {
    if (spec.kind == ParamKind::Choice) {
        std::string options;
        for (const char* option : spec.choices) options += std::string(options.empty() ? "" : ", ") + option;
        fail(Errc::invalid_value, "parameter '", spec.name, "' is a choice (", options,
             "), not a number");
    }
    if (!std::isfinite(value))
        fail(Errc::invalid_value, "parameter '", spec.name, "' must be finite, got ", value);
    if (spec.kind == ParamKind::Integer && value != std::floor(value))
        fail(Errc::invalid_value, "parameter '", spec.name, "' must be an integer, got ", value);
    const bool below = spec.lower_open ? !(value > spec.lower) : !(value >= spec.lower);
    if (below || value > spec.upper) {
        if (spec.upper == kInf)
            fail(Errc::invalid_value, "parameter '", spec.name, "' must be ",
                 spec.lower_open ? "> " : ">= ", spec.lower, ", got ", value);
        fail(Errc::invalid_value, "parameter '", spec.name, "' must be in ",
             spec.lower_open ? "(" : "[", spec.lower, ", ", spec.upper, "], got ", value);
    }
    return {value, format_number(value)};
}

Scene::Value Scene::parse(const ParamSpec& spec, const std::string& raw) {
    const std::string text = trim(raw);
    if (spec.kind == ParamKind::Choice) {
        for (std::size_t i = 0; i < spec.choices.size(); ++i)
            if (text == spec.choices[i]) return {static_cast<double>(i), text};
        std::string options;
        for (const char* option : spec.choices) options += std::string(options.empty() ? "" : ", ") + option;
        fail(Errc::invalid_value, "parameter '", spec.name, "' must be one of ", options,
             "; got '", text, "'");
    }
    double value = 0;
    if (!parse_double(text, value))
        fail(Errc::parse, "parameter '", spec.name, "' needs a number, got '", text, "'");
    return from_number(spec, value);
}

void Scene::set(const std::string& name, const std::string& text) {
    const ParamSpec& spec = require_parameter(name);
    values_[name] = parse(spec, text);
}

void Scene::set_real(const std::string& name, double value) {
    const ParamSpec& spec = require_parameter(name);
    values_[name] = from_number(spec, value);
}

void Scene::apply_text(const std::string& text, const std::string& origin) {
    Scene updated = *this;  // all lines or none
    std::istringstream lines(text);
    std::string line;
    int number = 0;
    while (std::getline(lines, line)) {
        ++number;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        line = trim(line);
        if (line.empty()) continue;
        const auto equals = line.find('=');
        if (equals == std::string::npos)
            fail(Errc::parse, origin, ":", number, ": expected 'name = value', got '", line, "'");
        const std::string name = trim(line.substr(0, equals));
        const std::string value = trim(line.substr(equals + 1));
        try {
            updated.set(name, value);
        } catch (const Error& error) {
            fail(error.code() == Errc::unknown_name ? Errc::unknown_name : Errc::parse,
                 origin, ":", number, ": ", error.what());
        }
    }
    *this = std::move(updated);
}

void Scene::load_file(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(Errc::io, "cannot open scene file '", path, "'");
    std::ostringstream content;
    content << file.rdbuf();
    if (file.bad()) fail(Errc::io, "cannot read scene file '", path, "'");
    const std::string text = content.str();
    if (text.find('\0') != std::string::npos)
        fail(Errc::parse, "scene file '", path, "' is not text (contains a NUL byte)");
    apply_text(text, path);
}

double Scene::number(const std::string& name) const {
    const ParamSpec& spec = require_parameter(name);
    const auto found = values_.find(name);
    if (found != values_.end()) return found->second.number;
    if (!spec.has_default)
        fail(Errc::missing_parameter, "scene parameter '", name, "' is required but not set");
    return spec.default_value;
}

std::string Scene::choice(const std::string& name) const {
    const ParamSpec& spec = require_parameter(name);
    const auto found = values_.find(name);
    return found != values_.end() ? found->second.text : std::string(spec.choices.front());
}

std::string Scene::text(const std::string& name) const {
    const ParamSpec& spec = require_parameter(name);
    const auto found = values_.find(name);
    if (found != values_.end()) return found->second.text;
    if (spec.kind == ParamKind::Choice) return spec.choices.front();
    return spec.has_default ? format_number(spec.default_value) : std::string();
}

std::string Scene::to_text() const {
    std::string text;
    for (const auto& [name, value] : values_) text += name + " = " + value.text + "\n";
    return text;
}

}  // namespace lpm
