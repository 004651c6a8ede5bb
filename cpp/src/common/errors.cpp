#include "coilspring/common/errors.hpp"

#include <cmath>
#include <sstream>

namespace coilspring {

void require_in_open_range(const std::string& parameter, double value, double lo, double hi) {
    if (!std::isfinite(value) || !(value > lo) || !(value < hi)) {
        std::ostringstream msg;
        msg << "must be a finite number in (" << lo << ", " << hi << "), got " << value;
        throw InvalidParameter(parameter, msg.str());
    }
}

void require_positive(const std::string& parameter, double value) {
    if (!std::isfinite(value) || !(value > 0.0)) {
        std::ostringstream msg;
        msg << "must be a finite number > 0, got " << value;
        throw InvalidParameter(parameter, msg.str());
    }
}

}  // namespace coilspring
