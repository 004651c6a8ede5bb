#pragma once
// A file written whole or not at all (issue 20): the data goes to a temporary file in the
// target's folder (".<name>.XXXXXX.part"), which commit() flushes to disk and renames onto the
// target. Destroyed without commit() (an exception, an error), the temporary is removed; a
// process killed halfway leaves the old target (or none) and at most a hidden .part file.
#include <cstdio>
#include <string>

namespace coilspring {

class AtomicFile {
public:
    explicit AtomicFile(const std::string& path);  // throws SolverError when it cannot be created
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::FILE* get() const { return file_; }
    const std::string& temporary_path() const { return temporary_; }
    // Flush, fsync, close and rename onto the target; throws SolverError on a write error.
    void commit();

private:
    std::string path_, temporary_;
    std::FILE* file_ = nullptr;
};

}  // namespace coilspring
