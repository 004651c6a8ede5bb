#include "coilspring/models/solid/nonlinear_assembly.hpp"

#include <algorithm>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/tet10_nonlinear.hpp"

namespace coilspring {

void assemble_nonlinear(const Tet10Mesh& mesh, const Material& material, const Eigen::VectorXd& u,
                        const SparseMatrix& pattern, Eigen::VectorXd* internal_force, SparseMatrix* tangent) {
    const int n = mesh.node_count(), ndof = 3 * n;
    if (u.size() != ndof) throw InvalidParameter("u", "must have 3 entries per node");
    if (pattern.rows() != ndof || pattern.cols() != ndof) throw InvalidParameter("pattern", "must be 3N x 3N");
    const StressStrain D = isotropic_elasticity(material.youngs_modulus, material.poisson_ratio);
    if (internal_force) internal_force->setZero(ndof);
    if (tangent) {
        *tangent = pattern;
        std::fill(tangent->valuePtr(), tangent->valuePtr() + tangent->nonZeros(), 0.0);
    }
    const int* outer = pattern.outerIndexPtr();
    const int* inner = pattern.innerIndexPtr();
    double* values = tangent ? tangent->valuePtr() : nullptr;
    Vector30 fe, ue;
    Matrix30 ke;
    for (int e = 0; e < mesh.element_count(); ++e) {
        Tet10Nodes X;
        int nodes[10];
        for (int k = 0; k < 10; ++k) {
            nodes[k] = mesh.elements(e, k);
            X.col(k) = mesh.nodes.row(nodes[k]).transpose();
            ue.segment<3>(3 * k) = u.segment<3>(3 * nodes[k]);
        }
        tet10_total_lagrangian(X, D, ue, &fe, tangent ? &ke : nullptr);
        if (internal_force)
            for (int k = 0; k < 10; ++k) internal_force->segment<3>(3 * nodes[k]) += fe.segment<3>(3 * k);
        if (!tangent) continue;
        // The pattern holds full 3x3 node blocks with sorted rows: find the block's first row in
        // each column, the other two follow it.
        for (int a = 0; a < 10; ++a)
            for (int c = 0; c < 3; ++c) {
                const int col = 3 * nodes[a] + c;
                const int* b0 = inner + outer[col];
                const int* b1 = inner + outer[col + 1];
                for (int b = 0; b < 10; ++b) {
                    const int* at = std::lower_bound(b0, b1, 3 * nodes[b]);
                    double* v = values + (at - inner);
                    for (int r = 0; r < 3; ++r) v[r] += ke(3 * b + r, 3 * a + c);
                }
            }
    }
}

}  // namespace coilspring
