#include "coilspring/linalg/block_lanczos.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "linalg/blas_products.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

// A direction of a new block whose M-norm is below this fraction of the block's raw M-norm
// (before orthogonalisation) is taken as dependent on the basis.
constexpr double kDependent = 1e-12;
// SVQB divides by the square root of the Gram matrix's eigenvalues; when that amplifies a
// direction (relative to the block's norm before the second Gram-Schmidt pass) by more than
// this, the rounding left along the basis (~ eps per unit) is amplified too, so the block is
// orthogonalised once more.
constexpr double kAmplification = 100.0;

Eigen::MatrixXd random_block(std::mt19937_64& rng, int n, int b) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd R(n, b);
    for (Eigen::Index k = 0; k < R.size(); ++k) R.data()[k] = u(rng);
    return R;
}

Eigen::MatrixXd symmetric_part(const Eigen::MatrixXd& G) { return 0.5 * (G + G.transpose()); }

Eigen::RowVectorXd column_products(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
    return blas::at_b(A, B).diagonal().transpose();
}

void validate(int n, const BlockLanczosRequest& r) {
    if (n < 1) throw InvalidParameter("n", "must be >= 1");
    if (!std::isfinite(r.sigma)) throw InvalidParameter("sigma", "must be finite");
    if (r.count < 0 || r.count > n) throw InvalidParameter("count", "must be in [0, " + std::to_string(n) + "]");
    if (!(r.max_eigenvalue >= 0.0) || !std::isfinite(r.max_eigenvalue))
        throw InvalidParameter("max_eigenvalue", "must be finite and >= 0");
    if (r.count == 0 && r.max_eigenvalue == 0.0)
        throw InvalidParameter("count, max_eigenvalue", "give a count > 0 or a maximum eigenvalue > 0");
    if (r.block_size < 1) throw InvalidParameter("block_size", "must be >= 1");
    if (r.max_basis < 0) throw InvalidParameter("max_basis", "must be >= 0 (0: automatic)");
    if (!(r.tolerance > 0.0 && r.tolerance < 1e-2)) throw InvalidParameter("tolerance", "must be in (0, 1e-2)");
}

// The growing M-orthonormal basis V, M V and the projected matrix H = V^T M A V.
class KrylovBasis {
public:
    KrylovBasis(int n, int capacity) : n_(n) { reserve(capacity); }

    int size() const { return m_; }
    auto V() const { return V_.leftCols(m_); }
    auto MV() const { return MV_.leftCols(m_); }
    Eigen::MatrixXd& H() { return H_; }

    void reserve(int capacity) {
        capacity = std::min(capacity, n_);
        if (capacity <= V_.cols()) return;
        // Columns never written are never touched, so a generous capacity costs no memory.
        V_.conservativeResize(n_, capacity);
        MV_.conservativeResize(n_, capacity);
        const Eigen::Index old = H_.cols();
        H_.conservativeResize(capacity, capacity);
        H_.rightCols(capacity - old).setZero();
        H_.bottomRows(capacity - old).setZero();
    }

    // W -= V (M V)^T W; returns the coefficients (V^T M W).
    Eigen::MatrixXd project_out(Eigen::MatrixXd& W) const {
        if (m_ == 0) return Eigen::MatrixXd::Zero(0, W.cols());
        Eigen::MatrixXd C = blas::at_b(MV(), W);
        blas::subtract_a_b(W, V(), C);
        return C;
    }

    void append(const Eigen::MatrixXd& Vn, const Eigen::MatrixXd& MVn) {
        reserve(m_ + static_cast<int>(Vn.cols()));
        V_.middleCols(m_, Vn.cols()) = Vn;
        MV_.middleCols(m_, Vn.cols()) = MVn;
        m_ += static_cast<int>(Vn.cols());
    }

private:
    int n_;
    int m_ = 0;
    Eigen::MatrixXd V_, MV_, H_;
};

}  // namespace

BlockLanczosResult block_shift_invert_lanczos(const BlockMap& solve, const BlockMap& mass, int n,
                                              const BlockLanczosRequest& r, const ProgressCallback& progress) {
    validate(n, r);
    const blas::OneThreadPool one_pool;
    BlockLanczosResult out;
    const int b = std::min(r.block_size, n);
    auto basis_limit = [&](int wanted) {
        if (r.max_basis > 0) return std::min(n, r.max_basis);
        return std::min(n, std::max(4 * wanted + 10 * b, 16 * b));
    };
    int wanted_guess = r.count > 0 ? r.count : 12;
    KrylovBasis basis(n, basis_limit(wanted_guess));
    std::mt19937_64 rng(r.seed);

    // Adds `width` M-orthonormal columns made from Y (already orthogonalised twice against the
    // basis) and MY = M Y. raw_sq / pass1_sq: squared M-norms of Y's columns before any
    // orthogonalisation / before the second pass.
    auto extend = [&](const Eigen::MatrixXd& Y, const Eigen::MatrixXd& MY, double raw_sq, double pass1_sq,
                      int width) {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(symmetric_part(blas::at_b(Y, MY)));
        const Eigen::VectorXd& lambda = es.eigenvalues();  // ascending
        const int c = static_cast<int>(Y.cols());
        int independent = 0;
        for (int i = 0; i < c; ++i)
            if (lambda(i) > kDependent * kDependent * raw_sq) ++independent;
        const int kept = std::min(width, independent);
        const Eigen::MatrixXd S =
            es.eigenvectors().rightCols(kept) * lambda.tail(kept).cwiseSqrt().cwiseInverse().asDiagonal();
        const double amplification =
            kept > 0 ? std::sqrt(pass1_sq / lambda(c - kept)) : std::numeric_limits<double>::infinity();
        if (kept == width && amplification <= kAmplification) {
            basis.append(blas::a_b(Y, S), blas::a_b(MY, S));
            return;
        }
        // Second orthogonalisation (CGS2 + SVQB) with an explicit M product; dependent
        // directions are replaced by random vectors.
        Eigen::MatrixXd Z(n, width);
        Z.leftCols(kept) = blas::a_b(Y, S);
        if (kept < width) Z.rightCols(width - kept) = random_block(rng, n, width - kept);
        out.replaced_directions += width - kept;
        basis.project_out(Z);
        basis.project_out(Z);
        const Eigen::MatrixXd MZ = mass(Z);
        const Eigen::MatrixXd G = symmetric_part(blas::at_b(Z, MZ));
        const Eigen::VectorXd d = G.diagonal().cwiseMax(std::numeric_limits<double>::min()).cwiseSqrt().cwiseInverse();
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es2(d.asDiagonal() * G * d.asDiagonal());
        if (!(es2.eigenvalues()(0) > 1e-14))
            throw SolverError("block Lanczos: could not extend the basis beyond " + std::to_string(basis.size()) +
                              " vectors (new block dependent on it)");
        const Eigen::MatrixXd S2 =
            d.asDiagonal() * es2.eigenvectors() * es2.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal();
        basis.append(blas::a_b(Z, S2), blas::a_b(MZ, S2));
    };

    // Start directions so far: the random start block and every random vector added later.
    // In exact arithmetic a block Krylov space holds at most that many vectors of any eigenspace.
    auto start_directions = [&] { return b + out.replaced_directions; };
    {  // Random start block. (A start block of rigid-body fields, whose images are static
       // deflections, did not save a single block for 20 modes of the solid spring.)
        const Eigen::MatrixXd Y = random_block(rng, n, b);
        const Eigen::MatrixXd MY = mass(Y);
        const double sq = column_products(Y, MY).maxCoeff();
        extend(Y, MY, sq, sq, b);
    }

    int newest = 0, width = b;  // the newest block: basis columns [newest, newest + width)
    int block_width = b;        // grows by b whenever a random block is added (see below)
    for (;;) {
        const int m = basis.size();
        report_progress(progress, std::min(1.0, double(m) / basis_limit(wanted_guess)), "block Lanczos iterations");
        Eigen::MatrixXd W = solve(basis.MV().middleCols(newest, width));  // A V_j = (K - sigma M)^-1 M V_j
        out.operator_applications += width;
        out.block_solves++;

        // Column block of H, explicitly: H(0:m, j) = V^T M A V_j; mirrored into row block j.
        const Eigen::MatrixXd C1 = basis.project_out(W);
        Eigen::MatrixXd& H = basis.H();
        H.block(0, newest, m, width) = C1;
        H.block(newest, 0, width, newest) = C1.topRows(newest).transpose();
        H.block(newest, newest, width, width) = symmetric_part(C1.bottomRows(width));
        const Eigen::MatrixXd C2 = basis.project_out(W);
        const Eigen::MatrixXd MW = mass(W);
        const Eigen::MatrixXd G = symmetric_part(blas::at_b(W, MW));  // Gram of the residual block

        // Rayleigh-Ritz on H; pairs ordered by |theta|, i.e. nearest sigma first.
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(m, m));
        if (es.info() != Eigen::Success) throw SolverError("block Lanczos: eigen-decomposition of the projected matrix failed");
        const Eigen::VectorXd& theta = es.eigenvalues();
        std::vector<int> order(m);
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int x, int y) { return std::abs(theta(x)) > std::abs(theta(y)); });
        auto lambda_of = [&](int i) {
            return theta(i) != 0.0 ? r.sigma + 1.0 / theta(i) : std::numeric_limits<double>::infinity();
        };
        int wanted = r.count;
        if (r.max_eigenvalue > 0.0) {
            int below = 0;
            while (below < m && lambda_of(order[below]) <= r.max_eigenvalue) ++below;
            wanted = below + 1;
            if (r.count > 0) wanted = std::min(wanted, r.count);
        }
        if (m == n) wanted = std::min(wanted, m);  // the basis spans everything: exact
        wanted_guess = std::max(wanted_guess, wanted);
        Eigen::VectorXd estimate(std::min(wanted, m));
        for (int i = 0; i < estimate.size(); ++i) {
            const Eigen::VectorXd z = es.eigenvectors().col(order[i]).segment(newest, width);
            estimate(i) = std::sqrt(std::max(0.0, z.dot(G * z))) / std::abs(theta(order[i]));
        }
        bool converged = m == n || (wanted <= m && (estimate.array() <= r.tolerance).all());
        // A cluster of (numerically) equal wanted Ritz values as large as the number of start
        // directions may be an eigenvalue of higher multiplicity whose other copies this Krylov
        // space cannot contain: add a random block and go on until a cluster stays smaller.
        bool add_random = false;
        if (converged && m < n) {
            int cluster = 0;
            for (int i = 0; i < estimate.size(); ++i) {
                const double t = theta(order[i]);
                int c = 0;
                for (int j = 0; j < m; ++j)
                    if (std::abs(theta(j) - t) <= 1e-8 * std::abs(t)) ++c;
                cluster = std::max(cluster, c);
            }
            if (cluster >= start_directions()) converged = false, add_random = true;
        }
        if (converged) {
            out.converged = true;
            out.basis_size = m;
            out.residual_estimates = estimate;
            out.eigenvalues.resize(wanted);
            Eigen::MatrixXd Y(m, wanted);
            for (int i = 0; i < wanted; ++i) {
                out.eigenvalues(i) = lambda_of(order[i]);
                Y.col(i) = es.eigenvectors().col(order[i]);
            }
            out.vectors = blas::a_b(basis.V(), Y);
            // A x = V H y + W_orth y_last = theta x + W_orth y_last: the operator applied to the
            // Ritz vectors without another solve.
            out.images = blas::a_b(W, Y.middleRows(newest, width));
            for (int i = 0; i < wanted; ++i) out.images.col(i) += theta(order[i]) * out.vectors.col(i);
            return out;
        }
        const int limit = basis_limit(wanted_guess);
        if (m >= limit) {
            out.basis_size = m;
            out.residual_estimates = estimate;
            const double worst = estimate.size() ? estimate.maxCoeff() : std::numeric_limits<double>::infinity();
            char buffer[160];
            std::snprintf(buffer, sizeof buffer, " vectors (largest residual estimate %.3g, tolerance %.3g)", worst,
                          r.tolerance);
            out.failure = "block Lanczos did not converge " + std::to_string(wanted) + " pairs within a basis of " +
                          std::to_string(m) + buffer;
            return out;
        }
        const int next = std::min({block_width, n - m, limit - m});
        basis.reserve(std::min(limit, m + 4 * block_width));
        const double raw_sq = (C1.colwise().squaredNorm() + C2.colwise().squaredNorm() + G.diagonal().transpose()).maxCoeff();
        const double pass1_sq = (C2.colwise().squaredNorm() + G.diagonal().transpose()).maxCoeff();
        extend(W, MW, raw_sq, pass1_sq, next);
        newest = m;
        width = next;
        if (add_random) {
            // The Krylov block is kept (every earlier block's image must stay in the basis for the
            // residual estimate); the random block joins it, and the blocks are wider from now on.
            const int extra = std::min({b, n - basis.size(), limit - basis.size()});
            if (extra > 0) {
                const Eigen::MatrixXd Y = random_block(rng, n, extra);
                const Eigen::MatrixXd MY = mass(Y);
                Eigen::MatrixXd Z = Y;
                basis.project_out(Z);
                basis.project_out(Z);
                const Eigen::MatrixXd MZ = mass(Z);
                const double sq = column_products(Y, MY).maxCoeff();
                out.replaced_directions += extra;
                extend(Z, MZ, sq, sq, extra);
                width += extra;
                block_width += extra;
            }
        }
    }
}

}  // namespace coilspring
