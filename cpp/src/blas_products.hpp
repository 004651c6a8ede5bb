#pragma once
// Tall dense products of the eigen solvers through BLAS dgemm (OpenBLAS at run time, the same
// library and threads CHOLMOD uses). Eigen's own products are parallelised with OpenMP; OpenMP
// threads running while OpenBLAS's threads still spin after a CHOLMOD call stalled each other
// (measured: a 60k x 96 x 16 product took 0.7-1.5 s instead of 10 ms), so the solver loops keep
// all threading inside OpenBLAS. Internal header.
#include <Eigen/Core>

namespace coilspring::blas {

using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;

// A^T B
Eigen::MatrixXd at_b(const ConstRef& A, const ConstRef& B);
// A B
Eigen::MatrixXd a_b(const ConstRef& A, const ConstRef& B);
// C -= A B
void subtract_a_b(Eigen::Ref<Eigen::MatrixXd> C, const ConstRef& A, const ConstRef& B);

// Eigen's products serial while it lives (Eigen::setNbThreads(1)), restored afterwards: the
// small dense work of the solvers (eigen-decompositions of the projected matrices) would
// otherwise start OpenMP threads against OpenBLAS's.
class SerialEigen {
public:
    SerialEigen() : saved_(Eigen::nbThreads()) { Eigen::setNbThreads(1); }
    ~SerialEigen() { Eigen::setNbThreads(saved_); }
    SerialEigen(const SerialEigen&) = delete;
    SerialEigen& operator=(const SerialEigen&) = delete;

private:
    int saved_;
};

// OpenBLAS single-threaded while it lives, restored afterwards: for BLAS calls made from
// several threads at once (the two-domain factorization), which would otherwise each start
// OpenBLAS's threads on the same two cores. A no-op for a BLAS without openblas_set_num_threads.
class SingleThreadedBlas {
public:
    SingleThreadedBlas();
    ~SingleThreadedBlas();
    SingleThreadedBlas(const SingleThreadedBlas&) = delete;
    SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

private:
    int saved_ = 0;  // 0: nothing to restore
};

}  // namespace coilspring::blas
