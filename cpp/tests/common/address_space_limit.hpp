#pragma once
// Test helper: caps this process's address space (RLIMIT_AS, as `ulimit -v`) at what it uses
// now plus `headroom` bytes for the scope, so that coilspring::memory_limits() sees a known
// amount of free memory and the checks before large allocations can be tested at their
// boundaries without needing (or risking) the machine's real memory.
#include <malloc.h>
#include <sys/resource.h>

#include <cstdint>
#include <fstream>
#include <string>

namespace coilspring::test {

inline std::uint64_t vm_size_bytes() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("VmSize:", 0) == 0) return std::stoull(line.substr(7)) * 1024;
    return 0;
}

class AddressSpaceLimit {
public:
    explicit AddressSpaceLimit(std::uint64_t headroom) {
        // No new malloc arenas from here on: a thread of the BLAS / OpenMP pools that allocates
        // for the first time would otherwise reserve a 64 MiB arena at any moment, and the
        // process's size would jump between the test's reading of it and the check's (seen in
        // CI: 128 MiB). The arenas that exist are reused.
        mallopt(M_ARENA_MAX, 1);
        getrlimit(RLIMIT_AS, &old_);
        rlimit r = old_;
        r.rlim_cur = static_cast<rlim_t>(vm_size_bytes() + headroom);
        ok_ = (old_.rlim_max == RLIM_INFINITY || r.rlim_cur <= old_.rlim_max) && setrlimit(RLIMIT_AS, &r) == 0;
    }
    ~AddressSpaceLimit() { setrlimit(RLIMIT_AS, &old_); }
    bool ok() const { return ok_; }

private:
    rlimit old_{};
    bool ok_ = false;
};

}  // namespace coilspring::test
