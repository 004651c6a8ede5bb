#include "coilspring/common/memory.hpp"

#include <sys/resource.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

// "Key:   123 kB" in a /proc file -> bytes; UINT64_MAX when absent.
std::uint64_t proc_kb(const char* file, const std::string& key) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line))
        if (line.compare(0, key.size(), key) == 0 && line.size() > key.size() && line[key.size()] == ':') {
            std::istringstream s(line.substr(key.size() + 1));
            std::uint64_t kb = 0;
            if (s >> kb) return kb * 1024;
        }
    return UINT64_MAX;
}

// First number in a file ("max" or missing -> UINT64_MAX).
std::uint64_t file_number(const std::string& path) {
    std::ifstream in(path);
    std::string word;
    if (!(in >> word) || word == "max") return UINT64_MAX;
    try {
        return std::stoull(word);
    } catch (...) {
        return UINT64_MAX;
    }
}

// The process's cgroup folder (v2: the "0::" line of /proc/self/cgroup).
std::uint64_t cgroup_free_bytes() {
    std::ifstream in("/proc/self/cgroup");
    std::string line, v2;
    while (std::getline(in, line))
        if (line.compare(0, 3, "0::") == 0) v2 = line.substr(3);
    const std::string base = "/sys/fs/cgroup";
    for (const std::string& dir : {base + v2, base}) {
        const std::uint64_t limit = file_number(dir + "/memory.max");
        if (limit != UINT64_MAX) {
            const std::uint64_t used = file_number(dir + "/memory.current");
            return used == UINT64_MAX || used >= limit ? (used == UINT64_MAX ? limit : 0) : limit - used;
        }
    }
    const std::uint64_t v1 = file_number(base + "/memory/memory.limit_in_bytes");
    if (v1 != UINT64_MAX && v1 < (std::uint64_t(1) << 60)) {
        const std::uint64_t used = file_number(base + "/memory/memory.usage_in_bytes");
        return used == UINT64_MAX ? v1 : (used >= v1 ? 0 : v1 - used);
    }
    return UINT64_MAX;
}

std::string limit_text(const char* name, std::uint64_t v) {
    return std::string(name) + " " + (v == UINT64_MAX ? std::string("no limit") : format_bytes(double(v)));
}

}  // namespace

std::uint64_t MemoryLimits::available() const {
    return std::min({mem_available, cgroup_free, address_space_free});
}

std::string MemoryLimits::describe() const {
    return limit_text("MemAvailable", mem_available) + ", " + limit_text("cgroup free", cgroup_free) + ", " +
           limit_text("address space free (ulimit -v)", address_space_free);
}

MemoryLimits memory_limits() {
    MemoryLimits m;
    m.mem_available = proc_kb("/proc/meminfo", "MemAvailable");
    m.cgroup_free = cgroup_free_bytes();
    rlimit as{};
    if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
        const std::uint64_t used = proc_kb("/proc/self/status", "VmSize");
        const std::uint64_t cap = static_cast<std::uint64_t>(as.rlim_cur);
        m.address_space_free = used == UINT64_MAX ? cap : (used >= cap ? 0 : cap - used);
    }
    return m;
}

std::string format_bytes(double bytes) {
    std::ostringstream s;
    s.precision(3);
    if (bytes >= 1024.0 * 1024 * 1024) s << bytes / (1024.0 * 1024 * 1024) << " GiB";
    else if (bytes >= 1024.0 * 1024) s << bytes / (1024.0 * 1024) << " MiB";
    else s << bytes / 1024.0 << " KiB";
    return s.str();
}

void require_memory(const std::string& parameter, double bytes, const std::string& what, const std::string& hint) {
    const MemoryLimits limits = memory_limits();
    const double available = static_cast<double>(limits.available());
    if (std::isfinite(bytes) && bytes < 0x1p62 && bytes <= available) return;
    std::ostringstream s;
    s << what << " needs about " << (std::isfinite(bytes) ? format_bytes(bytes) : std::string("unbounded memory"))
      << ", more than the " << format_bytes(available) << " available (" << limits.describe() << "); " << hint;
    throw InsufficientMemory(parameter, s.str());
}

void advise_huge_pages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: failure is harmless
#else
    (void)data, (void)bytes;
#endif
}

}  // namespace coilspring
