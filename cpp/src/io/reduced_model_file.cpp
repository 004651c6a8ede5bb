// Reading and writing the reduced-model file (reduced_model_file.hpp; layout in
// docs/reduced_model_file.md): little-endian header, named records, CRC-32 trailer.
#include "coilspring/io/reduced_model_file.hpp"

#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

constexpr char kMagic[8] = {'C', 'O', 'I', 'L', 'S', 'P', 'R', 'M'};
constexpr std::uint8_t kMatrix = 1, kText = 2;
const char* const kBlocks[9] = {"M_ff", "C_ff", "K_ff", "M_fp", "C_fp", "K_fp", "M_pp", "C_pp", "K_pp"};

const std::array<std::uint32_t, 256>& crc_table() {
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = c & 1u ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    return table;
}

class Writer {
public:
    template <class T> void put(T v) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));  // the format is little-endian, as x86-64 and aarch64
        bytes.insert(bytes.end(), b, b + sizeof(T));
    }
    void name(const std::string& s) {
        put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }
    void matrix(const std::string& n, const Eigen::MatrixXd& m) {
        name(n), put<std::uint8_t>(kMatrix), put<std::uint64_t>(m.rows()), put<std::uint64_t>(m.cols());
        const auto* p = reinterpret_cast<const unsigned char*>(m.data());
        bytes.insert(bytes.end(), p, p + sizeof(double) * m.size());
        ++records;
    }
    void text(const std::string& n, const std::string& s) {
        name(n), put<std::uint8_t>(kText), put<std::uint64_t>(s.size());
        bytes.insert(bytes.end(), s.begin(), s.end());
        ++records;
    }
    std::vector<unsigned char> bytes;
    std::uint32_t records = 0;
};

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "\n" : "") + v[i];
    return s;
}
std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    if (s.empty()) return out;
    std::stringstream in(s);
    for (std::string line; std::getline(in, line, '\n');) out.push_back(line);
    return out;
}

[[noreturn]] void bad(const std::string& path, const std::string& what) {
    throw InvalidParameter("reduced-model file '" + path + "'", what);
}

class Reader {
public:
    Reader(const std::string& path, const unsigned char* p, std::size_t n) : path_(path), p_(p), n_(n) {}
    template <class T> T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, p_ + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    std::string bytes(std::uint64_t n) {
        need(n);
        std::string s(reinterpret_cast<const char*>(p_ + pos_), n);
        pos_ += n;
        return s;
    }
    void need(std::uint64_t k) {
        if (k > n_ - pos_) bad(path_, "truncated record");
    }
    bool done() const { return pos_ == n_; }
    std::size_t pos_ = 0;

private:
    const std::string& path_;
    const unsigned char* p_;
    std::size_t n_;
};

// Kind "fitted": no free DOFs, the modal realisation instead (reduced_model_file.hpp).
void validate_fitted(ReducedModel& rm) {
    PartitionedSystem& S = rm.system;
    const Eigen::Index m = S.K_pp.rows();
    const auto check = [](const char* name, Eigen::MatrixXd& b, Eigen::Index rows, Eigen::Index cols) {
        if (b.size() == 0) b = Eigen::MatrixXd::Zero(rows, cols);
        if (b.rows() != rows || b.cols() != cols || !b.allFinite())
            throw InvalidParameter(name, "must be finite, " + std::to_string(rows) + " x " + std::to_string(cols) +
                                             " (kind fitted: no free DOFs)");
    };
    for (auto* b : {&S.M_ff, &S.C_ff, &S.K_ff}) check("free blocks", *b, 0, 0);
    for (auto* b : {&S.M_fp, &S.C_fp, &S.K_fp}) check("coupling blocks", *b, 0, m);
    check("K_pp", S.K_pp, m, m), check("C_pp", S.C_pp, m, m), check("M_pp", S.M_pp, m, m);
    if (m == 0) throw InvalidParameter("K_pp", "kind fitted: needs at least one seat DOF");
    if (static_cast<Eigen::Index>(rm.seat_dofs.size()) != m)
        throw InvalidParameter("seat_dofs", "must have one label per prescribed DOF (" + std::to_string(m) + ")");
    if (!rm.contacts.empty() || !rm.point_names.empty())
        throw InvalidParameter("contacts, point_names", "kind fitted: has no contacts and no stress points");
    rm.stress.resize(0, m);
    const StateSpaceRealization& ss = rm.state_space;
    const Eigen::Index K = ss.poles.size();
    if (K == 0 || !ss.poles.allFinite() || (ss.poles.real().array() >= 0.0).any() || (ss.poles.imag().array() < 0.0).any())
        throw InvalidParameter("state_space.poles", "must be at least one, finite, Re < 0 (stable), Im >= 0");
    if (ss.input.rows() != K || ss.input.cols() != m || !ss.input.allFinite())
        throw InvalidParameter("state_space.input", "must be finite, one row per pole and one column per seat DOF");
    if (ss.output.rows() != m || ss.output.cols() != K || !ss.output.allFinite())
        throw InvalidParameter("state_space.output", "must be finite, one row per seat DOF and one column per pole");
}

}  // namespace

unsigned long crc32(const unsigned char* data, std::size_t n, unsigned long crc) {
    const auto& t = crc_table();
    std::uint32_t c = static_cast<std::uint32_t>(crc) ^ 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) c = t[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

void ReducedModel::validate() {
    if (kind == "fitted") return validate_fitted(*this);
    system.validate();
    const Eigen::Index n = system.free_count(), m = system.prescribed_count();
    if (kind.empty()) throw InvalidParameter("kind", "must name the model (chain, flexible, beam)");
    if (static_cast<Eigen::Index>(seat_dofs.size()) != m)
        throw InvalidParameter("seat_dofs", "must have one label per prescribed DOF (" + std::to_string(m) + ")");
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        const GapContact& g = contacts[c];
        const std::string name = "contacts[" + std::to_string(c) + "]";
        if (g.a_free.size() != n || (g.a_prescribed.size() != 0 && g.a_prescribed.size() != m))
            throw InvalidParameter(name, "gradient sizes must match the free and prescribed DOFs");
        if (!(g.stiffness > 0.0 && std::isfinite(g.stiffness)) || !std::isfinite(g.gap0) || !g.a_free.allFinite() ||
            !g.a_prescribed.allFinite())
            throw InvalidParameter(name, "must be finite with stiffness > 0");
    }
    const Eigen::Index P = static_cast<Eigen::Index>(point_names.size());
    if (stress.size() == 0 && P == 0) stress.resize(0, m + n);
    if (stress.rows() != 6 * P || stress.cols() != m + n || !stress.allFinite())
        throw InvalidParameter("stress", "must be finite, 6 rows per point and one column per prescribed and free DOF");
}

void write_reduced_model(const std::string& path, const ReducedModel& model_in) {
    ReducedModel model = model_in;
    model.validate();
    Writer w;
    w.text("kind", model.kind);
    w.text("description", model.description);
    const Eigen::MatrixXd* blocks[9] = {&model.system.M_ff, &model.system.C_ff, &model.system.K_ff,
                                        &model.system.M_fp, &model.system.C_fp, &model.system.K_fp,
                                        &model.system.M_pp, &model.system.C_pp, &model.system.K_pp};
    for (int b = 0; b < 9; ++b) w.matrix(kBlocks[b], *blocks[b]);
    const Eigen::Index n = model.system.free_count(), m = model.system.prescribed_count();
    const Eigen::Index nc = static_cast<Eigen::Index>(model.contacts.size());
    Eigen::MatrixXd gap0(nc, 1), k(nc, 1), af(n, nc), ap = Eigen::MatrixXd::Zero(m, nc);
    for (Eigen::Index c = 0; c < nc; ++c) {
        const GapContact& g = model.contacts[c];
        gap0(c) = g.gap0, k(c) = g.stiffness, af.col(c) = g.a_free;
        if (g.a_prescribed.size()) ap.col(c) = g.a_prescribed;
    }
    w.matrix("contact_gap0", gap0), w.matrix("contact_stiffness", k);
    w.matrix("contact_a_free", af), w.matrix("contact_a_prescribed", ap);
    w.text("seat_dofs", join(model.seat_dofs));
    w.text("point_names", join(model.point_names));
    w.matrix("stress", model.stress);
    if (model.kind == "fitted") {
        const StateSpaceRealization& ss = model.state_space;
        Eigen::MatrixXd poles(ss.poles.size(), 2);
        poles << ss.poles.real(), ss.poles.imag();
        w.matrix("ss_poles", poles), w.matrix("ss_input", ss.input);
        w.matrix("ss_output_re", ss.output.real()), w.matrix("ss_output_im", ss.output.imag());
    }

    Writer file;
    file.bytes.assign(kMagic, kMagic + 8);
    file.put<std::uint32_t>(kReducedModelFormatVersion);
    file.put<std::uint32_t>(w.records);
    file.put<std::uint64_t>(w.bytes.size());
    file.bytes.insert(file.bytes.end(), w.bytes.begin(), w.bytes.end());
    file.put<std::uint32_t>(static_cast<std::uint32_t>(crc32(file.bytes.data(), file.bytes.size())));
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) bad(path, "cannot be opened for writing");
    out.write(reinterpret_cast<const char*>(file.bytes.data()), static_cast<std::streamsize>(file.bytes.size()));
    if (!out) bad(path, "write failed");
}

ReducedModel read_reduced_model(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) bad(path, "is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) bad(path, "cannot be opened (missing or unreadable)");
    std::vector<unsigned char> data;
    try {  // a read error (a special file, an I/O error) is the file's problem, named as such
        data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } catch (const std::exception& e) {
        bad(path, std::string("cannot be read: ") + e.what());
    }
    if (data.size() < 28 || std::memcmp(data.data(), kMagic, 8) != 0)
        bad(path, data.size() < 8 ? "truncated (shorter than its header)" : "not a coilspring reduced-model file");
    Reader header(path, data.data(), data.size());
    header.pos_ = 8;
    const auto version = header.get<std::uint32_t>();
    const auto records = header.get<std::uint32_t>();
    const auto length = header.get<std::uint64_t>();
    if (version != kReducedModelFormatVersion)
        bad(path, "format version " + std::to_string(version) + " (this build reads version " +
                      std::to_string(kReducedModelFormatVersion) + ")");
    if (length > data.size() || data.size() - length != 28) bad(path, "truncated or extended (length does not match)");
    std::uint32_t stored;
    std::memcpy(&stored, data.data() + 24 + length, 4);
    if (crc32(data.data(), 24 + length) != stored) bad(path, "checksum mismatch: the file is corrupted");

    Reader r(path, data.data() + 24, length);
    std::map<std::string, Eigen::MatrixXd> matrices;
    std::map<std::string, std::string> texts;
    for (std::uint32_t i = 0; i < records; ++i) {
        const std::string name = r.bytes(r.get<std::uint32_t>());
        const auto type = r.get<std::uint8_t>();
        if (type == kMatrix) {
            const auto rows = r.get<std::uint64_t>(), cols = r.get<std::uint64_t>();
            // Each size below 2^32 too (found by cpp/fuzz): rows 2^63 x cols 0 passed as 0 bytes
            // and became a negative Eigen size.
            if (rows > (1ull << 32) || cols > (1ull << 32) || (cols && rows > (1ull << 40) / cols))
                bad(path, "record '" + name + "' is too large");
            r.need(8 * rows * cols);
            Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
            const std::string raw = r.bytes(8 * rows * cols);
            if (!raw.empty()) std::memcpy(m.data(), raw.data(), raw.size());  // m.data() is null when empty
            matrices[name] = std::move(m);
        } else if (type == kText) {
            texts[name] = r.bytes(r.get<std::uint64_t>());
        } else {
            bad(path, "record '" + name + "' has unknown type " + std::to_string(type));
        }
    }
    if (!r.done()) bad(path, "bytes after the last record");
    const auto matrix = [&](const char* name) -> Eigen::MatrixXd& {
        auto it = matrices.find(name);
        if (it == matrices.end()) bad(path, std::string("record '") + name + "' is missing");
        return it->second;
    };
    const auto text = [&](const char* name) -> std::string& {
        auto it = texts.find(name);
        if (it == texts.end()) bad(path, std::string("record '") + name + "' is missing");
        return it->second;
    };
    ReducedModel model;
    model.kind = text("kind");
    model.description = text("description");
    Eigen::MatrixXd* blocks[9] = {&model.system.M_ff, &model.system.C_ff, &model.system.K_ff,
                                  &model.system.M_fp, &model.system.C_fp, &model.system.K_fp,
                                  &model.system.M_pp, &model.system.C_pp, &model.system.K_pp};
    for (int b = 0; b < 9; ++b) *blocks[b] = matrix(kBlocks[b]);
    const Eigen::MatrixXd &gap0 = matrix("contact_gap0"), &k = matrix("contact_stiffness");
    const Eigen::MatrixXd &af = matrix("contact_a_free"), &ap = matrix("contact_a_prescribed");
    const Eigen::Index nc = gap0.rows();
    if (k.rows() != nc || af.cols() != nc || ap.cols() != nc) bad(path, "contact records disagree in count");
    for (Eigen::Index c = 0; c < nc; ++c)
        model.contacts.push_back({gap0(c), af.col(c), ap.col(c), k(c)});
    model.seat_dofs = split(text("seat_dofs"));
    model.point_names = split(text("point_names"));
    model.stress = matrix("stress");
    if (model.kind == "fitted") {
        const Eigen::MatrixXd& poles = matrix("ss_poles");
        const Eigen::MatrixXd &re = matrix("ss_output_re"), &im = matrix("ss_output_im");
        if (poles.cols() != 2 || re.rows() != im.rows() || re.cols() != im.cols())
            bad(path, "state-space records disagree in size");
        // parts set one by one: arithmetic (re + i im) would turn a stored -0.0 into +0.0
        model.state_space.poles.resize(poles.rows());
        model.state_space.poles.real() = poles.col(0), model.state_space.poles.imag() = poles.col(1);
        model.state_space.input = matrix("ss_input");
        model.state_space.output.resize(re.rows(), re.cols());
        model.state_space.output.real() = re, model.state_space.output.imag() = im;
    }
    try {
        model.validate();
    } catch (const InvalidParameter& e) {
        bad(path, std::string("inconsistent content: ") + e.what());
    }
    return model;
}

}  // namespace coilspring
