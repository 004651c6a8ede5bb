#pragma once
// Model 1 of the physics notes: N masses on the spring axis joined by N-1 spring-damper
// elements, k_i = (N-1) K_s, m_i = M_s / N, the end masses riding with the seats, and
// optional coil-contact (penalty) elements between neighbours. Axial motion only.
//
// As a PartitionedSystem: free DOFs = masses 1..N-2, prescribed DOFs = (bottom seat, top
// seat) = (mass 0, mass N-1). docs/chain.md gives the choices (rate, mass, damping, contact).
#include <Eigen/Core>
#include <memory>
#include <string>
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
    // Gap of each of the N-1 contact elements in the free state [m] (before z_tol); empty = the
    // uniform solid spacing travel_to_solid / (N-1). Unequal gaps close one after the other.
    std::vector<double> element_gaps;
};

// A static state under the installed compression (top seat moved by -displacement, bottom
// fixed), with the contact elements' gaps closing (docs/chain.md, "Preload").
struct ChainPreload {
    double displacement = 0.0;      // compression of the top seat [m]
    double force = 0.0;             // compressive seat force [N]
    double tangent_stiffness = 0.0; // d force / d displacement at the state [N/m]
    Eigen::VectorXd q;              // free-mass displacements [m]
    std::vector<int> closed;        // contact elements closed at the state (ascending)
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
    double solid_gap() const { return solid_gap_; }          // uniform solid gap per element [m]
    const Eigen::VectorXd& gaps() const { return gaps_; }    // gap0 of each contact element [m]
    double contact_stiffness() const { return k_contact_; }
    const Eigen::VectorXd& positions() const { return z_; }  // mass positions on the axis, free state [m]

    const PartitionedSystem& system() const { return system_; }
    const std::vector<GapContact>& contacts() const { return contacts_; }

    double static_stiffness() const;

    // Static state under a compression (kind "displacement", m) or a compressive force
    // ("force", N) with every contact element (whether or not `contact` is on for dynamics).
    ChainPreload static_state(const std::string& kind, double value) const;
    // Installs that state: closed contacts become springs k_N in K (all blocks), the open ones
    // keep their remaining gap (only with `contact`), the modal damping is rebuilt on the new
    // constrained modes. Every verb then works on increments about the installed state. Once.
    const ChainPreload& apply_preload(const std::string& kind, double value);
    bool preloaded() const { return preloaded_; }
    const ChainPreload& preload() const { return preload_; }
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
    PartitionedSystem unloaded_;            // the system before apply_preload (statics)
    std::vector<GapContact> gap_elements_;  // every contact element (statics under preload)
    Eigen::VectorXd gaps_;
    bool contact_ = false, modal_damping_ = true, preloaded_ = false;
    ChainPreload preload_;
    void build_damping();
    double free_height_ = 0.0;
    double seat_force(const Eigen::VectorXd& q, const Eigen::VectorXd& x_p, const std::vector<char>& closed) const;
};

}  // namespace coilspring
