#pragma once
// Memory checks before large allocations (issue 20): the callers estimate what a step needs
// from the sizes they know (samples, mesh nodes, factor entries) and refuse it with an
// InsufficientMemory error (an InvalidParameter) that names the option to lower, instead of being killed by the kernel or
// failing in the middle with std::bad_alloc.
#include <cstddef>
#include <cstdint>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {

// Not enough memory for a step whose size was estimated before allocating: names the option
// to lower. An InvalidParameter, so that callers that treat bad input alike need not care; the
// Python module maps it to coilspring.InsufficientMemoryError (a subclass of InvalidParameterError).
class InsufficientMemory : public InvalidParameter {
public:
    using InvalidParameter::InvalidParameter;
};

// What this process may still allocate, from the three limits that apply on Linux. A limit
// that does not apply (or cannot be read) is UINT64_MAX.
struct MemoryLimits {
    std::uint64_t mem_available = UINT64_MAX;  // /proc/meminfo MemAvailable
    std::uint64_t cgroup_free = UINT64_MAX;    // cgroup v2 memory.max - memory.current (v1: limit - usage)
    std::uint64_t address_space_free = UINT64_MAX;  // RLIMIT_AS (ulimit -v) - VmSize of this process
    std::uint64_t available() const;           // the smallest of the three
    std::string describe() const;              // "MemAvailable 20.1 GiB, cgroup: no limit, ..."
};

MemoryLimits memory_limits();

// Throws InsufficientMemory(parameter, ...) (an InvalidParameter) when `bytes` exceeds memory_limits().available():
// "<what> needs about X GiB, more than the Y GiB available (<limits>); <hint>".
// Also throws for a non-finite or absurd estimate (above 2^62 bytes).
void require_memory(const std::string& parameter, double bytes, const std::string& what, const std::string& hint);

// Asks the kernel to back [data, data + bytes) with huge pages where it can (Linux, THP in
// "madvise" or "always" mode; elsewhere nothing): a large buffer written once, such as the
// output time series, then costs one page fault per 2 MiB instead of per 4 KiB. Advice only.
void advise_huge_pages(void* data, std::size_t bytes);

// "1.5 GiB", "320 MiB", ...
std::string format_bytes(double bytes);

}  // namespace coilspring
