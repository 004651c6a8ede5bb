// libFuzzer target: the reduced-model file reader (read_reduced_model, the .csrm the force
// element and the C ABI open). Each input is read twice: as it is (random bytes almost never
// pass the CRC-32 check), and, when it starts with the magic, with its length field and CRC
// trailer repaired, so that mutations reach the record parser and the content checks. Seeds:
// scripts/fuzz.sh --libfuzzer writes valid files of a chain and a flexible model.
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "coilspring/common/errors.hpp"
#include "coilspring/io/reduced_model_file.hpp"
#include "fuzz_common.hpp"

using namespace coilspring;

namespace {

const std::string& scratch_path() {
    static const std::string path = [] {
        const char* dir = std::getenv("TMPDIR");
        return std::string(dir && *dir ? dir : "/tmp") + "/coilspring-fuzz-" + std::to_string(getpid()) + ".csrm";
    }();
    return path;
}

void read_bytes(const std::vector<unsigned char>& bytes) {
    {
        std::ofstream out(scratch_path(), std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    try {
        const ReducedModel m = read_reduced_model(scratch_path());
        // A file that reads must be consistent: what validate() promises, checked again.
        const Eigen::Index n = m.system.K_ff.rows(), p = m.system.K_pp.rows();
        if (n <= 0 || m.system.M_ff.rows() != n || m.system.M_ff.cols() != n || m.system.K_fp.rows() != n ||
            m.system.K_fp.cols() != p || static_cast<Eigen::Index>(m.seat_dofs.size()) != p ||
            m.stress.cols() != n + p || !m.system.K_ff.allFinite() || !m.stress.allFinite())
            coilspring_fuzz::finding("a file read as valid is inconsistent");
    } catch (const InvalidParameter& e) {
        if (std::string(e.parameter()).rfind("reduced-model file", 0) != 0)
            coilspring_fuzz::finding("error not naming the file:", e.what());
    } catch (const std::exception& e) {
        coilspring_fuzz::finding("unexpected exception:", e.what());
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<unsigned char> bytes(data, data + size);
    read_bytes(bytes);
    if (size >= 28 && std::memcmp(data, "COILSPRM", 8) == 0) {
        const std::uint64_t length = size - 28;  // header 24 bytes, body, CRC 4 bytes
        std::memcpy(bytes.data() + 16, &length, 8);
        const std::uint32_t crc = static_cast<std::uint32_t>(crc32(bytes.data(), 24 + length));
        std::memcpy(bytes.data() + 24 + length, &crc, 4);
        read_bytes(bytes);
    }
    return 0;
}
