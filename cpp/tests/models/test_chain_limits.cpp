// The chain's size cap (issue 20): n_masses in 3..1000, tested at both bounds (built) and one
// beyond each (refused, naming n_masses).
#include <catch2/catch.hpp>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/chain/chain_model.hpp"
#include "coilspring/spring/spring_spec.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;

TEST_CASE("chain n_masses: 3 and 1000 build, 2 and 1001 are refused by name", "[chain-limits]") {
    const SpringSpec s = paper_spring();
    for (int n : {3, 1000}) {
        ChainOptions o;
        o.n_masses = n;
        const ChainModel c(s, o);
        CHECK(c.system().free_count() >= n - 2);
    }
    for (int n : {2, 1001, -1}) {
        ChainOptions o;
        o.n_masses = n;
        try {
            ChainModel c(s, o);
            FAIL("accepted n_masses = " << n);
        } catch (const InvalidParameter& e) {
            CHECK(e.parameter() == "n_masses");
            CHECK_THAT(std::string(e.what()), Contains("3..1000"));
        }
    }
}
