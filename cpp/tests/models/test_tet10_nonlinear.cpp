// The total-Lagrangian TET10: linear limit, frame invariance, tangent against finite
// differences of the internal force, and a homogeneous stretch in closed form.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>

#include "coilspring/models/solid/tet10.hpp"
#include "coilspring/models/solid/tet10_nonlinear.hpp"

using namespace coilspring;

namespace {
// A distorted, straight-sided element (mid-edge nodes at the edge midpoints, one moved a little).
Tet10Nodes element() {
    Tet10Nodes X;
    X.col(0) << 0.0, 0.0, 0.0;
    X.col(1) << 0.011, 0.001, -0.002;
    X.col(2) << 0.002, 0.012, 0.001;
    X.col(3) << -0.001, 0.003, 0.010;
    const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    for (int k = 0; k < 6; ++k) X.col(4 + k) = 0.5 * (X.col(edges[k][0]) + X.col(edges[k][1]));
    X.col(6) += Eigen::Vector3d(0.0003, -0.0002, 0.0001);
    return X;
}
const StressStrain D = isotropic_elasticity(204.1e9, 0.3);
}  // namespace

TEST_CASE("TL TET10: the tangent at u = 0 is the linear stiffness, the force vanishes", "[solid][nonlinear]") {
    const Tet10Nodes X = element();
    Vector30 f;
    Matrix30 K;
    tet10_total_lagrangian(X, D, Vector30::Zero(), &f, &K);
    const Matrix30 K0 = tet10_stiffness(X, D);
    CHECK(f.norm() == 0.0);
    CHECK((K - K0).norm() < 1e-12 * K0.norm());
}

TEST_CASE("TL TET10: a finite rigid rotation and translation give no force", "[solid][nonlinear]") {
    const Tet10Nodes X = element();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
    Vector30 u;
    for (int k = 0; k < 10; ++k) u.segment<3>(3 * k) = R * X.col(k) - X.col(k) + Eigen::Vector3d(0.01, -0.02, 0.005);
    Vector30 f;
    tet10_total_lagrangian(X, D, u, &f, nullptr);
    // A strain of 1 would give forces of order E h^2 (2e9 N here): rounding is 1e-16 of that.
    CHECK(f.norm() < 1e-12 * 204.1e9 * 0.01 * 0.01);
}

TEST_CASE("TL TET10: tangent against central differences of the internal force", "[solid][nonlinear]") {
    const Tet10Nodes X = element();
    Vector30 u;
    for (int i = 0; i < 30; ++i) u(i) = 4e-4 * std::sin(1.3 * i + 0.4);  // strains of a few percent
    Matrix30 K;
    Vector30 f0;
    tet10_total_lagrangian(X, D, u, &f0, &K);
    const double h = 1e-9;
    double worst = 0.0;
    for (int j = 0; j < 30; ++j) {
        Vector30 up = u, um = u, fp, fm;
        up(j) += h;
        um(j) -= h;
        tet10_total_lagrangian(X, D, up, &fp, nullptr);
        tet10_total_lagrangian(X, D, um, &fm, nullptr);
        worst = std::max(worst, ((fp - fm) / (2 * h) - K.col(j)).norm() / K.col(j).norm());
    }
    // Central differences: truncation h^2 f''' (f is a cubic in u) and rounding eps |f| / h.
    CHECK(worst < 1e-5);
    CHECK((K - K.transpose()).norm() < 1e-10 * K.norm());
}

TEST_CASE("TL TET10: homogeneous stretch gives the closed-form Green strain and PK2 stress", "[solid][nonlinear]") {
    const Tet10Nodes X = element();
    Eigen::Matrix3d F;
    F << 1.08, 0.03, 0.0, -0.02, 0.95, 0.01, 0.0, 0.04, 1.02;
    Vector30 u;
    for (int k = 0; k < 10; ++k) u.segment<3>(3 * k) = (F - Eigen::Matrix3d::Identity()) * X.col(k);
    Eigen::Matrix<double, 6, 1> E, S;
    tet10_green_strain(X, D, u, Eigen::Vector3d(0.2, 0.3, 0.1), &E, &S);
    const Eigen::Matrix3d G = 0.5 * (F.transpose() * F - Eigen::Matrix3d::Identity());
    Eigen::Matrix<double, 6, 1> ref;
    ref << G(0, 0), G(1, 1), G(2, 2), 2 * G(0, 1), 2 * G(1, 2), 2 * G(2, 0);
    CHECK((E - ref).norm() < 1e-13);
    CHECK((S - D * ref).norm() < 1e-13 * (D * ref).norm());
    // The nodal forces of any state sum to zero (the shape functions sum to one).
    Vector30 f;
    tet10_total_lagrangian(X, D, u, &f, nullptr);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 10; ++k) sum += f.segment<3>(3 * k);
    CHECK(sum.norm() < 1e-12 * f.norm());
}
