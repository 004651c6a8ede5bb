#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
std::string reason() { return std::strerror(errno); }
}  // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
    const std::size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    if (name.empty()) throw SolverError("cannot write '" + path + "': not a file name");
    std::string pattern = dir + "." + name + ".XXXXXX.part";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    const int fd = mkstemps(buf.data(), 5);  // 5: the length of ".part"
    if (fd < 0) throw SolverError("cannot write '" + path + "': " + reason());
    temporary_ = buf.data();
    // mkstemp makes the file 0600; a finished file gets the usual 0666 & ~umask.
    const mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    file_ = fdopen(fd, "w");
    if (!file_) {
        close(fd);
        std::remove(temporary_.c_str());
        throw SolverError("cannot write '" + path + "': " + reason());
    }
}

AtomicFile::~AtomicFile() {
    if (file_) {
        std::fclose(file_);
        std::remove(temporary_.c_str());
    }
}

void AtomicFile::commit() {
    std::FILE* f = file_;
    file_ = nullptr;
    const bool written = std::fflush(f) == 0 && !std::ferror(f) && fsync(fileno(f)) == 0;
    const std::string why = written ? "" : reason();
    if (std::fclose(f) != 0 || !written) {
        std::remove(temporary_.c_str());
        throw SolverError("error while writing '" + path_ + "': " + (why.empty() ? reason() : why));
    }
    if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
        const std::string r = reason();
        std::remove(temporary_.c_str());
        throw SolverError("cannot write '" + path_ + "': " + r);
    }
}

}  // namespace coilspring
