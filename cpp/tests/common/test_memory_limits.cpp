// The memory checks before large allocations (issue 20, coilspring/common/memory.hpp): each is
// tested at its boundary (an estimate just inside what is available runs) and beyond it (a
// refusal that names the option, the estimate and what is available), with the available
// memory set by an address-space limit (common/address_space_limit.hpp).
#include <catch2/catch.hpp>

#include <cholmod.h>

#include <cmath>
#include <regex>
#include <string>

#include "coilspring/common/memory.hpp"
#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/models/solid/solid_mesh.hpp"
#include "coilspring/spring/spring_spec.hpp"
#include "common/address_space_limit.hpp"
#include "dynamics/dynamics_internal.hpp"
#include "linalg/cholmod_status.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;

namespace {
constexpr double MiB = 1024.0 * 1024.0;
constexpr std::uint64_t kHeadroom = 512ull << 20;  // the address space left for each test
// An estimate is "at the boundary" within this share of what is available: the process's own
// size moves by a few allocations between the test's reading and the check's (heap growth is
// 128 KiB at a time), far less than 1 % of 512 MiB.
constexpr double kMargin = 0.01;

// What the checks see, when the address-space limit is the binding one (else the machine has
// less free memory than the headroom and the boundary cannot be placed: the test says so).
double available_under_limit() {
    const MemoryLimits m = memory_limits();
    if (m.available() != m.address_space_free) {
        WARN("memory is shorter than the test's headroom here (" + m.describe() + "); boundary checks skipped");
        return -1.0;
    }
    return static_cast<double>(m.available());
}
}  // namespace

TEST_CASE("require_memory passes at the available memory and refuses beyond it", "[memory]") {
    test::AddressSpaceLimit cap(kHeadroom);
    REQUIRE(cap.ok());
    const double a = available_under_limit();
    if (a < 0) return;
    CHECK(a == Approx(double(kHeadroom)).epsilon(0.05));
    CHECK_NOTHROW(require_memory("duration", (1.0 - kMargin) * a, "x", "lower it"));
    try {
        require_memory("duration", (1.0 + kMargin) * a, "the output time series", "lower duration");
        FAIL("no refusal beyond the available memory");
    } catch (const InsufficientMemory& e) {
        CHECK(e.parameter() == "duration");
        const std::string msg = e.what();
        CHECK_THAT(msg, Contains("the output time series needs about") && Contains("available") &&
                            Contains("address space free (ulimit -v)") && Contains("lower duration"));
    }
}

TEST_CASE("require_memory refuses a non-finite or absurd estimate whatever the memory", "[memory]") {
    CHECK_THROWS_AS(require_memory("mesh", std::nan(""), "x", "y"), InsufficientMemory);
    CHECK_THROWS_AS(require_memory("mesh", HUGE_VAL, "x", "y"), InsufficientMemory);
    CHECK_THROWS_AS(require_memory("mesh", 0x1p62, "x", "y"), InsufficientMemory);
    CHECK_THROWS_WITH(require_memory("mesh", HUGE_VAL, "x", "y"), Contains("unbounded memory"));
    CHECK_NOTHROW(require_memory("mesh", 0.0, "x", "y"));
    CHECK(format_bytes(1.5 * 1024 * MiB) == "1.5 GiB");
    CHECK(format_bytes(320 * MiB) == "320 MiB");
}

TEST_CASE("output time series: allocated at the boundary, refused beyond it", "[memory]") {
    // 2 prescribed DOFs, no stored states: t, frequency, prescribed and reactions per seat, i.e.
    // 8 * (2 + 2 m) = 48 bytes a sample (simulation_setup.cpp).
    SimulationOptions o;
    o.sample_rate = 1000.0;
    const Eigen::Index n = 10, m = 2;
    const double per_sample = 8.0 * (2 + 2 * m);
    test::AddressSpaceLimit cap(kHeadroom);
    REQUIRE(cap.ok());
    const double a = available_under_limit();
    if (a < 0) return;
    // Accepted side: buffers of half the free address space are really allocated. Next to the
    // cap a real allocation fails by the process's own movement (allocator rounding, BLAS and
    // OpenMP threads' first allocations: seen as bad_alloc in CI at 99 %), which the test cannot
    // hold still; the refusal side needs no allocation and stays at the boundary.
    const double inside = std::floor(0.5 * a / per_sample);  // samples
    const double beyond = std::ceil((1.0 + kMargin) * a / per_sample);
    {
        const SimulationOutput out = detail::output_buffers((inside - 1.0) / o.sample_rate, o, n, m);
        CHECK(out.t.size() == Eigen::Index(inside));
        CHECK(out.reactions.rows() == Eigen::Index(inside));
    }
    CHECK_THROWS_AS(detail::output_buffers((beyond - 1.0) / o.sample_rate, o, n, m), InsufficientMemory);
    CHECK_THROWS_WITH(detail::output_buffers((beyond - 1.0) / o.sample_rate, o, n, m),
                      Contains("duration:") && Contains("samples = duration x sample_rate") &&
                          Contains("lower duration or sample_rate"));
    o.store_states = true;  // states and velocities too: 2 n more doubles a sample
    const double with_states = std::ceil((1.0 + kMargin) * a / (per_sample + 16.0 * n));
    CHECK_THROWS_WITH(detail::output_buffers((with_states - 1.0) / o.sample_rate, o, n, m), Contains("do not store states"));
}

TEST_CASE("solid mesh: built at the boundary of its estimate, refused beyond it", "[memory]") {
    const SpringSpec s = paper_spring();
    SolidMeshOptions o;
    o.section_divisions = 6, o.segments_per_coil = 8, o.outer_ring_layers = 0;
    // The estimate's node count, read from the refusal under a 1 MiB cap.
    double nodes = 0;
    {
        test::AddressSpaceLimit cap(1ull << 20);
        REQUIRE(cap.ok());
        try {
            (void)build_solid_mesh(s, o);
            FAIL("a 1 MiB address space should refuse any mesh");
        } catch (const InsufficientMemory& e) {
            CHECK(e.parameter() == "mesh");
            std::smatch hit;
            const std::string msg = e.what();
            REQUIRE(std::regex_search(msg, hit, std::regex("about ([0-9]+) nodes")));
            nodes = std::stod(hit[1]);
            CHECK_THAT(msg, Contains("use a coarser mesh") && Contains("--mesh coarse"));
        }
    }
    const SolidMesh mesh = build_solid_mesh(s, o);
    // The estimate bounds the real mesh (8 nodes per section vertex and station).
    CHECK(nodes >= mesh.node_count());
    CHECK(nodes <= 8.0 * mesh.node_count());
    const double estimate = 16000.0 * nodes;
    {
        test::AddressSpaceLimit cap(static_cast<std::uint64_t>(estimate * (1.0 + 2 * kMargin)) + (8ull << 20));
        REQUIRE(cap.ok());
        if (available_under_limit() >= 0) CHECK_NOTHROW(build_solid_mesh(s, o));
    }
    {
        test::AddressSpaceLimit cap(static_cast<std::uint64_t>(estimate * (1.0 - 2 * kMargin)));
        REQUIRE(cap.ok());
        if (available_under_limit() >= 0) CHECK_THROWS_AS(build_solid_mesh(s, o), InsufficientMemory);
    }
}

TEST_CASE("sparse Cholesky factor: 15 bytes an entry, at the boundary and beyond", "[memory]") {
    // require_factor_memory reads CHOLMOD's analysis: lnz (simplicial) or the supernodal storage.
    cholmod_common c{};
    cholmod_factor L{};
    L.is_super = 0;
    test::AddressSpaceLimit cap(kHeadroom);
    REQUIRE(cap.ok());
    const double a = available_under_limit();
    if (a < 0) return;
    c.lnz = (1.0 - kMargin) * a / 15.0;
    CHECK_NOTHROW(cholmod_status::require_factor_memory(c, &L));
    CHECK_THROWS_AS(cholmod_status::require_factor_memory(c, &L, 2.0), InsufficientMemory);  // two at once
    c.lnz = (1.0 + kMargin) * a / 15.0;
    CHECK_THROWS_WITH(cholmod_status::require_factor_memory(c, &L),
                      Contains("mesh:") && Contains("the sparse Cholesky factor") && Contains("use a coarser mesh"));
    L.is_super = 1;  // supernodal: its storage size counts when larger than lnz
    c.lnz = 1.0;
    L.xsize = static_cast<size_t>((1.0 - kMargin) * a / 15.0);
    CHECK_NOTHROW(cholmod_status::require_factor_memory(c, &L));
    L.xsize = static_cast<size_t>((1.0 + kMargin) * a / 15.0);
    CHECK_THROWS_AS(cholmod_status::require_factor_memory(c, &L), InsufficientMemory);
}
