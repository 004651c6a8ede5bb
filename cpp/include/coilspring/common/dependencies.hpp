#pragma once
// Proves at run time that the numerical libraries coilspring links are present and work.
#include <string>

namespace coilspring {

struct DependencyReport {
    std::string eigen_version, cholmod_version, sundials_version, spectra_version;
    double cholmod_residual;   // |A x - b| of a small SPD solve
    double spectra_error;      // error of the smallest eigenvalue of a small known matrix
    double cvode_error;        // |y(1) - exp(-1)| for y' = -y
};

DependencyReport check_dependencies();

}  // namespace coilspring
