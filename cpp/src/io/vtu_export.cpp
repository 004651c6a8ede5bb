#include "coilspring/io/vtu_export.hpp"

#include <cmath>
#include <cstdio>

#include "coilspring/common/errors.hpp"
#include "io/atomic_file.hpp"

namespace coilspring {

void write_vtu(const std::string& path, const Tet10Mesh& mesh, const std::map<std::string, Eigen::MatrixXd>& fields) {
    const int n = mesh.node_count(), ne = mesh.element_count();
    for (const auto& [name, f] : fields) {
        if (name.empty() || name.find_first_of("<>&\"") != std::string::npos)
            throw InvalidParameter("fields", "field names must be non-empty without <>&\": '" + name + "'");
        if (f.rows() != n || f.cols() < 1 || f.cols() > 9)
            throw InvalidParameter("fields", "field '" + name + "' must have " + std::to_string(n) +
                                                 " rows and 1..9 columns");
        if (!f.allFinite()) throw InvalidParameter("fields", "field '" + name + "' has non-finite values");
    }
    // Through a temporary file and a rename: a killed export never leaves a half .vtu (issue 20).
    AtomicFile out(path);
    FILE* fp = out.get();
    std::fprintf(fp, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    std::fprintf(fp, "<UnstructuredGrid>\n<Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n", n, ne);
    std::fprintf(fp, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (int i = 0; i < n; ++i) std::fprintf(fp, "%.17g %.17g %.17g\n", mesh.nodes(i, 0), mesh.nodes(i, 1), mesh.nodes(i, 2));
    std::fprintf(fp, "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (int e = 0; e < ne; ++e) {
        for (int k = 0; k < 10; ++k) std::fprintf(fp, "%d ", mesh.elements(e, k));
        std::fputc('\n', fp);
    }
    std::fprintf(fp, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (int e = 0; e < ne; ++e) std::fprintf(fp, "%d\n", 10 * (e + 1));
    std::fprintf(fp, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (int e = 0; e < ne; ++e) std::fprintf(fp, "24\n");
    std::fprintf(fp, "</DataArray>\n</Cells>\n<PointData>\n");
    for (const auto& [name, f] : fields) {
        std::fprintf(fp, "<DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n",
                     name.c_str(), static_cast<int>(f.cols()));
        for (int i = 0; i < n; ++i) {
            for (int c = 0; c < f.cols(); ++c) std::fprintf(fp, "%.17g ", f(i, c));
            std::fputc('\n', fp);
        }
        std::fprintf(fp, "</DataArray>\n");
    }
    std::fprintf(fp, "</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    out.commit();
}

}  // namespace coilspring
