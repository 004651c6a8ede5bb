#pragma once
// Exact dynamic stiffness of the helix as a curved, twisted Timoshenko rod (wave / transfer
// matrix method, Lee and Thompson, J. Sound Vib. 239(2), 2001). docs/beam.md has the equations.
//
// State along the wire, components in the Frenet frame (t, n, b) at s:
//   y = [u (3), theta (3), P (3, internal force), M (3, internal moment)],  dy/ds = S(omega) y.
// A uniform helix has constant S, so a segment of length L has the transfer matrix exp(S L) and
// the 12x12 dynamic stiffness of its end displacements/rotations. The wire is split into short
// identical segments per uniform zone (exp(S L) over a long wire is numerically singular), the
// segments are condensed one after the other onto the two ends of the flexible wire, and the ends
// are tied to the seat masters.
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/modal/mode_labels.hpp"
#include "coilspring/common/progress.hpp"
#include "coilspring/spring/rod_section.hpp"
#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

using Matrix12c = Eigen::Matrix<std::complex<double>, 12, 12>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

// The 12x12 state matrix S(omega) of a uniform helical rod (physical units): curvature kappa,
// tortuosity tau, section constants, angular frequency omega, hysteretic loss factor eta
// (E, G -> E (1 + i eta), G (1 + i eta)).
Matrix12c helix_state_matrix(const RodSection& section, double kappa, double tau, double omega,
                             double eta = 0.0);

// Dynamic stiffness of one uniform helical segment of arc length L: external end loads
// [F0; F1] = K [d0; d1], each end in its own Frenet frame, d = (u, theta), F = (force, moment).
Matrix12c segment_dynamic_stiffness(const RodSection& section, double kappa, double tau, double length,
                                    double omega, double eta = 0.0);

struct WaveMode {
    double frequency_hz = 0.0;
    Eigen::VectorXd theta;            // centerline parameters of the sample points
    Eigen::MatrixXd positions;        // sample points (N x 3)
    Eigen::MatrixXd translations;     // mode translations at the points (N x 3), unit max norm
    Eigen::MatrixXd rotations;        // mode rotations (N x 3)
    Eigen::VectorXd masses;           // wire mass represented by each point (for labels)
    ModeEnergy energy;                // expansion / twist / bending (classify_mode)
};

class WaveModel {
public:
    // Uses the spec's loss factor for harmonic(); modes are undamped.
    // rigid_end_zones (closed ends only): the end zones are tied to the seat masters at every
    // point, as the seats of the canonical spring are (default); false: the end zones are
    // flexible segments with their own pitch and only the wire ends are tied to the masters.
    explicit WaveModel(const SpringSpec& spec, bool rigid_end_zones = true);

    const SpringSpec& spec() const { return spec_; }
    const Centerline& centerline() const { return centerline_; }
    const RodSection& section() const { return section_; }
    // Flexible wire: [theta_begin, theta_end] (whole wire for open ends, the active zone for
    // closed ends, whose end zones are rigid with the seats).
    double flexible_theta_begin() const { return flex_begin_; }
    double flexible_theta_end() const { return flex_end_; }
    Eigen::Vector3d bottom_master() const { return bottom_master_; }
    Eigen::Vector3d top_master() const { return top_master_; }

    // 12x12 dynamic stiffness of the two seat masters (bottom ux..rz, then top), global axes,
    // including the inertia of the rigid end zones. eta < 0: the spec's loss factor.
    Matrix12c master_stiffness(double omega, double eta = -1.0, double omega_ref = 0.0) const;
    // (omega_ref: segment the wire for max(omega, omega_ref); results do not depend on it.)
    // K_p = F_top / x_b and K_t = F_bottom / x_b for an axial harmonic top-master motion (its
    // other 5 DOFs and the bottom master fixed), at each frequency [Hz].
    void harmonic(const Eigen::VectorXd& frequencies_hz, Eigen::VectorXcd& point, Eigen::VectorXcd& transfer,
                  const ProgressCallback& progress = {}) const;
    // Static axial stiffness (top master moved axially, other DOFs fixed) [N/m].
    double static_stiffness() const;

    // Wittrick-Williams count: number of constrained natural frequencies (both masters fixed)
    // below omega. Exact: the segments are kept shorter than any of their own clamped modes.
    int count_below(double omega) const;
    // Constrained natural frequencies: the first `count`, or all below max_frequency_hz
    // (both given: the smaller set). Bisection on the count (no root can be skipped).
    Eigen::VectorXd natural_frequencies(int count, double max_frequency_hz = 0.0,
                                        const ProgressCallback& progress = {}) const;
    // Mode shape at a natural frequency: displacements at `points_per_coil` points per coil of
    // the flexible wire (plus both ends).
    WaveMode mode_shape(double frequency_hz, int points_per_coil = 24) const;

    // Number of identical segments the flexible wire is split into at omega (for the docs/tests).
    int segments_at(double omega) const;
    // Lower bound of the segment count per coil (default 4); results do not depend on it
    // beyond rounding, which the stability test uses.
    void set_min_segments_per_coil(int n);

    // One uniform zone of the flexible wire.
    struct Zone {
        double theta_begin, theta_end, kappa, tau, ds_dtheta;
    };
    const std::vector<Zone>& zones() const { return zones_; }

private:
    struct Segment {
        int zone;
        double theta0, theta1;
    };
    std::vector<Segment> segmentation(double omega, int min_per_coil) const;
    template <typename Scalar>
    Eigen::Matrix<Scalar, 12, 12> wire_end_stiffness(double omega, double eta, int* negatives, double* log_det,
                                                    double omega_ref) const;
    template <typename Scalar>
    Eigen::Matrix<Scalar, 12, 12> to_masters(const Eigen::Matrix<Scalar, 12, 12>& wire_ends, double omega) const;

    SpringSpec spec_;
    Centerline centerline_;
    RodSection section_;
    double flex_begin_ = 0.0, flex_end_ = 0.0;
    std::vector<Zone> zones_;
    Eigen::Vector3d bottom_master_, top_master_;
    Eigen::Matrix<double, 6, 6> bottom_rigid_mass_, top_rigid_mass_;
    int min_per_coil_ = 4;
    double length_scale_ = 1.0, force_scale_ = 1.0;  // nondimensional units of the condensation
};

}  // namespace coilspring
