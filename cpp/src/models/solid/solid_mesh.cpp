#include "coilspring/models/solid/solid_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/common/memory.hpp"
#include "coilspring/models/solid/tet10.hpp"

namespace coilspring {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double signed_area(const Eigen::MatrixXd& p, const std::array<int, 3>& t) {
    const Eigen::Vector2d a = p.row(t[0]), b = p.row(t[1]), c = p.row(t[2]);
    return 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

// Section coordinates of one node: its sweep parameter, (y1, y2) after the section map, (r1, r2)
// before it, and whether it sits in a vertex section (station index) or between two (-1).
struct NodeParam {
    int station;
    double theta, y1, y2, r1, r2;
    int flat = 0;  // the ground flat it lies on (-1 bottom, +1 top, 0 none)
};

// Ground ends: where a seat plane cuts the section at theta, the centre-to-plane distance h in
// the section (the plane is the chord y2 = -h at the bottom, y2 = +h at the top: the binormal's
// z component is cos(alpha), the normal's is 0) and the side (-1 bottom, +1 top, 0 no cut).
struct FlatCut {
    int side = 0;
    double h = 0.0;
};

struct GroundFlats {
    double a = 0.0, phi_g = 0.0, top_begin = 0.0, free_height = 0.0, cos_e = 1.0;
    Centerline line;

    FlatCut cut(double th) const {
        FlatCut c;
        if (th < phi_g) c.side = -1, c.h = line.z(th) / cos_e;
        else if (th > top_begin) c.side = 1, c.h = (free_height - line.z(th)) / cos_e;
        if (c.side == 0 || !(c.h < a)) return {};
        c.h = std::max(c.h, 0.0);  // z(0) may round below 0 at the largest ground arc
        return c;
    }
    // The disk onto the truncated disk, drawn as seen from the bottom flat (the top one is its
    // mirror image y2 -> -y2). The circle goes onto the boundary: its cap |phi| < beta (phi =
    // psi + pi/2, cos(beta) = h/a) onto the chord y2 = -h, evenly in phi (y1 = w phi / beta,
    // w = a sin(beta)), the rest of it stays. Every radius of the disk goes onto the segment
    // from c0 = (0, (a - h)/2), the middle of the truncated disk's height, to that boundary
    // point: F(rho, psi) = c0 + (rho / a) (G(psi) - c0). The truncated disk is convex, so these
    // segments do not cross, and det F' = (G - c0) x G' / a^2 is at least min(1/2, (a + h) w /
    // (2 beta a^2)) >= 1/pi for every h in [0, a). Evenly in phi keeps a mid-edge node near the
    // middle of its edge on either side of the ridge between flat and round wire.
    // A point of the circle's cap lands on the flat; so does the point where the plane touches
    // the wire at the flat's end (th = phi_g, psi = -pi/2; at the top th = theta_max - phi_g,
    // psi = pi/2).
    MappedPoint map(double th, double y1, double y2) const {
        const double rho = std::hypot(y1, y2);
        const bool on_circle = std::abs(rho - a) < 1e-9 * a;
        const FlatCut c = cut(th);
        if (c.side == 0) {
            const bool tip = on_circle && std::abs(y1) < 1e-12 * a;
            if (tip && y2 < 0.0 && std::abs(th - phi_g) <= 1e-12 * phi_g) return {{y1, y2}, -1};
            if (tip && y2 > 0.0 && std::abs(th - top_begin) <= 1e-12 * phi_g) return {{y1, y2}, 1};
            return {{y1, y2}, 0};
        }
        const double flip = c.side < 0 ? 1.0 : -1.0;  // to the bottom flat's picture and back
        const double q1 = y1, q2 = flip * y2;
        const double c0 = 0.5 * (a - c.h);
        if (rho == 0.0) return {{0.0, flip * c0}, 0};
        const double beta = std::acos(c.h / a), w = std::sqrt(std::max(a * a - c.h * c.h, 0.0));
        double phi = std::atan2(q2, q1) + 0.5 * kPi;
        if (phi > kPi) phi -= kTwoPi;
        const bool in_cap = std::abs(phi) < beta;
        const double t = on_circle ? 1.0 : rho / a;
        const double g1 = in_cap ? w * phi / beta : a * q1 / rho;
        const double g2 = in_cap ? -c.h : a * q2 / rho;
        const double f1 = t * g1, f2 = on_circle ? g2 : c0 + t * (g2 - c0);
        return {{f1, flip * f2}, on_circle && in_cap ? c.side : 0};
    }
};

}  // namespace

void SolidMeshOptions::validate() const {
    if (element_size != 0.0) {
        if (!(element_size > 0.0) || !std::isfinite(element_size))
            throw InvalidParameter("element_size", "must be > 0 m (or 0 to use the divisions)");
        return;
    }
    if (section_divisions < 6 || section_divisions % 6 != 0 || section_divisions > 600)
        throw InvalidParameter("section_divisions", "must be a multiple of 6 in [6, 600], got " +
                                                        std::to_string(section_divisions));
    if (segments_per_coil < 3 || segments_per_coil > 2000)
        throw InvalidParameter("segments_per_coil", "must be in [3, 2000], got " + std::to_string(segments_per_coil));
    if (!(outer_ring_fraction >= 0.0 && outer_ring_fraction <= 0.5))
        throw InvalidParameter("outer_ring_fraction", "must be in [0, 0.5]");
    if (outer_ring_layers < 0 || outer_ring_layers > 20)
        throw InvalidParameter("outer_ring_layers", "must be in [0, 20]");
    if (outer_ring_layers > 0 && outer_ring_fraction == 0.0)
        throw InvalidParameter("outer_ring_fraction", "must be > 0 when outer_ring_layers > 0");
}

std::string MeshStatistics::summary() const {
    std::ostringstream s;
    s << nodes << " nodes, " << elements << " TET10 elements, " << dofs << " DOFs, quality " << min_quality << ".."
      << max_quality << ", min Jacobian ratio " << min_jacobian_ratio;
    return s.str();
}

SectionMesh disk_section(double radius, const SolidMeshOptions& options) {
    require_positive("radius", radius);  // finite and > 0 (cpp/fuzz: -inf gave NaN points)
    options.validate();
    const int core_rings = options.section_divisions / 6;
    const int outer = options.outer_ring_layers;
    const double core_radius = radius * (outer > 0 ? 1.0 - options.outer_ring_fraction : 1.0);
    // ring radii and node counts: ring 0 is the centre
    std::vector<double> ring_r{0.0};
    std::vector<int> ring_n{1};
    for (int j = 1; j <= core_rings; ++j) ring_r.push_back(core_radius * j / core_rings), ring_n.push_back(6 * j);
    for (int k = 1; k <= outer; ++k)
        ring_r.push_back(core_radius + (radius - core_radius) * k / outer), ring_n.push_back(6 * core_rings);

    SectionMesh s;
    s.radius = radius;
    std::vector<int> first(ring_r.size());
    int count = 0;
    for (size_t j = 0; j < ring_r.size(); ++j) first[j] = count, count += ring_n[j];
    s.points.resize(count, 2);
    for (size_t j = 0; j < ring_r.size(); ++j)
        for (int k = 0; k < ring_n[j]; ++k) {
            const double psi = kTwoPi * k / ring_n[j];
            s.points.row(first[j] + k) << ring_r[j] * std::cos(psi), ring_r[j] * std::sin(psi);
        }
    s.points.row(count - ring_n.back()) << radius, 0.0;  // exact, psi = 0
    auto node = [&](size_t ring, int k) { return first[ring] + (k % ring_n[ring]); };
    // Hexagonal core: between ring j-1 and ring j, per sextant j outward and j-1 inward triangles.
    for (int j = 1; j <= core_rings; ++j)
        for (int sx = 0; sx < 6; ++sx)
            for (int k = 0; k < j; ++k) {
                const int o0 = node(j, sx * j + k), o1 = node(j, sx * j + k + 1);
                const int i0 = j == 1 ? 0 : node(j - 1, sx * (j - 1) + k);
                s.triangles.push_back({o0, o1, i0});
                if (k + 1 < j) s.triangles.push_back({i0, o1, node(j - 1, sx * (j - 1) + k + 1)});
            }
    // Outer ring: quads between rings of equal count, split into two triangles.
    for (int layer = 0; layer < outer; ++layer) {
        const size_t r0 = core_rings + layer, r1 = r0 + 1;
        for (int k = 0; k < ring_n[r0]; ++k) {
            const int a = node(r0, k), b = node(r0, k + 1), c = node(r1, k + 1), d = node(r1, k);
            s.triangles.push_back({a, b, c});
            s.triangles.push_back({a, c, d});
        }
    }
    for (auto& t : s.triangles)
        if (signed_area(s.points, t) < 0) std::swap(t[1], t[2]);
    return s;
}

SweptMesh sweep_section(const SectionMesh& section, const std::vector<double>& stations, const SweepPlacement& place,
                        const SectionMap& map) {
    const int n2 = static_cast<int>(section.points.rows());
    const int ns = static_cast<int>(stations.size());
    if (ns < 2) throw InvalidParameter("stations", "need at least 2 sweep stations");
    const double a = section.radius;
    const double ring_tol = 1e-9 * a;

    auto mapped = [&](double th, double r1, double r2) -> MappedPoint {
        return map ? map(th, r1, r2) : MappedPoint{Eigen::Vector2d(r1, r2), 0};
    };
    std::vector<NodeParam> params;
    params.reserve(static_cast<size_t>(ns) * n2 * 8);
    for (int s = 0; s < ns; ++s)
        for (int v = 0; v < n2; ++v) {
            const double r1 = section.points(v, 0), r2 = section.points(v, 1);
            const MappedPoint y = mapped(stations[s], r1, r2);
            params.push_back({s, stations[s], y.y.x(), y.y.y(), r1, r2, y.flat});
        }

    // Mid-edge nodes, created once per edge: edges on the wire surface are interpolated in
    // polar coordinates (so that they stay on the circle) and then mapped (so that they stay
    // on the true surface, flats included), the others linearly between the mapped vertices.
    std::unordered_map<long long, int> edge_node;
    edge_node.reserve(static_cast<size_t>(ns) * n2 * 8);
    const long long n_vertices = static_cast<long long>(ns) * n2;
    auto mid_node = [&](int p, int q) {
        const long long key = std::min(p, q) * n_vertices + std::max(p, q);
        auto it = edge_node.find(key);
        if (it != edge_node.end()) return it->second;
        const NodeParam& A = params[p];
        const NodeParam& B = params[q];
        NodeParam m{-1, 0.5 * (A.theta + B.theta), 0.5 * (A.y1 + B.y1), 0.5 * (A.y2 + B.y2),
                    0.5 * (A.r1 + B.r1), 0.5 * (A.r2 + B.r2), 0};
        if (A.station == B.station) m.station = A.station;  // in-section edge
        const double ra = std::hypot(A.r1, A.r2), rb = std::hypot(B.r1, B.r2);
        if (std::abs(ra - a) < ring_tol && std::abs(rb - a) < ring_tol) {
            const double pa = std::atan2(A.r2, A.r1);
            double dp = std::atan2(B.r2, B.r1) - pa;
            if (dp > kPi) dp -= kTwoPi;
            if (dp < -kPi) dp += kTwoPi;
            m.r1 = ra * std::cos(pa + 0.5 * dp);
            m.r2 = ra * std::sin(pa + 0.5 * dp);
            if (A.flat != 0 && A.flat == B.flat) {
                // Both ends on a flat: the edge is straight in its plane (the mapped mean lies in
                // it, the chord's offset being linear in theta), and evenly parametrised.
                m.flat = A.flat;
            } else {
                const MappedPoint y = mapped(m.theta, m.r1, m.r2);
                m.y1 = y.y.x(), m.y2 = y.y.y(), m.flat = y.flat;
            }
        }
        const int id = static_cast<int>(params.size());
        params.push_back(m);
        edge_node.emplace(key, id);
        return id;
    };

    auto vertex_position = [&](int id) {
        const NodeParam& p = params[id];
        return place(p.station, p.theta, p.y1, p.y2);
    };

    SweptMesh mesh;
    std::vector<std::array<int, 10>> elements;
    std::vector<int> layers;
    elements.reserve(static_cast<size_t>(ns - 1) * section.triangles.size() * 3);
    static const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    for (int s = 0; s + 1 < ns; ++s) {
        for (auto tri : section.triangles) {
            // Rotate (keeping orientation) so that the smallest vertex index comes first.
            while (tri[0] != std::min({tri[0], tri[1], tri[2]})) std::rotate(tri.begin(), tri.begin() + 1, tri.end());
            const int lo = s * n2, hi = (s + 1) * n2;
            const int V1 = lo + tri[0], V2 = lo + tri[1], V3 = lo + tri[2];
            const int V4 = hi + tri[0], V5 = hi + tri[1], V6 = hi + tri[2];
            std::array<std::array<int, 4>, 3> tets;
            if (tri[1] < tri[2]) tets = {{{V1, V2, V3, V6}, {V1, V2, V6, V5}, {V1, V5, V6, V4}}};
            else tets = {{{V1, V2, V3, V5}, {V1, V5, V3, V6}, {V1, V5, V6, V4}}};
            for (auto& t : tets) {
                const Eigen::Vector3d x0 = vertex_position(t[0]), x1 = vertex_position(t[1]),
                                      x2 = vertex_position(t[2]), x3 = vertex_position(t[3]);
                if ((x1 - x0).dot((x2 - x0).cross(x3 - x0)) < 0) std::swap(t[1], t[2]);
                std::array<int, 10> e;
                for (int k = 0; k < 4; ++k) e[k] = t[k];
                for (int k = 0; k < 6; ++k) e[4 + k] = mid_node(t[edges[k][0]], t[edges[k][1]]);
                elements.push_back(e);
                layers.push_back(s);
            }
        }
    }

    const int n = static_cast<int>(params.size());
    mesh.nodes.resize(n, 3);
    mesh.theta.resize(n);
    mesh.rho.resize(n);
    mesh.psi.resize(n);
    if (map) mesh.flat.resize(n);
    for (int i = 0; i < n; ++i) {
        const NodeParam& p = params[i];
        mesh.nodes.row(i) = place(p.station, p.theta, p.y1, p.y2).transpose();
        mesh.theta(i) = p.theta;
        mesh.rho(i) = std::hypot(p.r1, p.r2);
        mesh.psi(i) = std::atan2(p.r2, p.r1);
        if (map) mesh.flat(i) = p.flat;
        if (std::abs(mesh.rho(i) - a) < ring_tol) mesh.surface.push_back(i);
    }
    mesh.elements.resize(static_cast<Eigen::Index>(elements.size()), 10);
    for (size_t e = 0; e < elements.size(); ++e)
        for (int k = 0; k < 10; ++k) mesh.elements(e, k) = elements[e][k];
    mesh.element_layer = Eigen::Map<Eigen::VectorXi>(layers.data(), static_cast<Eigen::Index>(layers.size()));
    mesh.stations = stations;
    mesh.radius = a;
    if (map)
        mesh.placement = [place, map](int station, double th, double y1, double y2) {
            const Eigen::Vector2d y = map(th, y1, y2).y;
            return place(station, th, y.x(), y.y());
        };
    else
        mesh.placement = place;
    return mesh;
}

int SweptMesh::nearest_surface_node(double th, double angle) const {
    if (!std::isfinite(th) || th < stations.front() - 1e-12 || th > stations.back() + 1e-12)
        throw InvalidParameter("theta", "must be in [" + std::to_string(stations.front()) + ", " +
                                            std::to_string(stations.back()) + "]");
    if (!std::isfinite(angle)) throw InvalidParameter("angle", "must be finite");
    const Eigen::Vector3d target = placement(-1, th, radius * std::cos(angle), radius * std::sin(angle));
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i : surface) {
        const double d = (nodes.row(i).transpose() - target).squaredNorm();
        if (d < best_d) best_d = d, best = i;
    }
    return best;
}

MeshStatistics check_mesh(const Tet10Mesh& mesh) {
    MeshStatistics st;
    st.nodes = mesh.node_count();
    st.elements = mesh.element_count();
    st.dofs = 3 * st.nodes;
    st.min_quality = std::numeric_limits<double>::infinity();
    st.max_quality = 0.0;
    st.min_jacobian_ratio = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> points;
    for (const auto& q : tet_rule_degree2()) points.push_back(q.xi);
    for (const auto& q : tet_rule_degree4()) points.push_back(q.xi);
    for (int k = 0; k < 10; ++k) points.push_back(tet10_node_coordinates().col(k));
    for (int e = 0; e < st.elements; ++e) {
        Tet10Nodes X;
        for (int k = 0; k < 10; ++k) X.col(k) = mesh.nodes.row(mesh.elements(e, k)).transpose();
        double jmin = std::numeric_limits<double>::infinity(), jmax = -jmin;
        for (const auto& xi : points) {
            const double j = tet10_jacobian(X, xi);
            jmin = std::min(jmin, j), jmax = std::max(jmax, j);
        }
        if (!(jmin > 0.0))
            throw SolverError("mesh: element " + std::to_string(e) + " has a non-positive Jacobian (" +
                              std::to_string(jmin) + ")");
        st.min_jacobian_ratio = std::min(st.min_jacobian_ratio, jmin / jmax);
        const double q = tet_quality(X);
        st.min_quality = std::min(st.min_quality, q), st.max_quality = std::max(st.max_quality, q);
    }
    return st;
}

SolidMesh build_solid_mesh(const SpringSpec& spec, const SolidMeshOptions& options_in) {
    spec.validate();
    options_in.validate();
    const Centerline line(spec);
    const double a = 0.5 * spec.wire_diameter, R = line.radius();
    SolidMeshOptions options = options_in;
    if (options.element_size > 0.0) {
        const double h = options.element_size;
        // In double first: a tiny element_size must not overflow the int casts.
        const double divisions = std::max(6.0, 6.0 * std::ceil(kPi * spec.wire_diameter / (6 * h)));
        const double segments = std::max(3.0, std::ceil(kTwoPi * R / h));
        options.element_size = 0.0;
        if (divisions > 600 || segments > 2000) {
            const double h_min = std::max(kPi * spec.wire_diameter / 600.0, kTwoPi * R / 2000.0);
            std::ostringstream msg;
            msg << "too small for this spring: " << h << " m needs section_divisions " << divisions
                << " (max 600) and segments_per_coil " << segments << " (max 2000); use at least " << h_min << " m";
            throw InvalidParameter("element_size", msg.str());
        }
        options.section_divisions = static_cast<int>(divisions);
        options.segments_per_coil = static_cast<int>(segments);
        options.validate();
    }

    // Stations: uniform within each constant-pitch zone, with a station at every zone boundary
    // and, for ground ends, at each end of the flats (the end zones are split there).
    std::vector<double> stations{0.0};
    std::vector<int> kink_station;  // stations where the pitch changes (mitre sections)
    const auto& segs = line.segments();
    const double phi_g = line.ground_end();
    for (size_t z = 0; z < segs.size(); ++z) {
        std::vector<double> bounds{segs[z].theta_begin, segs[z].theta_end};
        if (phi_g > 0.0 && z == 0) bounds.insert(bounds.begin() + 1, phi_g);
        if (phi_g > 0.0 && z + 1 == segs.size()) bounds.insert(bounds.begin() + 1, line.top_ground_begin());
        for (size_t b = 0; b + 1 < bounds.size(); ++b) {
            const double coils = (bounds[b + 1] - bounds[b]) / kTwoPi;
            const int n = std::max(1, static_cast<int>(std::lround(coils * options.segments_per_coil)));
            for (int k = 1; k <= n; ++k) stations.push_back(bounds[b] + (bounds[b + 1] - bounds[b]) * k / n);
        }
        if (z + 1 < segs.size()) kink_station.push_back(static_cast<int>(stations.size()) - 1);
    }
    // Mitre frames at the zone boundaries: binormal bisecting the two zones' binormals, scaled by
    // 1/cos(half the kink angle) so that both tubes' circular sections meet on the mitre plane.
    struct Mitre {
        Eigen::Vector3d binormal;
        double scale;
    };
    std::unordered_map<int, Mitre> mitres;
    for (size_t k = 0; k < kink_station.size(); ++k) {
        const double th = stations[kink_station[k]];
        const Frame before = line.frame(th - 1e-9 * (segs[k].theta_end - segs[k].theta_begin));
        const Frame after = line.frame(th + 1e-9 * (segs[k + 1].theta_end - segs[k + 1].theta_begin));
        const Eigen::Vector3d Bsum = before.binormal + after.binormal;
        const double cos_half = std::sqrt(0.5 * (1.0 + before.tangent.dot(after.tangent)));
        mitres[kink_station[k]] = {Bsum.normalized(), 1.0 / cos_half};
    }
    SweepPlacement place = [line, mitres](int station, double th, double y1, double y2) -> Eigen::Vector3d {
        const auto it = station >= 0 ? mitres.find(station) : mitres.end();
        const Eigen::Vector3d C = line.position(th);
        const Eigen::Vector3d N(-std::cos(th), -std::sin(th), 0.0);
        if (it != mitres.end()) return C + y1 * N + y2 * it->second.scale * it->second.binormal;
        const Frame f = line.frame(th);
        return C + y1 * f.normal + y2 * f.binormal;
    };

    // Size check before meshing (issue 20): about 8 TET10 nodes per section vertex and station
    // (vertices and mid-edge nodes), and per node about 16 kB for the mesh, the assembled K and M
    // (about 30 neighbour nodes x 9 entries each) and their copies: measured 13.7 kB per node of
    // address space at the peak of building the paper spring's medium mesh (24 307 nodes).
    {
        const double rings = options.section_divisions / 6;
        const double section_vertices = 1.0 + 3.0 * rings * (rings + 1.0) + 6.0 * rings * options.outer_ring_layers;
        const double nodes = 8.0 * section_vertices * static_cast<double>(stations.size());
        require_memory("mesh", 16000.0 * nodes,
                       "the solid mesh and its matrices (about " + std::to_string(static_cast<long long>(nodes)) +
                           " nodes)",
                       "use a coarser mesh: fewer section_divisions or segments_per_coil, or a larger element_size "
                       "(CLI: --mesh coarse)");
    }
    const SectionMesh section = disk_section(a, options);
    SolidMesh mesh;
    const bool flats = phi_g > 0.0 && options.grind_flats;
    const GroundFlats ground{a, phi_g, line.top_ground_begin(), spec.free_height, std::cos(line.helix_angle(0.0)), line};
    SectionMap map;
    if (flats) map = [ground](double th, double y1, double y2) { return ground.map(th, y1, y2); };
    static_cast<SweptMesh&>(mesh) = sweep_section(section, stations, place, map);
    if (flats)
        for (int i = 0; i < mesh.node_count(); ++i) {
            if (mesh.flat(i) < 0) mesh.bottom_flat.push_back(i);
            if (mesh.flat(i) > 0) mesh.top_flat.push_back(i);
        }

    // Seats by the canonical rule on the nearest centerline parameter.
    const double tol = 1e-9;
    const double bottom_end = line.bottom_end_zone_end(), top_begin = line.top_end_zone_begin();
    for (int i = 0; i < mesh.node_count(); ++i) {
        // Nodes well inside a zone have nearest_theta = their section's theta; skip the search there.
        const double th = mesh.theta(i);
        if (th > bottom_end + 0.5 && th < top_begin - 0.5) continue;
        const double t = line.nearest_theta(mesh.nodes.row(i).transpose());
        if (t <= bottom_end + tol) mesh.bottom_seat.push_back(i);
        if (t >= top_begin - tol) mesh.top_seat.push_back(i);
    }
    mesh.bottom_master = Eigen::Vector3d(0, 0, 0);
    mesh.top_master = Eigen::Vector3d(0, 0, spec.free_height);
    try {
        mesh.statistics = check_mesh(mesh);
    } catch (const SolverError& e) {
        // Valid options can still give folded elements: long elements along a strongly curved
        // wire against thin outer-ring layers, or (ground ends) the ridge where a flat meets the
        // round wire crossing elements obliquely (docs/solid.md, "Ground ends"). Either way the
        // mesh options are what to change.
        std::ostringstream msg;
        msg << "too coarse for this spring (" << e.what() << " at section_divisions " << options.section_divisions
            << ", segments_per_coil " << options.segments_per_coil << ", outer_ring_layers "
            << options.outer_ring_layers << "): ";
        if (flats)
            msg << "use a finer mesh (with the default outer ring, section_divisions >= 12 and segments_per_coil >= 8, "
                   "or 6 and >= 16, hold up to the largest ground_arc) or a smaller ground_arc";
        else
            msg << "use more segments_per_coil (elements shorter along the wire), fewer outer_ring_layers or a "
                   "larger outer_ring_fraction";
        throw InvalidParameter("mesh", msg.str());
    }
    return mesh;
}

SweptMesh straight_bar_mesh(double radius, double length, int layers, const SolidMeshOptions& options) {
    require_positive("radius", radius);
    require_positive("length", length);
    if (layers < 1) throw InvalidParameter("layers", "must be >= 1");
    std::vector<double> stations;
    for (int k = 0; k <= layers; ++k) stations.push_back(length * k / layers);
    // theta is z here; N = -x (so psi = 0 faces -x), B = y... keep a right-handed (N, B, t = z).
    SweepPlacement place = [](int, double z, double y1, double y2) -> Eigen::Vector3d {
        return {-y1, -y2, z};
    };
    return sweep_section(disk_section(radius, options), stations, place);
}

}  // namespace coilspring
