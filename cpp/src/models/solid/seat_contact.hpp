#pragma once
// Contact seats of the preloaded solid spring (private to the solid model's preload files): two
// rigid plates, z = 0 on the bottom master and z = H0 on the top master, node-to-plane unilateral
// contact with an active set (PreloadRequest, solid_model.hpp). The contact state is expressed as
// component ties (solid_assembly.hpp) and an offset that puts the closed nodes on their plates:
// u_full = T u_r + offset.
#include <Eigen/Core>
#include <vector>

#include "coilspring/models/solid/solid_assembly.hpp"
#include "coilspring/models/solid/solid_model.hpp"

namespace coilspring {

class SeatContact {
public:
    // Candidates: the nodes within one wire diameter of a plate in the free state.
    SeatContact(const SolidMesh& mesh, const SpringSpec& spec, const PreloadRequest& request);

    // Closes, on each plate, the `count` candidates nearest to it and every one whose free-state
    // gap is at most `gap` (a first guess of the contact state).
    void close_nearest(double gap, int count);
    // The constraints of the current contact state; lever arms from the current configuration
    // (node positions mesh + u_full, the top plate at H0 + top_uz).
    TieTransformation tie(const Eigen::VectorXd& u_full, double top_uz) const;
    Eigen::VectorXd offset() const;
    // One active-set update at an equilibrium state (top plate at top_uz): closes the open nodes
    // below their plate by more than the gap tolerance, opens (half of them, the most tensile first,
    // a plate keeping two closed nodes) those whose contact force pulls by more than force_tolerance.
    // Returns whether anything changed.
    bool update(const Eigen::VectorXd& u_full, const Eigen::VectorXd& internal_force, double top_uz,
                double force_tolerance);

    // Report: closed nodes and their compressive normal forces per plate, the largest penetration.
    void summarise(const Eigen::VectorXd& u_full, const Eigen::VectorXd& internal_force, double top_uz,
                   PreloadResult& out) const;
    int closed_count(int plate) const;
    // The normal force of the most tensile closed node [N] (< 0: it pulls; +inf if none is closed).
    double least_closed_force(const Eigen::VectorXd& internal_force) const;
    // The largest penetration of an open node below its plate [m] (0 if none).
    double max_penetration(const Eigen::VectorXd& u_full, double top_uz) const;

    struct Candidate {
        int node = -1;
        int plate = 0;           // 0 bottom, 1 top
        bool closed = false;
        Eigen::Vector2d anchor{0, 0};  // sticking: (ux, uy) where the node touched down
    };
    // The contact state, kept to go back to when a load step is cut back.
    const std::vector<Candidate>& state() const { return candidates_; }
    void restore(const std::vector<Candidate>& state) { candidates_ = state; }

private:
    double gap(const Candidate& c, const Eigen::VectorXd& u_full, double top_uz) const;       // >= 0 open
    double normal_force(const Candidate& c, const Eigen::VectorXd& internal_force) const;  // > 0 pressing

    const SolidMesh& mesh_;
    double height_ = 0.0, gap_tolerance_ = 0.0;
    bool sticking_ = true;
    std::vector<Candidate> candidates_;
    int pin_a_ = -1, pin_b_ = -1;  // frictionless: tip-face nodes holding (x, y) and y
};

}  // namespace coilspring
