#pragma once
// Test fixture: n equal masses m on a line joined by n-1 springs k (free-free), whose
// full-order answers are known in closed form.
#include <Eigen/SparseCore>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"

struct SpringMassChain {
    coilspring::SparseMatrix K, M;
};

inline SpringMassChain spring_mass_chain(int n, double k, double m) {
    std::vector<Eigen::Triplet<double>> tk, tm;
    for (int e = 0; e + 1 < n; ++e) {
        tk.emplace_back(e, e, k);
        tk.emplace_back(e + 1, e + 1, k);
        tk.emplace_back(e, e + 1, -k);
        tk.emplace_back(e + 1, e, -k);
    }
    for (int i = 0; i < n; ++i) tm.emplace_back(i, i, m);
    SpringMassChain c;
    c.K.resize(n, n);
    c.M.resize(n, n);
    c.K.setFromTriplets(tk.begin(), tk.end());
    c.M.setFromTriplets(tm.begin(), tm.end());
    return c;
}
