#pragma once
// Harmonic response of a structure to a unit harmonic motion of one prescribed coordinate,
// the other prescribed coordinates held: D(w) = K (1 + i eta) + i w C - w^2 M,
// free coordinates s_f = -D_ff^-1 D_fp e_drive, reactions R = D s at the prescribed ones.
// K_p = R(drive) and K_t = -R(bottom): the force on the driven coordinate and the force the
// structure exerts on the `bottom` coordinate, per unit drive (the coilspring convention,
// both -> +k at low frequency).
//  - harmonic_reduced: dense reduced model (Craig-Bampton), returns all reduced states so
//    that stresses follow from the stress modes.
//  - harmonic_full: the same on the sparse unreduced model (sparse complex LU per
//    frequency; for cross-checks on coarse meshes).
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/progress.hpp"

namespace coilspring {

struct HarmonicDrive {
    std::vector<int> prescribed;  // coordinates held or driven (distinct)
    int drive = -1;               // one of `prescribed`: unit motion
    int bottom = -1;              // one of `prescribed`: its force gives K_t
};

struct HarmonicSolution {
    Eigen::VectorXd frequencies_hz;
    Eigen::VectorXcd point;      // K_p [N/m]
    Eigen::VectorXcd transfer;   // K_t [N/m]
    Eigen::MatrixXcd states;     // coordinates x frequencies (the drive's column of s)
};

// C may be empty (no viscous damping). Throws InvalidParameter for bad sizes, indices,
// frequencies (finite, >= 0) or loss factor (finite, >= 0), SolverError at a singular D.
HarmonicSolution harmonic_reduced(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C,
                                  double loss_factor, const HarmonicDrive& drive,
                                  const Eigen::VectorXd& frequencies_hz, const ProgressCallback& progress = {});

HarmonicSolution harmonic_full(const SparseMatrix& M, const SparseMatrix& K, double loss_factor,
                               const HarmonicDrive& drive, const Eigen::VectorXd& frequencies_hz,
                               const ProgressCallback& progress = {});

}  // namespace coilspring
