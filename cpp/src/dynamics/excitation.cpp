// Prescribed scalar motions s(t) for the dynamics engine: sines and sweeps, stepped sine,
// sampled series (natural cubic spline).
#include <algorithm>
#include <cmath>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPi = 3.14159265358979323846;

void require_finite(const std::string& parameter, double value) {
    if (!std::isfinite(value)) throw InvalidParameter(parameter, "must be finite");
}
}  // namespace

SineExcitation::SineExcitation(Law law, double amplitude, double f_start, double f_end, double duration,
                               double offset, double fade_in)
    : law_(law), amplitude_(amplitude), f_start_(f_start), f_end_(law == Law::fixed ? f_start : f_end),
      duration_(duration), offset_(offset), fade_in_(fade_in), rate_(0.0) {
    require_finite("amplitude", amplitude);
    require_finite("preload", offset);
    require_positive("duration", duration);
    require_positive(law == Law::fixed ? "frequency" : "f_start", f_start);
    if (law != Law::fixed) require_positive("f_end", f_end);
    if (!std::isfinite(fade_in) || fade_in < 0.0 || fade_in > duration)
        throw InvalidParameter("fade_in", "must be in [0, duration] seconds");
    if (law == Law::linear) rate_ = (f_end_ - f_start_) / duration_;
    if (law == Law::log) rate_ = std::log(f_end_ / f_start_) / duration_;
}

double SineExcitation::frequency(double t) const {
    switch (law_) {
        case Law::fixed: return f_start_;
        case Law::linear: return f_start_ + rate_ * t;
        case Law::log: return f_start_ * std::exp(rate_ * t);
    }
    return f_start_;
}

double SineExcitation::phase(double t) const {
    switch (law_) {
        case Law::fixed: return f_start_ * t;
        case Law::linear: return f_start_ * t + 0.5 * rate_ * t * t;
        case Law::log:
            // f0 (e^{rt} - 1) / r, written with expm1 so that r -> 0 stays accurate.
            return rate_ == 0.0 ? f_start_ * t : f_start_ * std::expm1(rate_ * t) / rate_;
    }
    return 0.0;
}

MotionSample SineExcitation::at(double t) const {
    if (amplitude_ == 0.0) return {offset_, 0.0, 0.0};  // a constant (a ride's gravity): no sin, cos
    const double f = frequency(t);
    const double df = law_ == Law::fixed ? 0.0 : (law_ == Law::linear ? rate_ : rate_ * f);
    const double arg = kTwoPi * phase(t);
    const double sn = std::sin(arg), cs = std::cos(arg);
    const double w_omega = kTwoPi * f;
    // Carrier c = sin(2 pi phi): c' = 2 pi f cos, c'' = 2 pi f' cos - (2 pi f)^2 sin.
    const double c = sn, dc = w_omega * cs, ddc = kTwoPi * df * cs - w_omega * w_omega * sn;
    double w = 1.0, dw = 0.0, ddw = 0.0;
    if (fade_in_ > 0.0 && t < fade_in_) {
        const double a = kPi / (2.0 * fade_in_);
        const double st = std::sin(a * t), ct = std::cos(a * t);
        w = st * st;
        dw = 2.0 * a * st * ct;            // a sin(2 a t)
        ddw = 2.0 * a * a * (ct * ct - st * st);  // 2 a^2 cos(2 a t)
    }
    MotionSample m;
    m.value = offset_ + amplitude_ * w * c;
    m.velocity = amplitude_ * (dw * c + w * dc);
    m.acceleration = amplitude_ * (ddw * c + 2.0 * dw * dc + w * ddc);
    return m;
}

namespace {
// sin and cos of |x| <= 1 by their Taylor series, with as many terms as |x| needs: the first
// term left out is below 1e-18 (x^20 / 20! for |x| <= 1, x^16 / 16! for |x| <= 1/2, ...).
void small_sin_cos(double x, double& sn, double& cs) {
    // Horner in x^2 with the factors 1 / ((2k)(2k+1)) and 1 / ((2k-1)(2k)), k = 9 .. 1.
    static constexpr double kSin[9] = {1.0 / 342, 1.0 / 272, 1.0 / 210, 1.0 / 156, 1.0 / 110,
                                       1.0 / 72, 1.0 / 42, 1.0 / 20, 1.0 / 6};
    static constexpr double kCos[9] = {1.0 / 306, 1.0 / 240, 1.0 / 182, 1.0 / 132, 1.0 / 90,
                                       1.0 / 56, 1.0 / 30, 1.0 / 12, 1.0 / 2};
    const double a = std::abs(x), x2 = x * x;
    const int first = a <= 0.125 ? 4 : a <= 0.25 ? 3 : a <= 0.5 ? 2 : 0;  // 5, 6, 7 or 9 terms
    double s = 1.0, c = 1.0;
    // The Horner steps from `first` on, unrolled (a loop with a variable start costs as much as
    // the arithmetic here: two multiply-adds per term).
#define COILSPRING_TERM(k) s = 1.0 - x2 * s * kSin[k], c = 1.0 - x2 * c * kCos[k]
    switch (first) {
        case 0: COILSPRING_TERM(0); COILSPRING_TERM(1); [[fallthrough]];
        case 2: COILSPRING_TERM(2); [[fallthrough]];
        case 3: COILSPRING_TERM(3); [[fallthrough]];
        default: COILSPRING_TERM(4); COILSPRING_TERM(5); COILSPRING_TERM(6); COILSPRING_TERM(7); COILSPRING_TERM(8);
    }
#undef COILSPRING_TERM
    sn = x * s, cs = c;
}
}  // namespace

void SineExcitation::at_times(const double* t, int count, MotionSample* out) const {
    if (count <= 0) return;
    if (amplitude_ == 0.0) {
        Excitation::at_times(t, count, out);
        return;
    }
    const double t0 = t[0], f0 = frequency(t0);
    const double arg0 = kTwoPi * phase(t0);
    const double sn0 = std::sin(arg0), cs0 = std::cos(arg0);
    for (int i = 0; i < count; ++i) {
        const double dt = t[i] - t0;
        // The phase from t0, exactly as a difference of phi(t): f0 dt + rate dt^2 / 2 (linear),
        // f0 expm1(rate dt) / rate (log).
        double dphase = f0 * dt;
        if (law_ == Law::linear) dphase += 0.5 * rate_ * dt * dt;
        else if (law_ == Law::log && rate_ != 0.0) dphase = f0 * std::expm1(rate_ * dt) / rate_;
        const double delta = kTwoPi * dphase;
        if (!(std::abs(delta) <= 1.0) || (fade_in_ > 0.0 && t[i] < fade_in_)) {
            out[i] = at(t[i]);
            continue;
        }
        double sd, cd;
        small_sin_cos(delta, sd, cd);
        const double sn = sn0 * cd + cs0 * sd, cs = cs0 * cd - sn0 * sd;
        const double f = frequency(t[i]);
        const double df = law_ == Law::fixed ? 0.0 : (law_ == Law::linear ? rate_ : rate_ * f);
        const double w_omega = kTwoPi * f;
        out[i].value = offset_ + amplitude_ * sn;
        out[i].velocity = amplitude_ * w_omega * cs;
        out[i].acceleration = amplitude_ * (kTwoPi * df * cs - w_omega * w_omega * sn);
    }
}

double SineExcitation::max_frequency() const { return std::max(f_start_, f_end_); }
double SineExcitation::max_abs_value() const { return std::abs(offset_) + std::abs(amplitude_); }
std::vector<double> SineExcitation::breakpoints() const {
    if (fade_in_ > 0.0 && fade_in_ < duration_) return {fade_in_};
    return {};
}

SteppedSineExcitation::SteppedSineExcitation(double amplitude, std::vector<double> frequencies, double dwell,
                                             double offset)
    : amplitude_(amplitude), dwell_(dwell), offset_(offset), frequencies_(std::move(frequencies)) {
    require_finite("amplitude", amplitude);
    require_finite("preload", offset);
    require_positive("dwell", dwell);
    if (frequencies_.empty()) throw InvalidParameter("frequencies", "must hold at least one frequency > 0 Hz");
    for (double f : frequencies_) require_positive("frequencies", f);
    phase_start_.resize(frequencies_.size());
    double phi = 0.0;
    for (std::size_t k = 0; k < frequencies_.size(); ++k) {
        phase_start_[k] = phi;
        phi += frequencies_[k] * dwell_;
    }
}

std::size_t SteppedSineExcitation::step_at(double t) const {
    const double k = std::floor(t / dwell_);
    if (k <= 0.0) return 0;
    return std::min(static_cast<std::size_t>(k), frequencies_.size() - 1);
}

double SteppedSineExcitation::frequency(double t) const { return frequencies_[step_at(t)]; }
double SteppedSineExcitation::max_frequency() const {
    return *std::max_element(frequencies_.begin(), frequencies_.end());
}

MotionSample SteppedSineExcitation::at(double t) const {
    const std::size_t k = step_at(t);
    const double f = frequencies_[k];
    const double arg = kTwoPi * (phase_start_[k] + f * (t - dwell_ * static_cast<double>(k)));
    const double w = kTwoPi * f;
    MotionSample m;
    m.value = offset_ + amplitude_ * std::sin(arg);
    m.velocity = amplitude_ * w * std::cos(arg);
    m.acceleration = -amplitude_ * w * w * std::sin(arg);
    return m;
}

std::vector<double> SteppedSineExcitation::breakpoints() const {
    std::vector<double> b;
    for (std::size_t k = 1; k < frequencies_.size(); ++k) b.push_back(dwell_ * static_cast<double>(k));
    return b;
}

SampledExcitation::SampledExcitation(Eigen::VectorXd t, Eigen::VectorXd s) : t_(std::move(t)), s_(std::move(s)) {
    const Eigen::Index n = t_.size();
    if (n < 4) throw InvalidParameter("t", "needs at least 4 samples");
    if (s_.size() != n) throw InvalidParameter("s", "must have as many samples as t");
    if (!t_.allFinite()) throw InvalidParameter("t", "must be finite");
    if (!s_.allFinite()) throw InvalidParameter("s", "must be finite (no NaN)");
    if (t_(0) != 0.0) throw InvalidParameter("t", "must start at 0 s");
    for (Eigen::Index i = 1; i < n; ++i)
        if (!(t_(i) > t_(i - 1))) throw InvalidParameter("t", "must increase strictly");
    const double step = t_(n - 1) / static_cast<double>(n - 1);
    uniform_step_ = step;
    for (Eigen::Index i = 1; i < n && uniform_step_ > 0.0; ++i)
        if (std::abs(t_(i) - static_cast<double>(i) * step) > 1e-6 * step) uniform_step_ = 0.0;
    inverse_step_ = uniform_step_ > 0.0 ? 1.0 / uniform_step_ : 0.0;
    // Natural cubic spline: tridiagonal system for the knot curvatures (Thomas algorithm).
    curvature_ = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd diag(n), upper(n), rhs(n);
    diag(0) = 1.0, upper(0) = 0.0, rhs(0) = 0.0;
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
        const double h0 = t_(i) - t_(i - 1), h1 = t_(i + 1) - t_(i);
        const double lower = h0 / 6.0;
        double d = (h0 + h1) / 3.0;
        double r = (s_(i + 1) - s_(i)) / h1 - (s_(i) - s_(i - 1)) / h0;
        // eliminate the sub-diagonal
        const double factor = lower / diag(i - 1);
        d -= factor * upper(i - 1);
        r -= factor * rhs(i - 1);
        diag(i) = d, upper(i) = h1 / 6.0, rhs(i) = r;
    }
    diag(n - 1) = 1.0, rhs(n - 1) = 0.0;
    curvature_(n - 1) = 0.0;
    for (Eigen::Index i = n - 2; i >= 1; --i) curvature_(i) = (rhs(i) - upper(i) * curvature_(i + 1)) / diag(i);
    curvature_(0) = 0.0;
}

MotionSample SampledExcitation::at(double t) const {
    const Eigen::Index n = t_.size();
    const double* begin = t_.data();
    Eigen::Index i;
    if (uniform_step_ > 0.0 && t >= 0.0 && t < t_(n - 1)) {
        // The knot interval from the grid, then corrected to the last knot <= t: the same
        // interval as the binary search below, without it (a ride's profile has 1e5-1e6 knots).
        i = std::min<Eigen::Index>(static_cast<Eigen::Index>(t * inverse_step_), n - 2);
        while (i > 0 && t_(i) > t) --i;
        while (i + 1 < n && t_(i + 1) <= t) ++i;
    } else {
        i = std::upper_bound(begin, begin + n, t) - begin - 1;
    }
    i = std::clamp<Eigen::Index>(i, 0, n - 2);
    // One division per call: a ride asks for ~1.5 million samples, and divisions dominate.
    const double h = t_(i + 1) - t_(i), inv_h = 1.0 / h;
    const double a = (t_(i + 1) - t) * inv_h, b = (t - t_(i)) * inv_h;
    const double m0 = curvature_(i), m1 = curvature_(i + 1);
    MotionSample m;
    m.value = a * s_(i) + b * s_(i + 1) + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h * (1.0 / 6.0));
    m.velocity = (s_(i + 1) - s_(i)) * inv_h + (-(3.0 * a * a - 1.0) * m0 + (3.0 * b * b - 1.0) * m1) * (h * (1.0 / 6.0));
    m.acceleration = a * m0 + b * m1;
    return m;
}

double SampledExcitation::max_abs_value() const {
    // The spline can overshoot the samples a little; a margin keeps this an upper bound in practice.
    return 1.5 * s_.cwiseAbs().maxCoeff();
}

double SampledExcitation::max_frequency() const {
    double h_min = INFINITY;
    for (Eigen::Index i = 1; i < t_.size(); ++i) h_min = std::min(h_min, t_(i) - t_(i - 1));
    return 0.5 / h_min;
}

}  // namespace coilspring
