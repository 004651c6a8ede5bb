#pragma once
// Model 1 of the physics notes: N masses on the spring axis joined by N-1 spring-damper
// elements, k_i = (N-1) K_s, m_i = M_s / N, the end masses riding with the seats, and
// optional coil-contact (penalty) elements between neighbours. Axial motion only.
//
// As a PartitionedSystem: free DOFs = masses 1..N-2, prescribed DOFs = (bottom seat, top
// seat) = (mass 0, mass N-1). docs/chain.md gives the choices (rate, mass, damping, contact).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

struct ChainOptions {
    int n_masses = 20;              // N >= 3
    double rate = 0.0;              // K_s [N/m]; 0 = the textbook rate G d^4 / (8 D^3 n_a)
    double active_mass = 0.0;       // M_s [kg]; 0 = the active coils' mass
    double seat_mass = -1.0;        // added to each end mass [kg]; < 0 = half the end coils' mass
    enum class DampingModel { modal, element };
    // modal:   ratio on every constrained mode, acting on the motion relative to the quasi-static
    //          shape (rigid motion is undamped); element: c_i = (2 ratio / w1) k_i per element.
    DampingModel damping_model = DampingModel::modal;
    double damping_ratio = -1.0;    // < 0 = spec.damping.modal_ratio
    bool contact = false;           // coil-contact elements between neighbouring masses
    double contact_stiffness = 0.0; // k_N [N/m]; 0 = 100 k_i
    double contact_tolerance = 0.0; // z_tol [m]: contact starts z_tol before the solid spacing
};

struct ChainModes {
    Eigen::VectorXd frequencies;    // Hz, ascending
    Eigen::MatrixXd shapes;         // N x modes over all masses (0 at the ends), mass-normalised
};

class ChainModel {
public:
    static constexpr Eigen::Index bottom = 0, top = 1;   // prescribed DOF indices

    ChainModel(const SpringSpec& spec, const ChainOptions& options);

    int n_masses() const { return n_; }
    double rate() const { return rate_; }                    // K_s
    double active_mass() const { return active_mass_; }      // M_s
    double seat_mass() const { return seat_mass_; }
    double element_stiffness() const { return k_element_; }  // k_i = (N-1) K_s
    double node_mass() const { return m_node_; }             // m_i = M_s / N
    double element_damping() const;                          // c_i (element model), else 0
    double solid_gap() const { return solid_gap_; }          // gap0 of each contact element [m]
    double contact_stiffness() const { return k_contact_; }
    const Eigen::VectorXd& positions() const { return z_; }  // mass positions on the axis, free state [m]

    const PartitionedSystem& system() const { return system_; }
    const std::vector<GapContact>& contacts() const { return contacts_; }

    double static_stiffness() const;
    ChainModes modes() const;
    // loss_factor: hysteretic K(1 + i eta); use_viscous adds the time-domain dampers.
    HarmonicStiffness harmonic(const Eigen::VectorXd& frequencies_hz, double loss_factor, bool use_viscous,
                               const ProgressCallback& progress = {}) const;
    // Top seat moved by `top_motion`, bottom fixed. Reactions: column 0 bottom, 1 top.
    SimulationOutput simulate(std::shared_ptr<const Excitation> top_motion, const SimulationOptions& options) const;

private:
    int n_;
    double rate_, active_mass_, seat_mass_, k_element_, m_node_, ratio_, solid_gap_, k_contact_, c_element_ = 0.0;
    Eigen::VectorXd z_;
    PartitionedSystem system_;
    std::vector<GapContact> contacts_;
};

}  // namespace coilspring
