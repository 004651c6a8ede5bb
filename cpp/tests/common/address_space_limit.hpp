#pragma once
// Test helper: caps this process's address space (RLIMIT_AS, as `ulimit -v`) at what it uses
// now plus `headroom` bytes for the scope, so that coilspring::memory_limits() sees a known
// amount of free memory and the checks before large allocations can be tested at their
// boundaries without needing (or risking) the machine's real memory.
#include <malloc.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <thread>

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
        // Threads that start with the process (the BLAS and OpenMP pools) reserve their memory
        // when they first run, at a moment of their own: a fresh-clone CI saw the size jump by
        // 128 MiB between the cap and the test's reading even with one arena. So wait until
        // the size is steady (three equal readings 5 ms apart, at most 1 s), then cap, and cap
        // again if the size still moved meanwhile.
        std::uint64_t size = steady_vm_size();
        for (int attempt = 0; attempt < 5; ++attempt) {
            rlimit r = old_;
            r.rlim_cur = static_cast<rlim_t>(size + headroom);
            ok_ = (old_.rlim_max == RLIM_INFINITY || r.rlim_cur <= old_.rlim_max) && setrlimit(RLIMIT_AS, &r) == 0;
            const std::uint64_t now = vm_size_bytes();
            if (!ok_ || now == size) break;
            size = steady_vm_size();
        }
    }
    ~AddressSpaceLimit() { setrlimit(RLIMIT_AS, &old_); }
    bool ok() const { return ok_; }

private:
    static std::uint64_t steady_vm_size() {
        std::uint64_t last = vm_size_bytes();
        for (int i = 0, same = 0; i < 200 && same < 2; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            const std::uint64_t now = vm_size_bytes();
            same = now == last ? same + 1 : 0;
            last = now;
        }
        return last;
    }

    rlimit old_{};
    bool ok_ = false;
};

}  // namespace coilspring::test
