#pragma once
// Assembly of the geometrically nonlinear TET10 model (tet10_nonlinear.hpp): internal force
// f_int(u) over the node DOFs and the tangent stiffness K_T(u) (material + geometric), scattered
// into the sparsity pattern of the linear K (the same node graph).
#include <Eigen/Core>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/models/solid/solid_mesh.hpp"
#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

// u: 3 N node displacements (node-major). pattern: K of assemble_system (both triangles). Either
// output may be null. Throws SolverError when an element turns inside out.
void assemble_nonlinear(const Tet10Mesh& mesh, const Material& material, const Eigen::VectorXd& u,
                        const SparseMatrix& pattern, Eigen::VectorXd* internal_force, SparseMatrix* tangent);

}  // namespace coilspring
