#pragma once
// The modal form of a piecewise-linear PartitionedSystem for the exact integrator: one
// ContactState per set of closed contacts (its eigenbasis, modal forcing, reactions and gaps),
// and the exact step propagators over a given step length. docs/chain.md, "Integration: exact".
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <complex>
#include <map>
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"
#include "dynamics/reachable_subspace.hpp"

namespace coilspring::detail {

constexpr int kDegree = 5;               // interpolation degree of the drive signals per step
constexpr int kNodes = kDegree + 1;

// A drive signal that forces the free DOFs: order 0, 1, 2 = s_d, s_d', s_d''.
struct Signal {
    int drive = 0, order = 0;
    double tolerance = 0.0;      // allowed interpolation error
    Eigen::VectorXd force;       // on the free DOFs per unit signal, contacts excluded
};

// Exact propagation over one step length h for one contact set.
struct StepWeights {
    Eigen::VectorXcd decay;      // e^{lambda h}
    Eigen::MatrixXcd forcing;    // kept x (kNodes x signals): h i! phi_{i+1}(lambda h) G_j,sig
    Eigen::VectorXcd constant;   // h phi_1(lambda h) g0_j
};

// Exact propagation over one step length H when every drive is a cubic over the step given by
// its Hermite end data (HermiteStepper): the StepWeights' forcing contracted once with the
// cubic's monomial coefficients, so that a step costs K x 4 per drive instead of K x 6 per signal.
struct CubicWeights {
    Eigen::VectorXcd decay;      // e^{lambda H}
    Eigen::MatrixXcd data;       // kept x (4 drives): column 4d + k for x0, v0, x1, v1 of drive d
    Eigen::VectorXcd constant;
};

// The modal form of the system for one set of closed contacts.
struct ContactState {
    Eigen::VectorXcd lambda;                 // kept modes (one of each conjugate pair)
    Eigen::MatrixXcd Vq, Vv;                 // n x kept, weighted: q = Re(Vq z), v = Re(Vv z)
    Eigen::MatrixXcd Vinv;                   // kept x 2n: z = Vinv [q; v]
    Eigen::MatrixXcd G;                      // kept x signals
    Eigen::VectorXcd g0;                     // kept: constant forcing
    Eigen::MatrixXd Rz_reals;                // 2 kept x m: the reactions from the modes, Rz_reals^T z on interleaved (re, im) z
    Eigen::MatrixXd Ru;                      // m x 3 drives: from s_d, s_d', s_d''
    Eigen::VectorXd R0;                      // m: constant
    // 2 contacts x 2 kept: gap (row 2c) and its rate (2c + 1) from the free DOFs, acting on z as
    // interleaved (re, im) reals: Re(G z) = Re G Re z - Im G Im z.
    Eigen::MatrixXd gaps;
    // 2n x 2 kept: the state [q; v] = Re([Vq; Vv] z) as a real product on interleaved (re, im) z.
    Eigen::MatrixXd state_reals;
    double omega_max = 0.0;                  // largest |lambda| [rad/s]
    std::map<int, StepWeights> grid_steps;   // by substeps per output interval
    double cubic_h = 0.0;                    // the caller's step the cubic weights are for
    std::map<int, CubicWeights> cubic_steps; // by substeps per caller's step
    // For the gap bounds of unresolved steps (ExactIntegrator::step_clear, free intervals, the
    // blocks' watched contacts): |a_c . Vq_j| per contact and mode, 1 / lambda, |lambda|^4;
    // filled on first use (ExactIntegrator::prepare_bounds).
    Eigen::MatrixXd gap_abs;
    Eigen::MatrixXd G_abs;                   // |G|: the free intervals' forcing bound
    Eigen::VectorXcd inv_lambda;
    Eigen::VectorXd lambda4;                 // |lambda|^4
    Eigen::VectorXd lambda_abs;              // |lambda|
    std::vector<Eigen::Index> static_modes;  // the modes with lambda = 0
    // The free steps' bound (free_steps.cpp), for caller's steps of length free_h: contact c's
    // gap with every mode at its quasi-static point z = -f / lambda is static_gap0(c) plus a
    // linear function of the drives (free_signal_map), both signed to the contact's side in this
    // state; |gap0| + |static_gap0| for the round-off margin, 1 / |lambda|. Filled on first use
    // (ExactIntegrator::prepare_free_steps).
    double free_h = 0.0;
    Eigen::MatrixXd free_signal_map, free_abs_map;
    Eigen::VectorXd static_gap0, static_gap0_abs, inv_lambda_abs;
    std::vector<char> unforced;              // unforced_modes(*this, unforced_tolerance), made on first use
    double unforced_tolerance = -1.0;
    bool stable = false;                     // every Re lambda <= 0
    Eigen::Index states = 0;                 // dimension of the subspace the modes span (2n: all)
};

// The modes of cs that no drive signal and no constant force reaches: every |G_j,s| at most
// `tolerance` times the largest |G_k,s| of its signal, and |g0_j| at most `tolerance` times
// max |g0|. Started at rest, such a mode stays at rest while the state holds (identical springs
// in parallel: their differences are not excited). Returns one flag per kept mode.
std::vector<char> unforced_modes(const ContactState& cs, double tolerance);
// cs restricted to the kept modes in `keep` (ascending indices): the same system on the
// invariant subspace of those modes. Its step weights and bound data are made afresh.
ContactState restricted(const ContactState& cs, const std::vector<Eigen::Index>& keep);

// What every contact state is built from: the system, its drives and contacts, and the drive
// signals that force the free DOFs (with their interpolation tolerances for rtol).
class ModalSystem {
public:
    ModalSystem(const PartitionedSystem& system, const std::vector<Drive>& drives,
                const std::vector<GapContact>& contacts, double rtol);
    // The modal form with the contacts in `active` closed. Throws NotDiagonalizable when the
    // state matrix has no well-conditioned eigenbasis. With a `start` state [q; v], the modes
    // may be those of the subspace that the forcing and that start reach (the modes left out
    // stay at rest; ContactState::states < 2n): such a state is only valid for that start.
    ContactState build(const std::vector<char>& active, const Eigen::VectorXd* start = nullptr) const;
    // Exact propagation of every kept mode over a step of length h.
    StepWeights weights(const ContactState& cs, double h) const;
    // The same for cubic drives given by their Hermite end data over a step of length h.
    CubicWeights cubic_weights(const ContactState& cs, double h) const;
    const std::vector<Signal>& signals() const { return signals_; }
    const Eigen::MatrixXd& prescribed_gap_shapes() const { return ap_shape_; }  // contacts x drives

private:
    void make_signals(double rtol);
    // Rows of V^-1 for eigenvectors V (2n x kept) of a system with C symmetric.
    Eigen::MatrixXcd l1_orthogonal_rows(const Eigen::MatrixXcd& V) const;
    // The same from V's displacement rows X and velocity rows Y as real and imaginary parts.
    Eigen::MatrixXcd l1_orthogonal_rows(const Eigen::MatrixXd& X_re, const Eigen::MatrixXd& X_im, const Eigen::MatrixXd& Y_re,
                                        const Eigen::MatrixXd& Y_im) const;
    // A contact state's kept modes (one of each conjugate pair, weight 2, and every real mode,
    // weight 1): eigenvalues, eigenvectors V (2n x kept) of the state matrix itself, the rows of
    // V^-1 that propagate them, and the dimension of the subspace they span.
    struct Modes {
        Eigen::VectorXcd lambda;
        Eigen::MatrixXcd V, Vinv;
        std::vector<double> weight;
        Eigen::Index states = 0;
    };
    // From the undamped modes (underdamped_modes.hpp): false where that path does not apply,
    // does not converge, or its basis fails V^-1 V = I.
    bool undamped_path(const std::vector<char>& active, Modes& modes) const;
    // By Eigen's EigenSolver on H: the state matrix balanced by diag(w I, I), or its restriction
    // to the reachable subspace `reach` (then Q^T D A D^-1 Q).
    void dense_path(const Eigen::MatrixXd& H, const ReachableSubspace* reach, double w, Modes& modes) const;

    const PartitionedSystem& sys_;
    const std::vector<Drive>& drives_;
    const std::vector<GapContact>& contacts_;
    const Eigen::Index n_, m_;
    const int nd_, nc_;
    Eigen::LLT<Eigen::MatrixXd> mass_;
    bool symmetric_damping_ = false;         // C = C^T: V^-1 from L1-orthogonality (build())
    bool symmetric_ = false;                 // K and C symmetric: the undamped-mode path may apply
    Eigen::MatrixXd K_tilde_, C_tilde_;      // with symmetric_: L^-1 K L^-T, L^-1 C L^-T (M = L L^T)
    Eigen::MatrixXd contact_tilde_;          // with symmetric_: L^-1 a_c per contact (columns)
    Eigen::MatrixXd inverse_LT_;             // with symmetric_: L^-T (x = L^-T x~)
    Eigen::MatrixXd ap_shape_;               // contacts x drives: a_prescribed . shape_d
    Eigen::MatrixXd contact_rows_;           // contacts x free DOFs: a_free^T (the gaps' free part)
    // Made once for every contact state (build()): M^-1 C, M^-1 K, M^-1 a_c (columns), M^-1 of
    // each signal's force (columns), M_pf M^-1 a_c, and the reactions without closed contacts:
    // Rq_base = K_pf - M_pf M^-1 K, Rv = C_pf - M_pf M^-1 C, Ru_base (m x 3 drives).
    Eigen::MatrixXd minv_C_, minv_K_, minv_contact_, minv_signal_, mpf_minv_contact_;
    Eigen::MatrixXd Rq_base_, Rv_, Ru_base_;
    std::vector<Signal> signals_;
};

}  // namespace coilspring::detail
