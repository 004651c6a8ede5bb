#pragma once
// The reduced-model file (.csrm): one versioned binary file that holds everything the force
// element needs to run a model without the model's code or Python (docs/reduced_model_file.md):
// the partitioned system, the coil contacts, the labels of the seat DOFs and the stress rows at
// the model's points. A CRC-32 over the whole file rejects corrupted or truncated files.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"

namespace coilspring {

constexpr unsigned kReducedModelFormatVersion = 1;

// Kind "fitted" (a fitted state-space spring): the modal realisation that replaces the free
// DOFs (StateSpaceStepper); the direct seat terms stay in the system's K_pp, C_pp, M_pp.
struct StateSpaceRealization {
    Eigen::VectorXcd poles;                  // K (Im > 0: a conjugate pair; Im = 0: a real state)
    Eigen::MatrixXd input;                   // K x m: b_j
    Eigen::MatrixXcd output;                 // m x K: c_j (R = Re sum c_j x_j + ...)
};

struct ReducedModel {
    std::string kind;                        // "chain", "flexible", "beam", "fitted"
    std::string description;                 // free text: where the model came from
    PartitionedSystem system;                // prescribed DOFs = the seat DOFs
    std::vector<GapContact> contacts;
    std::vector<std::string> seat_dofs;      // one label per prescribed DOF: bottom_ux .. top_rz
    std::vector<std::string> point_names;    // stress points
    // 6 P x (m + n): stress components (xx, yy, zz, xy, yz, zx per point) [Pa] from [x_p; q].
    Eigen::MatrixXd stress;
    StateSpaceRealization state_space;       // kind "fitted" only (then the system has no free DOFs)

    // Throws InvalidParameter naming the first inconsistent member.
    void validate();
};

void write_reduced_model(const std::string& path, const ReducedModel& model);
// Throws InvalidParameter("reduced-model file", ...) for a missing, truncated, corrupted or
// foreign file (the message says which).
ReducedModel read_reduced_model(const std::string& path);
// CRC-32 (IEEE 802.3, the one of zlib.crc32) of n bytes, continuing from crc.
unsigned long crc32(const unsigned char* data, std::size_t n, unsigned long crc = 0);

}  // namespace coilspring
