#pragma once
// The resource folder from the FMI 2 resource URI (file:///dir, file:/dir, %-escapes).
#include <string>

namespace coilspring::fmu {

inline std::string path_from_uri(const std::string& uri) {
    std::string p = uri;
    if (p.rfind("file://", 0) == 0) {
        p = p.substr(7);
        if (!p.empty() && p[0] != '/') p = p.substr(p.find('/'));  // file://host/dir
    } else if (p.rfind("file:", 0) == 0) {
        p = p.substr(5);
    }
    std::string out;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p[i] == '%' && i + 2 < p.size()) {
            out += static_cast<char>(std::stoi(p.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += p[i];
        }
    }
    while (out.size() > 1 && out.back() == '/') out.pop_back();
    return out;
}

}  // namespace coilspring::fmu
