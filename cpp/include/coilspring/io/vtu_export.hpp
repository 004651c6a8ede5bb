#pragma once
// ParaView export: a TET10 mesh with nodal fields as a VTK XML unstructured grid (.vtu,
// ASCII, cell type 24 = VTK_QUADRATIC_TETRA, whose node order is that of tet10.hpp).
#include <Eigen/Core>
#include <map>
#include <string>

#include "coilspring/models/solid/solid_mesh.hpp"

namespace coilspring {

// Every field has one row per node and 1..9 columns (e.g. 3 for displacement, 6 for stress).
// Throws InvalidParameter for a field of the wrong size, SolverError when the file cannot be written.
void write_vtu(const std::string& path, const Tet10Mesh& mesh, const std::map<std::string, Eigen::MatrixXd>& point_fields);

}  // namespace coilspring
