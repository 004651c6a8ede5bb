#pragma once
// Progress reporting for long C++ calls. A callback receives the fraction done
// (0..1) and the name of the stage; returning false asks the computation to stop,
// which it does by throwing coilspring::Cancelled at the next check.
#include <functional>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {

using ProgressCallback = std::function<bool(double fraction, const std::string& stage)>;

// Calls the callback if there is one; throws Cancelled if it asks to stop.
inline void report_progress(const ProgressCallback& callback, double fraction, const std::string& stage) {
    if (callback && !callback(fraction, stage)) throw Cancelled(stage);
}

}  // namespace coilspring
