#pragma once
// Typed exceptions of the coilspring C++ core. The Python module maps them to
// coilspring.InvalidParameterError (a ValueError), coilspring.SolverError and
// coilspring.Cancelled.
#include <stdexcept>
#include <string>

namespace coilspring {

// Bad user input: names the parameter and the allowed range.
class InvalidParameter : public std::invalid_argument {
public:
    InvalidParameter(std::string parameter, const std::string& message)
        : std::invalid_argument(parameter + ": " + message), parameter_(std::move(parameter)) {}
    const std::string& parameter() const noexcept { return parameter_; }

private:
    std::string parameter_;
};

// A numerical solver failed (singular matrix, no convergence, integrator error flag).
class SolverError : public std::runtime_error {
public:
    explicit SolverError(const std::string& message) : std::runtime_error(message) {}
};

// A long computation was stopped by its progress callback (e.g. Ctrl-C in Python).
class Cancelled : public std::runtime_error {
public:
    explicit Cancelled(const std::string& stage) : std::runtime_error("cancelled during " + stage) {}
};

// Throws InvalidParameter unless lo < value < hi (bounds open) and value is finite.
void require_in_open_range(const std::string& parameter, double value, double lo, double hi);
// Throws InvalidParameter unless value is finite and > 0.
void require_positive(const std::string& parameter, double value);

}  // namespace coilspring
