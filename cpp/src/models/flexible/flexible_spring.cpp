#include "coilspring/models/flexible/flexible_spring.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "coilspring/spring/classical.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/modal/modal_stress.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Reduced (tied-space) DOF of every full node DOF that is not tied: -1 for seat nodes.
std::vector<int> untied_dof_map(const SolidModel& solid) {
    const SparseMatrix& T = solid.tie_transformation();
    std::vector<int> map(T.rows(), -1);
    for (int j = 0; j < solid.free_dof_count(); ++j)
        for (SparseMatrix::InnerIterator it(T, j); it; ++it) map[it.row()] = j;
    return map;
}

// The master columns of T^T A T (A over the node DOFs, both triangles stored) for the masters
// `kept` (indices 0..11, in that order): the free rows (ib, free DOFs x kept) and the master rows
// (bb). A T_m touches only the seat nodes' columns of A.
struct TiedBorder {
    SparseMatrix ib;
    Eigen::MatrixXd bb;
};

TiedBorder tied_border(const SolidModel& solid, const SparseMatrix& A, const std::vector<int>& kept) {
    const SparseMatrix& T = solid.tie_transformation();
    const int nf = solid.free_dof_count(), nb = static_cast<int>(kept.size());
    std::vector<Eigen::Triplet<double>> t;
    for (int k = 0; k < nb; ++k)
        for (SparseMatrix::InnerIterator it(T, nf + kept[k]); it; ++it) t.emplace_back(it.row(), k, it.value());
    SparseMatrix Tm(T.rows(), nb);
    Tm.setFromTriplets(t.begin(), t.end());
    const SparseMatrix ATm = A * Tm;
    const std::vector<int> free_index = untied_dof_map(solid);
    t.clear();
    for (int k = 0; k < nb; ++k)
        for (SparseMatrix::InnerIterator it(ATm, k); it; ++it)
            if (const int j = free_index[it.row()]; j >= 0) t.emplace_back(j, k, it.value());
    TiedBorder b;
    b.ib.resize(nf, nb);
    b.ib.setFromTriplets(t.begin(), t.end());
    b.bb = Eigen::MatrixXd(SparseMatrix(Tm.transpose() * ATm));
    return b;
}

// Two-domain split of the tied model's DOFs for the factorization of K_ii: the wire's
// cross-section at the vertex station nearest the middle of the free nodes (the cut of the solid
// model's own K_ff factor, solid_model.cpp). Elements on either side share only its nodes, so it
// separates exactly, as small as METIS's bisector and without its cost. Its nodes form the
// separator; the bottom master goes with side 0 and the top master with side 1 (each couples only
// to the nodes next to its seat). Empty (METIS then) when no station qualifies.
std::vector<int> cross_section_partition(const SolidModel& solid) {
    const SolidMesh& mesh = solid.mesh();
    const std::vector<double>& stations = mesh.stations;
    const int nf = solid.free_dof_count();
    const SparseMatrix& T = solid.tie_transformation();
    if (stations.size() < 3 || nf < 9) return {};
    std::vector<double> theta(nf);
    for (int j = 0; j < nf; ++j)
        for (SparseMatrix::InnerIterator it(T, j); it; ++it) theta[j] = mesh.theta(static_cast<int>(it.row() / 3));
    std::vector<double> sorted = theta;
    std::nth_element(sorted.begin(), sorted.begin() + nf / 2, sorted.end());
    const double middle = sorted[nf / 2];
    auto next = std::lower_bound(stations.begin() + 1, stations.end() - 1, middle);
    if (next != stations.begin() + 1 && middle - *(next - 1) < *next - middle) --next;
    const double cut = *next, tolerance = 1e-9 * (stations.back() - stations.front());
    std::vector<int> part(solid.reduced_dof_count());
    int on_cut = 0;
    for (int j = 0; j < nf; ++j) {
        part[j] = std::abs(theta[j] - cut) <= tolerance ? 2 : theta[j] < cut ? 0 : 1;
        on_cut += part[j] == 2;
    }
    for (int d : solid.bottom_master_dofs()) part[d] = 0;
    for (int d : solid.top_master_dofs()) part[d] = 1;
    return on_cut > 0 ? part : std::vector<int>{};
}

}  // namespace

FlexibleSpring::FlexibleSpring(const SolidModel& solid, const FlexibleOptions& o, const ProgressCallback& progress)
    : solid_(solid), extra_nodes_(o.extra_nodes), master_coordinate_(12, -1) {
    if (o.interface_master_dofs.empty()) {
        for (int j = 0; j < 12; ++j) kept_.push_back(j);
    } else {
        kept_ = o.interface_master_dofs;
    }
    std::vector<char> seen(12, 0);
    for (int j : kept_) {
        if (j < 0 || j > 11) throw InvalidParameter("interface_master_dofs", "indices must be in 0..11 (bottom ux..rz, top ux..rz), got " + std::to_string(j));
        if (seen[j]++) throw InvalidParameter("interface_master_dofs", "index " + std::to_string(j) + " given twice");
    }
    const std::vector<int> masters = solid.master_dofs();
    std::vector<int> boundary;
    for (std::size_t k = 0; k < kept_.size(); ++k) {
        master_coordinate_[kept_[k]] = static_cast<int>(k);
        boundary.push_back(masters[kept_[k]]);
    }
    if (!extra_nodes_.empty()) {
        const std::vector<int> map = untied_dof_map(solid);
        const int n_nodes = solid.mesh().node_count();
        for (int node : extra_nodes_) {
            if (node < 0 || node >= n_nodes) throw InvalidParameter("extra_nodes", "node " + std::to_string(node) + " outside [0, " + std::to_string(n_nodes) + ")");
            for (int c = 0; c < 3; ++c) {
                const int d = map[3 * node + c];
                if (d < 0) throw InvalidParameter("extra_nodes", "node " + std::to_string(node) + " belongs to a seat (its motion is the master's)");
                if (std::find(boundary.begin(), boundary.end(), d) != boundary.end())
                    throw InvalidParameter("extra_nodes", "node " + std::to_string(node) + " given twice");
                boundary.push_back(d);
            }
        }
    }
    CraigBamptonOptions cbo;
    cbo.max_frequency_hz = o.max_frequency_hz;
    cbo.mode_count = o.mode_count;
    if (o.max_frequency_hz > 0.0) {
        // First Lanczos request from the classical surge frequency: a coil spring has about
        // 1.5 constrained modes (expansion, twist, bending) per surge-frequency band, so that one
        // run usually reaches past the cutoff (docs/flexible.md).
        const double f1 = classical_figures(solid.spec()).surge_frequency;
        if (f1 > 0.0 && std::isfinite(f1))
            cbo.initial_mode_guess = static_cast<int>(std::ceil(1.6 * o.max_frequency_hz / f1)) + 4;
    }
    cbo.partition = cross_section_partition(solid);
    ProgressCallback sub;
    if (progress) sub = [&progress](double f, const std::string& s) { return progress(0.8 * f, s); };
    auto t0 = std::chrono::steady_clock::now();
    if (extra_nodes_.empty() && kept_.size() == 12) {
        // Interface = the 12 masters: the interior is the solid model's free block, which it holds
        // already (K_ff, M_ff); only the master columns are formed here.
        const TiedBorder k = tied_border(solid, solid.stiffness(), kept_), m = tied_border(solid, solid.mass(), kept_);
        std::vector<int> interior(solid.free_dof_count());
        for (int j = 0; j < solid.free_dof_count(); ++j) interior[j] = j;
        cb_ = craig_bampton_blocks(solid.free_stiffness(), solid.free_mass(), k.ib, m.ib, k.bb, m.bb, interior, boundary,
                                   solid.reduced_dof_count(), cbo, sub);
    } else {
        cb_ = craig_bampton(solid.reduced_stiffness(), solid.reduced_mass(), boundary, cbo, sub);
    }
    timings_.reduction_seconds = seconds_since(t0);
    if (o.stress_modes) {
        t0 = std::chrono::steady_clock::now();
        report_progress(progress, 0.8, "stress modes");
        stress_modes();
        timings_.stress_seconds = seconds_since(t0);
    }
    report_progress(progress, 1.0, "flexible model ready");
}

const Eigen::MatrixXd& FlexibleSpring::stress_modes() const {
    if (stress_modes_.size() == 0 && size() > 0) {
        std::vector<int> all(solid_.mesh().node_count());
        for (int i = 0; i < static_cast<int>(all.size()); ++i) all[i] = i;
        stress_modes_ = point_stress_modes(all);
    }
    return stress_modes_;
}

Eigen::MatrixXd FlexibleSpring::point_stress_modes(const std::vector<int>& nodes) const {
    const int n_nodes = solid_.mesh().node_count();
    for (int node : nodes)
        if (node < 0 || node >= n_nodes) throw InvalidParameter("nodes", "node " + std::to_string(node) + " outside [0, " + std::to_string(n_nodes) + ")");
    // (S T) Phi with S the stress operator of these nodes only: a few rows of S T, so the
    // product touches only the basis rows of the nodes' elements.
    const SparseMatrix ST = solid_.stress_operator(nodes) * solid_.tie_transformation();
    return coilspring::stress_modes(ST, cb_.basis);
}

int FlexibleSpring::master_coordinate(int j) const {
    if (j < 0 || j > 11) throw InvalidParameter("master_dof", "must be in 0..11");
    return master_coordinate_[j];
}

Eigen::MatrixXd FlexibleSpring::displacement_rows(const std::vector<int>& nodes) const {
    const SparseMatrix& T = solid_.tie_transformation();
    const int n_nodes = solid_.mesh().node_count();
    // Rows of T for those nodes, then times the basis.
    std::vector<Eigen::Triplet<double>> t;
    const SparseMatrix Tr = T;  // column-major; build the row selection by a selection matrix
    SparseMatrix P(3 * static_cast<int>(nodes.size()), T.rows());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
        if (nodes[k] < 0 || nodes[k] >= n_nodes) throw InvalidParameter("nodes", "node " + std::to_string(nodes[k]) + " outside [0, " + std::to_string(n_nodes) + ")");
        for (int c = 0; c < 3; ++c) t.emplace_back(3 * static_cast<int>(k) + c, 3 * nodes[k] + c, 1.0);
    }
    P.setFromTriplets(t.begin(), t.end());
    const SparseMatrix PT = P * Tr;
    return PT * cb_.basis;
}

Eigen::MatrixXd FlexibleSpring::displacement_basis() const { return sparse_times_dense(solid_.tie_transformation(), cb_.basis); }

std::vector<ModeEnergy> FlexibleSpring::mode_energies() const {
    const int n = solid_.mesh().node_count();
    const int nb = static_cast<int>(cb_.boundary_count());
    std::vector<ModeEnergy> out;
    for (Eigen::Index j = 0; j < cb_.mode_count(); ++j) {
        const Eigen::VectorXd u = solid_.tie_transformation() * cb_.basis.col(nb + j);
        const Eigen::MatrixXd t = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(u.data(), n, 3);
        out.push_back(solid_.classify(t));
    }
    return out;
}

StaticComparison compare_static(const SolidModel& solid, const FlexibleSpring& flex) {
    const int ux = flex.master_coordinate(6), uz = flex.master_coordinate(8);
    if (ux < 0 || uz < 0) throw InvalidParameter("interface_master_dofs", "the static check needs top ux and uz as interface DOFs");
    for (int j = 0; j < 12; ++j)
        if (flex.master_coordinate(j) < 0)
            throw InvalidParameter("interface_master_dofs", "the static check needs all 12 master DOFs as interface DOFs");
    if (flex.interface_count() != 12) throw InvalidParameter("extra_nodes", "the static check needs no extra interface nodes");
    const StaticStiffness k = solid.static_stiffness();
    StaticComparison c;
    c.full_axial = k.axial;
    c.full_lateral = k.lateral;
    c.reduced_axial = flex.stiffness()(uz, uz);
    c.reduced_lateral = flex.stiffness()(ux, ux);
    return c;
}

FullHarmonic full_order_harmonic(const SolidModel& solid, double eta, const Eigen::VectorXd& f,
                                 const std::vector<int>& nodes, const ProgressCallback& progress) {
    const std::vector<int> masters = solid.master_dofs();
    HarmonicDrive d{masters, masters[8], masters[2]};
    FullHarmonic out;
    out.response = harmonic_full(solid.reduced_mass(), solid.reduced_stiffness(), eta, d, f, progress);
    if (!nodes.empty()) {
        const SparseMatrix ST = solid.stress_operator(nodes) * solid.tie_transformation();
        out.stress = ST.cast<std::complex<double>>() * out.response.states;
    }
    return out;
}

FrequencyComparison compare_frequencies(const SolidModel& solid, const FlexibleSpring& flex, const std::vector<int>& held,
                                        double fmax, const ProgressCallback& progress) {
    if (!(fmax > 0.0) || !std::isfinite(fmax)) throw InvalidParameter("max_frequency_hz", "must be finite and > 0");
    std::vector<char> is_held(12, 0);
    for (int j : held) {
        if (j < 0 || j > 11) throw InvalidParameter("held", "master DOF indices must be in 0..11");
        if (flex.master_coordinate(j) < 0) throw InvalidParameter("held", "master DOF " + std::to_string(j) + " is not an interface DOF of the reduced model");
        is_held[j] = 1;
    }
    // Full: the tied model without the held master DOFs.
    const int nr = solid.reduced_dof_count();
    const std::vector<int> masters = solid.master_dofs();
    std::vector<int> keep_map(nr, -1);
    int nk = 0;
    for (int d = 0; d < nr; ++d) {
        bool h = false;
        for (int j = 0; j < 12; ++j)
            if (is_held[j] && masters[j] == d) h = true;
        if (!h) keep_map[d] = nk++;
    }
    auto sub = [&](const SparseMatrix& A) {
        std::vector<Eigen::Triplet<double>> t;
        for (int c = 0; c < A.outerSize(); ++c)
            for (SparseMatrix::InnerIterator it(A, c); it; ++it)
                if (keep_map[it.row()] >= 0 && keep_map[c] >= 0) t.emplace_back(keep_map[it.row()], keep_map[c], it.value());
        SparseMatrix B(nk, nk);
        B.setFromTriplets(t.begin(), t.end());
        return B;
    };
    EigenRequest r;
    r.max_frequency_hz = fmax;
    EigenSolution full = solve_eigen(sub(solid.reduced_stiffness()), sub(solid.reduced_mass()), r, progress);
    // Reduced: every coordinate except the held ones.
    std::vector<int> free;
    std::vector<char> coord_held(flex.size(), 0);
    for (int j = 0; j < 12; ++j)
        if (is_held[j]) coord_held[flex.master_coordinate(j)] = 1;
    for (int c = 0; c < flex.size(); ++c)
        if (!coord_held[c]) free.push_back(c);
    const ModalTransform red = diagonalise(flex.mass(), flex.stiffness(), free);
    FrequencyComparison out;
    int nred = 0;
    while (nred < red.frequencies_hz.size() && red.frequencies_hz(nred) <= fmax) ++nred;
    const int n = std::min<int>(nred, static_cast<int>(full.frequencies_hz.size()));
    out.full_hz = full.frequencies_hz.head(n);
    out.reduced_hz = red.frequencies_hz.head(n);
    return out;
}

}  // namespace coilspring
