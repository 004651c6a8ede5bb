#pragma once
// Test fixture shared by the engine tests: one free mass between a fixed bottom (prescribed
// DOF 0, spring k1) and a driven top (prescribed DOF 1, spring k2 with an optional damper c2).
#include "coilspring/dynamics/dynamics.hpp"

namespace coilspring::test {

inline PartitionedSystem one_mass(double m, double k1, double k2, double c2 = 0.0) {
    PartitionedSystem s;
    s.M_ff = Eigen::MatrixXd::Constant(1, 1, m);
    s.K_ff = Eigen::MatrixXd::Constant(1, 1, k1 + k2);
    s.C_ff = Eigen::MatrixXd::Constant(1, 1, c2);
    s.K_fp.resize(1, 2), s.K_fp << -k1, -k2;
    s.C_fp.resize(1, 2), s.C_fp << 0.0, -c2;
    s.M_fp = Eigen::MatrixXd::Zero(1, 2);
    s.K_pp.resize(2, 2), s.K_pp << k1, 0, 0, k2;
    s.C_pp.resize(2, 2), s.C_pp << 0, 0, 0, c2;
    s.M_pp = Eigen::MatrixXd::Zero(2, 2);
    return s;
}

}  // namespace coilspring::test
