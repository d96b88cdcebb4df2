#include "scene.hpp"

#include "error.hpp"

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
// Integers travel through doubles: keep them exactly representable.
constexpr double kMaxInteger = 9007199254740992.0;  // 2^53

ParamSpec real(const char* name, double lower, bool lower_open, double upper, bool has_default,
               double default_value, const char* meaning) {
    return {name, ParamKind::Real, lower, upper, lower_open, has_default, default_value, {}, meaning};
}
ParamSpec integer(const char* name, double lower, double upper, bool has_default,
                  double default_value, const char* meaning) {
    return {name, ParamKind::Integer, lower, upper, false, has_default, default_value, {}, meaning};
}
ParamSpec choice(const char* name, std::vector<const char*> choices, const char* meaning) {
    return {name, ParamKind::Choice, 0, 0, false, true, 0, std::move(choices), meaning};
}

std::vector<ParamSpec> make_table() {
    const std::vector<const char*> side{"open", "wall", "periodic"};
    return {
        integer("lattice.nx", 1, 1 << 30, false, 0, "cells along x"),
        integer("lattice.ny", 1, 1 << 30, false, 0, "cells along y"),
        real("lattice.dx", 0, true, kInf, false, 0, "cell spacing along x, m"),
        real("lattice.dy", 0, true, kInf, false, 0, "cell spacing along y, m"),
        real("lattice.x0", -kInf, false, kInf, true, 0, "lower-left corner x, m"),
        real("lattice.y0", -kInf, false, kInf, true, 0, "lower-left corner y, m"),
        real("time.dt", 0, true, kInf, false, 0, "time step, s"),
        real("particle.diameter", 0, true, kInf, false, 0, "particle diameter, m"),
        real("particle.density", 0, true, kInf, false, 0, "particle density, kg/m^3"),
        real("fluid.density", 0, false, kInf, true, 1000, "fluid density, kg/m^3"),
        real("fluid.viscosity", 0, true, kInf, true, 1e-3, "fluid dynamic viscosity, Pa s"),
        choice("gravity", {"off", "on"}, "gravity and buoyancy"),
        real("gravity.x", -kInf, false, kInf, true, 0, "gravity x, m/s^2"),
        real("gravity.y", -kInf, false, kInf, true, -9.81, "gravity y, m/s^2"),
        choice("drag", {"off", "stokes", "schiller-naumann", "hindered"}, "drag law"),
        real("drag.tau", 0, true, kInf, false, 0, "particle relaxation time, s (overrides Stokes)"),
        real("drag.exponent", 0, false, kInf, true, 4.65, "exponent n of the hindered closure"),
        choice("drag.basis", {"lump", "quasi"}, "velocity the drag acts on"),
        choice("integrator", {"exponential", "euler", "verlet"}, "time integrator of the forces"),
        choice("dispersion", {"paper", "conservative"}, "quasi-particles of a lump"),
        choice("collisions", {"off", "on"}, "particle-particle collisions"),
        choice("collision.model", {"paper", "kinetic"}, "collision procedure"),
        real("collision.restitution", 0, false, 1, true, 0.8, "normal restitution e"),
        real("collision.tangential_restitution", 0, false, 1, true, 0.1,
             "tangential restitution beta"),
        real("collision.friction", 0, false, kInf, true, 0.1, "Coulomb friction mu_c"),
        choice("collision.radial", {"g0_a", "g0_b", "g0_c", "g0_h"}, "radial distribution function"),
        real("collision.max_packing", 0, true, 1, true, 0.64, "maximum packing fraction Phi"),
        choice("collision.rate", {"paper", "kinetic"}, "collision number reading (A2)"),
        choice("collision.normal", {"paper", "averaged"}, "impact normal reading (A5)"),
        choice("drag_work.displacement", {"full", "drag"}, "displacement in drag_work (A6)"),
        choice("diffusion", {"off", "on"}, "symmetric spreading (Brownian motion)"),
        real("diffusion.coefficient", 0, false, kInf, false, 0, "diffusivity D_B, m^2/s"),
        choice("boundary.xlo", side, "lower x side"),
        choice("boundary.xhi", side, "upper x side"),
        choice("boundary.ylo", side, "lower y side"),
        choice("boundary.yhi", side, "upper y side"),
        real("boundary.restitution", 0, false, 1, true, 1, "wall restitution"),
        integer("threads", 0, 4096, true, 0, "threads inside a call, 0 = all cores"),
        integer("seed", 0, kMaxInteger, true, 0, "seed for anything random"),
    };
}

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

const std::vector<ParamSpec>& parameter_table() {
    static const std::vector<ParamSpec> table = make_table();
    return table;
}

const ParamSpec* find_parameter(const std::string& name) {
    for (const auto& spec : parameter_table())
        if (name == spec.name) return &spec;
    return nullptr;
}

static const ParamSpec& require_parameter(const std::string& name) {
    const ParamSpec* spec = find_parameter(name);
    if (!spec) fail(LPM_ERROR_UNKNOWN_NAME, "unknown scene parameter '", name, "'");
    return *spec;
}

Scene::Value Scene::from_number(const ParamSpec& spec, double value) {
    if (spec.kind == ParamKind::Choice) {
        std::string options;
        for (const char* option : spec.choices) options += std::string(options.empty() ? "" : ", ") + option;
        fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' is a choice (", options,
             "), not a number");
    }
    if (!std::isfinite(value))
        fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' must be finite, got ", value);
    if (spec.kind == ParamKind::Integer && value != std::floor(value))
        fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' must be an integer, got ", value);
    const bool below = spec.lower_open ? !(value > spec.lower) : !(value >= spec.lower);
    if (below || value > spec.upper) {
        if (spec.upper == kInf)
            fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' must be ",
                 spec.lower_open ? "> " : ">= ", spec.lower, ", got ", value);
        fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' must be in ",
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
        fail(LPM_ERROR_INVALID_VALUE, "parameter '", spec.name, "' must be one of ", options,
             "; got '", text, "'");
    }
    double value = 0;
    if (!parse_double(text, value))
        fail(LPM_ERROR_PARSE, "parameter '", spec.name, "' needs a number, got '", text, "'");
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
            fail(LPM_ERROR_PARSE, origin, ":", number, ": expected 'name = value', got '", line, "'");
        const std::string name = trim(line.substr(0, equals));
        const std::string value = trim(line.substr(equals + 1));
        try {
            updated.set(name, value);
        } catch (const Error& error) {
            fail(error.status() == LPM_ERROR_UNKNOWN_NAME ? LPM_ERROR_UNKNOWN_NAME : LPM_ERROR_PARSE,
                 origin, ":", number, ": ", error.what());
        }
    }
    *this = std::move(updated);
}

void Scene::load_file(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(LPM_ERROR_IO, "cannot open scene file '", path, "'");
    std::ostringstream content;
    content << file.rdbuf();
    if (file.bad()) fail(LPM_ERROR_IO, "cannot read scene file '", path, "'");
    const std::string text = content.str();
    if (text.find('\0') != std::string::npos)
        fail(LPM_ERROR_PARSE, "scene file '", path, "' is not text (contains a NUL byte)");
    apply_text(text, path);
}

double Scene::number(const std::string& name) const {
    const ParamSpec& spec = require_parameter(name);
    const auto found = values_.find(name);
    if (found != values_.end()) return found->second.number;
    if (!spec.has_default)
        fail(LPM_ERROR_MISSING_PARAMETER, "scene parameter '", name, "' is required but not set");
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
