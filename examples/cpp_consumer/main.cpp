// Prints the classical figures of the built-in paper spring through the C++ API.
#include <coilspring/spring/classical.hpp>
#include <coilspring/spring/spring_spec.hpp>
#include <cstdio>

int main() {
    const coilspring::SpringSpec spec = coilspring::paper_spring();
    const coilspring::ClassicalFigures f = coilspring::classical_figures(spec);
    std::printf("rate_textbook_N_per_mm %.1f\n", f.rate_textbook / 1000.0);
    std::printf("surge_frequency_Hz %.2f\n", f.surge_frequency);
    return 0;
}
