#pragma once
// Modal stress recovery: a stress mode per basis vector, stresses of any reduced state, and
// the derived scalars (von Mises, principal) computed from recovered components only.
//
// Component order everywhere: xx, yy, zz, xy, yz, zx (engineering tensor components, Pa).
// A "component matrix" has 6 rows per point: rows 6p..6p+5 belong to point p.
#include <Eigen/Core>
#include <complex>

#include "coilspring/linalg/cholmod_solver.hpp"

namespace coilspring {

// Stress modes: sigma_j = S u_j for every column u_j of a full displacement basis.
// S: 6 n_points x n_full (sparse stress operator), basis: n_full x r. Returns 6 n_points x r.
Eigen::MatrixXd stress_modes(const SparseMatrix& stress_operator, const Eigen::MatrixXd& displacement_basis);

// Rows of a stress-mode matrix for the selected points (6 rows each, in the given order).
Eigen::MatrixXd select_points(const Eigen::MatrixXd& stress_modes, const Eigen::VectorXi& points);

// Stress components of reduced states: modes (6 p x r) times states (r x k) -> 6 p x k.
// (A plain product; kept here so that every model recovers stresses the same way.)
Eigen::MatrixXd recover_stress(const Eigen::MatrixXd& stress_modes, const Eigen::MatrixXd& states);

// von Mises stress of each 6-component column block: components 6 p x k -> p x k.
Eigen::MatrixXd recovered_von_mises(const Eigen::MatrixXd& components);
// Principal stresses of point p at state k: result rows 3p..3p+2, descending (s1 >= s2 >= s3).
Eigen::MatrixXd recovered_principal(const Eigen::MatrixXd& components);

// Harmonic stress: complex amplitudes A (6 p x nf), physical stress Re(A e^{i phi}).
// The peak of von Mises over one cycle is exact (largest eigenvalue of a 2 x 2 quadratic form).
// The largest principal stress's peak R: `phases` samples per cycle (rounded up to even; one
// closed-form eigen solve gives two, as s(phi + pi) = -s(phi)), then a branch and bound on the
// envelope bound s1(phi) >= V cos(phi - phi*) (src/modal/cyclic_peak.hpp) until the true peak V
// is certified: R <= V and V <= R (1 + 1e-12), up to the eigenvalue rounding, with no assumption
// on the number of peaks; R >= V cos(pi / phases) always. (Envelopes nearly flat over a wide
// phase range fall back to Brent's method on each sampled peak, to 1e-6 rad.) The least
// principal stress's trough is minus that peak exactly (s3(phi + pi) = -s1(phi)). Parallel over
// the columns (OpenMP).
struct CyclicStress {
    Eigen::MatrixXd von_mises;      // p x nf, max over the cycle
    Eigen::MatrixXd max_principal;  // p x nf, max of s1 over the cycle
    Eigen::MatrixXd min_principal;  // p x nf, min of s3 over the cycle
};
CyclicStress cyclic_stress(const Eigen::MatrixXcd& amplitudes, int phases = 72);
// The same for the amplitudes A = stress_modes (6 p x r, real) times states (r x nf, complex),
// formed here (two real products) rather than by the caller.
CyclicStress cyclic_stress_of_states(const Eigen::Ref<const Eigen::MatrixXd>& stress_modes,
                                     const Eigen::Ref<const Eigen::MatrixXcd>& states, int phases = 72);

}  // namespace coilspring
