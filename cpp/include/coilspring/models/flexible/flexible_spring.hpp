#pragma once
// The flexible spring: Craig-Bampton reduction of the solid model (solid_model.hpp) with the
// seat masters (and optionally extra nodes) as the interface, and stress modes for modal
// stress recovery. docs/flexible.md.
//
// Reduced coordinates s = [interface coordinates | modal coordinates q]. Interface
// coordinates, in this order: the kept master DOFs (of bottom ux, uy, uz, rx, ry, rz, top
// ux..rz; indices 0..11), then ux, uy, uz of each extra interface node.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/modal/mode_labels.hpp"
#include "coilspring/modal/reduced_harmonic.hpp"
#include "coilspring/common/progress.hpp"
#include "coilspring/models/solid/solid_model.hpp"

namespace coilspring {

struct FlexibleOptions {
    double max_frequency_hz = 1000.0;      // fixed-interface modes below this (0: use mode_count)
    int mode_count = 0;                    // or the first mode_count (both: the smaller set)
    std::vector<int> interface_master_dofs;  // kept master DOFs (subset of 0..11); empty = all 12.
                                             // Released ones become interior (free) DOFs.
    std::vector<int> extra_nodes;          // mesh nodes outside the seats kept as interface nodes
    bool stress_modes = true;              // compute the stress modes at every node now (else on
                                           // first use of stress_modes(); point_stress_modes() needs none)
};

struct FlexibleTimings {
    double reduction_seconds = 0.0, stress_seconds = 0.0;
};

class FlexibleSpring {
public:
    FlexibleSpring(const SolidModel& solid, const FlexibleOptions& options = {}, const ProgressCallback& progress = {});

    const CraigBamptonReduction& reduction() const { return cb_; }
    const Eigen::MatrixXd& mass() const { return cb_.mass; }
    const Eigen::MatrixXd& stiffness() const { return cb_.stiffness; }
    const Eigen::VectorXd& frequencies_hz() const { return cb_.frequencies_hz; }
    Eigen::Index size() const { return cb_.size(); }
    Eigen::Index interface_count() const { return cb_.boundary_count(); }
    // Reduced coordinate of master DOF j (0..11), or -1 when it was released.
    int master_coordinate(int j) const;
    const std::vector<int>& kept_master_dofs() const { return kept_; }
    const std::vector<int>& extra_nodes() const { return extra_nodes_; }
    // Stress modes at every node: 6 N x size() (rows node-major, xx yy zz xy yz zx) [Pa per unit s],
    // computed on first use unless FlexibleOptions::stress_modes made them at construction.
    // Not thread-safe on first use.
    const Eigen::MatrixXd& stress_modes() const;
    // Stress modes at the given mesh nodes only: 6 n x size() (the same rows of stress_modes()).
    Eigen::MatrixXd point_stress_modes(const std::vector<int>& nodes) const;
    // Displacements of the given mesh nodes per reduced coordinate: 3 n x size() (node-major).
    Eigen::MatrixXd displacement_rows(const std::vector<int>& nodes) const;
    // Displacements of every node per reduced coordinate: 3 N x size().
    Eigen::MatrixXd displacement_basis() const;
    const FlexibleTimings& timings() const { return timings_; }
    const SolidModel& solid() const { return solid_; }
    // Movement type of every fixed-interface mode (mode_labels.hpp, on the solid's nodes).
    std::vector<ModeEnergy> mode_energies() const;

private:
    const SolidModel& solid_;
    CraigBamptonReduction cb_;
    std::vector<int> kept_, extra_nodes_;
    std::vector<int> master_coordinate_;
    mutable Eigen::MatrixXd stress_modes_;
    FlexibleTimings timings_;
};

// Built-in check of another boundary condition: the natural frequencies with the master DOFs
// `held` fixed (all other master DOFs free) below max_frequency_hz, of the full solid model
// (shift-invert Lanczos on the tied model) and of the reduced one (dense). Held DOFs must be
// kept interface DOFs.
struct FrequencyComparison {
    Eigen::VectorXd full_hz, reduced_hz;  // ascending, the same count (the smaller)
};
FrequencyComparison compare_frequencies(const SolidModel& solid, const FlexibleSpring& flexible,
                                        const std::vector<int>& held, double max_frequency_hz,
                                        const ProgressCallback& progress = {});

// Built-in check of the static stiffness: the top master's axial and lateral stiffness (bottom
// fixed, top guided) of the reduced model and of the full model (a sparse static solve).
struct StaticComparison {
    double full_axial = 0.0, reduced_axial = 0.0, full_lateral = 0.0, reduced_lateral = 0.0;
};
StaticComparison compare_static(const SolidModel& solid, const FlexibleSpring& flexible);

// Full-order harmonic solve of the unreduced (tied) solid model for the cross-check of the
// reduced one: bottom seat held, top master uz driven, the other top master DOFs held, loss
// factor eta. Stress amplitudes (6 per node, complex) at the given mesh nodes.
struct FullHarmonic {
    HarmonicSolution response;        // states over the solid's reduced (tied) DOFs
    Eigen::MatrixXcd stress;          // 6 n_nodes x frequencies
};
FullHarmonic full_order_harmonic(const SolidModel& solid, double loss_factor, const Eigen::VectorXd& frequencies_hz,
                                 const std::vector<int>& stress_nodes, const ProgressCallback& progress = {});

}  // namespace coilspring
