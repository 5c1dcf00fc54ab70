// The body's ride: each channel a sum of sinusoids whose powers follow the displacement
// spectrum of a damped oscillator driven by white noise, sampled once and interpolated (the
// sensor asks for a pose at every firing).
#include "ndtslam/sim/ride.hpp"

#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/city.hpp"

namespace ndtslam::sim {

namespace {

constexpr int kComponents = 48;
constexpr double kLowest = 0.05, kHighest = 12.0;  // Hz
constexpr double kStep = 0.1;                      // s: the reference's step, which the rates are of

// The oscillator's displacement power at frequency f (white-noise force, unit gain at rest).
double oscillatorPower(double f, const RideConfig& c) {
    const double r = f / c.frequency_hz, d = 2.0 * c.damping * r;
    return 1.0 / ((1.0 - r * r) * (1.0 - r * r) + d * d);
}

// A rate averaged over a step of kStep keeps sinc^2 of each component's power.
double stepAverageGain(double f) {
    const double x = kPi * f * kStep;
    return x < 1e-9 ? 1.0 : (std::sin(x) / x) * (std::sin(x) / x);
}

struct Channel {
    std::vector<double> frequency, amplitude, phase;
};

// Amplitudes scaled so that the channel's rate, averaged over a step, has RMS `rate_rms`.
Channel drawChannel(const RideConfig& c, double rate_rms, Rng& rng) {
    Channel ch;
    const double ratio = std::log(kHighest / kLowest) / kComponents;
    double rate_power = 0.0;
    for (int i = 0; i < kComponents; ++i) {
        const double f0 = kLowest * std::exp(ratio * i), f1 = f0 * std::exp(ratio);
        const double f = f0 * std::exp(ratio * rng.uniform());
        const double a = std::sqrt(2.0 * oscillatorPower(f, c) * (f1 - f0));
        const double w = 2.0 * kPi * f;
        rate_power += 0.5 * (a * w) * (a * w) * stepAverageGain(f);
        ch.frequency.push_back(f);
        ch.amplitude.push_back(a);
        ch.phase.push_back(rng.uniform(0.0, 2.0 * kPi));
    }
    const double k = rate_power > 0.0 ? rate_rms / std::sqrt(rate_power) : 0.0;
    for (double& a : ch.amplitude) a *= k;
    return ch;
}

double channelAt(const Channel& ch, double t) {
    double v = 0.0;
    for (std::size_t i = 0; i < ch.frequency.size(); ++i)
        v += ch.amplitude[i] * std::sin(2.0 * kPi * ch.frequency[i] * t + ch.phase[i]);
    return v;
}

}  // namespace

Ride::Ride(const RideConfig& c, double duration, std::uint64_t seed) {
    if (!(c.scale >= 0.0 && c.scale <= 5.0)) throw Error("--ride", "must be 0-5 (1: KITTI 00's ride)");
    if (!(c.full_speed > 0.0 && c.frequency_hz > 0.0 && c.damping > 0.0))
        throw Error("sim ride", "needs a positive full speed, frequency and damping");
    if (c.scale == 0.0) return;
    Rng rng(hash64(seed, 0x72696465));  // "ride": a stream of its own, the city's untouched
    const Channel roll = drawChannel(c, deg2rad(c.roll_rate_deg), rng);
    const Channel pitch = drawChannel(c, deg2rad(c.pitch_rate_deg), rng);
    const std::size_t n = std::size_t(std::ceil(std::max(0.0, duration) / kSampleStep)) + 2;
    roll_pitch_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double t = double(k) * kSampleStep;
        roll_pitch_[k] = {channelAt(roll, t), channelAt(pitch, t)};
    }
    scale_ = c.scale, full_speed_ = c.full_speed;
}

Eigen::Isometry3d Ride::pose(double t, double speed) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    if (roll_pitch_.empty() || !(speed > 0.0)) return T;
    const double u = std::clamp(t / kSampleStep, 0.0, double(roll_pitch_.size() - 1));
    const std::size_t k = std::min(std::size_t(u), roll_pitch_.size() - 2);
    const double f = u - double(k);
    const double gain = scale_ * std::min(1.0, speed / full_speed_);
    const Eigen::Vector2d v = gain * ((1.0 - f) * roll_pitch_[k] + f * roll_pitch_[k + 1]);
    T.linear() = (Eigen::AngleAxisd(v.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(v.x(), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    return T;
}

}  // namespace ndtslam::sim
