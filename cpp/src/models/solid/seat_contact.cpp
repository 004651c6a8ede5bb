#include "seat_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
// A plate keeps at least two closed nodes: with one, the spring could turn about it.
constexpr int kKeep = 2;
}  // namespace

SeatContact::SeatContact(const SolidMesh& mesh, const SpringSpec& spec, const PreloadRequest& request)
    : mesh_(mesh), height_(spec.free_height), gap_tolerance_(request.gap_tolerance * spec.wire_diameter),
      sticking_(request.friction == PreloadRequest::Friction::sticking) {
    const double reach = spec.wire_diameter;
    for (int i = 0; i < mesh.node_count(); ++i) {
        const double z = mesh.nodes(i, 2);
        if (z < reach) candidates_.push_back(Candidate{i, 0});
        else if (height_ - z < reach) candidates_.push_back(Candidate{i, 1});
    }
    if (sticking_) return;
    // Frictionless plates leave the spring free to slide and turn in their plane: hold it at
    // the lower wire tip, the face at the first station, by the x and y of its innermost node
    // and the y of its outermost one (the face lies along x there, so the pair fixes the turn).
    // Three restraints for three rigid motions: in equilibrium they carry no force, since the
    // plates' forces are all normal (checked in the tests).
    const double tip = mesh.stations.front(), tolerance = 1e-9 * (mesh.stations.back() - tip);
    for (int i = 0; i < mesh.node_count(); ++i) {
        if (std::abs(mesh.theta(i) - tip) > tolerance) continue;
        if (pin_a_ < 0 || mesh.nodes(i, 0) < mesh.nodes(pin_a_, 0)) pin_a_ = i;
        if (pin_b_ < 0 || mesh.nodes(i, 0) > mesh.nodes(pin_b_, 0)) pin_b_ = i;
    }
    if (pin_a_ < 0 || pin_a_ == pin_b_) throw SolverError("contact seats: the wire's tip face has no two nodes to hold");
}

void SeatContact::close_nearest(double gap, int count) {
    for (int plate = 0; plate < 2; ++plate) {
        std::vector<std::pair<double, Candidate*>> order;
        for (Candidate& c : candidates_) {
            if (c.plate != plate) continue;
            const double z = mesh_.nodes(c.node, 2);
            order.emplace_back(plate == 0 ? z : height_ - z, &c);
        }
        std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        for (size_t k = 0; k < order.size(); ++k)
            if (static_cast<int>(k) < count || order[k].first <= gap) order[k].second->closed = true;
    }
}

double SeatContact::gap(const Candidate& c, const Eigen::VectorXd& u, double top_uz) const {
    const double z = mesh_.nodes(c.node, 2) + u(3 * c.node + 2);
    return c.plate == 0 ? z : height_ + top_uz - z;
}

double SeatContact::normal_force(const Candidate& c, const Eigen::VectorXd& f) const {
    // In equilibrium a held DOF's internal force is the force its plate applies to the node.
    return c.plate == 0 ? f(3 * c.node + 2) : -f(3 * c.node + 2);
}

TieTransformation SeatContact::tie(const Eigen::VectorXd& u, double top_uz) const {
    const Eigen::MatrixXd positions =
        mesh_.nodes + Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(u.data(), mesh_.node_count(), 3);
    std::vector<ComponentTie> ties;
    for (const Candidate& c : candidates_)
        if (c.closed) ties.push_back(ComponentTie{c.node, sticking_ ? 7u : 4u, c.plate});
    if (!sticking_) {
        ties.push_back(ComponentTie{pin_a_, 3u, 0});
        ties.push_back(ComponentTie{pin_b_, 2u, 0});
    }
    return component_tie_transformation(positions, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, height_ + top_uz)}, ties);
}

Eigen::VectorXd SeatContact::offset() const {
    Eigen::VectorXd off = Eigen::VectorXd::Zero(3 * mesh_.node_count());
    for (const Candidate& c : candidates_) {
        if (!c.closed) continue;
        // u_z = (plate's u_z) + offset puts the node on its plate: z + u_z = plate height.
        off(3 * c.node + 2) = (c.plate == 0 ? 0.0 : height_) - mesh_.nodes(c.node, 2);
        if (sticking_) off.segment<2>(3 * c.node) = c.anchor;  // the plates do not move sideways
    }
    return off;
}

bool SeatContact::update(const Eigen::VectorXd& u, const Eigen::VectorXd& f, double top_uz, double force_tolerance) {
    bool changed = false;
    for (Candidate& c : candidates_)
        if (!c.closed && gap(c, u, top_uz) < -gap_tolerance_) {
            c.closed = true;
            c.anchor = u.segment<2>(3 * c.node);
            changed = true;
        }
    if (changed) return true;  // close first: a penetrating state's forces are not the contact's
    for (int plate = 0; plate < 2; ++plate) {
        std::vector<std::pair<double, Candidate*>> pulling;
        int closed = 0;
        for (Candidate& c : candidates_) {
            if (!c.closed || c.plate != plate) continue;
            ++closed;
            const double fn = normal_force(c, f);
            if (fn < -force_tolerance) pulling.emplace_back(fn, &c);
        }
        std::sort(pulling.begin(), pulling.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        const size_t open = std::min((pulling.size() + 1) / 2, static_cast<size_t>(std::max(0, closed - kKeep)));
        for (size_t k = 0; k < open; ++k) pulling[k].second->closed = false, changed = true;
    }
    return changed;
}

int SeatContact::closed_count(int plate) const {
    return static_cast<int>(std::count_if(candidates_.begin(), candidates_.end(),
                                          [&](const Candidate& c) { return c.closed && c.plate == plate; }));
}

double SeatContact::least_closed_force(const Eigen::VectorXd& f) const {
    double least = std::numeric_limits<double>::infinity();
    for (const Candidate& c : candidates_)
        if (c.closed) least = std::min(least, normal_force(c, f));
    return least;
}

double SeatContact::max_penetration(const Eigen::VectorXd& u, double top_uz) const {
    double deepest = 0.0;
    for (const Candidate& c : candidates_)
        if (!c.closed) deepest = std::max(deepest, -gap(c, u, top_uz));
    return deepest;
}

void SeatContact::summarise(const Eigen::VectorXd& u, const Eigen::VectorXd& f, double top_uz, PreloadResult& out) const {
    out.contact_seats = true;
    out.bottom_contact.clear(), out.top_contact.clear();
    out.bottom_contact_force.clear(), out.top_contact_force.clear();
    out.max_penetration = max_penetration(u, top_uz);
    for (const Candidate& c : candidates_) {
        if (!c.closed) continue;
        (c.plate == 0 ? out.bottom_contact : out.top_contact).push_back(c.node);
        (c.plate == 0 ? out.bottom_contact_force : out.top_contact_force).push_back(normal_force(c, f));
    }
}

}  // namespace coilspring
