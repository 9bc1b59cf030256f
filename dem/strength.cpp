#include "dem/strength.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace demfe::dem {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

double uniform_open01(Rng& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

StrengthDistributionKind strength_distribution_from_string(const std::string& name) {
  if (name == "single") return StrengthDistributionKind::single;
  if (name == "uniform range") return StrengthDistributionKind::uniform_range;
  if (name == "uniform cv") return StrengthDistributionKind::uniform_cv;
  if (name == "normal") return StrengthDistributionKind::normal;
  if (name == "weibull") return StrengthDistributionKind::weibull;
  throw std::invalid_argument("strength distribution '" + name +
                              "': expected single, uniform range, uniform cv, normal or weibull");
}

std::string to_string(StrengthDistributionKind kind) {
  switch (kind) {
    case StrengthDistributionKind::single: return "single";
    case StrengthDistributionKind::uniform_range: return "uniform range";
    case StrengthDistributionKind::uniform_cv: return "uniform cv";
    case StrengthDistributionKind::normal: return "normal";
    case StrengthDistributionKind::weibull: return "weibull";
  }
  return "?";
}

void StrengthDistribution::validate() const {
  if (!(weibull_modulus > 0.0) || !std::isfinite(weibull_modulus))
    throw std::invalid_argument("Weibull modulus = " + num(weibull_modulus) + ": expected > 0");
  if (!(half_range >= 0.0) || !std::isfinite(half_range))
    throw std::invalid_argument("strength half range = " + num(half_range) + ": expected >= 0");
  if (!(coefficient_of_variation >= 0.0) || !std::isfinite(coefficient_of_variation))
    throw std::invalid_argument("strength coefficient of variation = " +
                                num(coefficient_of_variation) + ": expected >= 0");
}

double StrengthDistribution::sample(double mean, Rng& rng) const {
  switch (kind) {
    case StrengthDistributionKind::single:
      return mean;
    case StrengthDistributionKind::uniform_range:
      return std::max(0.0, mean + half_range * (2.0 * uniform_open01(rng) - 1.0));
    case StrengthDistributionKind::uniform_cv: {
      // A uniform variable on [a, b] has standard deviation (b - a)/sqrt(12): the half-width
      // for a coefficient of variation cv is sqrt(3) cv mean.
      const double w = std::sqrt(3.0) * coefficient_of_variation * mean;
      return std::max(0.0, mean + w * (2.0 * uniform_open01(rng) - 1.0));
    }
    case StrengthDistributionKind::normal:
      for (;;) {
        // Box–Muller from two open-interval uniforms; negative strengths are redrawn.
        const double z = std::sqrt(-2.0 * std::log(uniform_open01(rng))) *
                         std::cos(2.0 * M_PI * uniform_open01(rng));
        const double v = mean * (1.0 + coefficient_of_variation * z);
        if (v >= 0.0) return v;
      }
    case StrengthDistributionKind::weibull: {
      // Survival probability P_s(s) = exp(-(s/s_0)^m) inverted: s = s_0 (-ln u)^(1/m), with the
      // scale s_0 = mean / Gamma(1 + 1/m) so that the mean is kept.
      const double m = weibull_modulus;
      const double scale = mean / std::tgamma(1.0 + 1.0 / m);
      return scale * std::pow(-std::log(uniform_open01(rng)), 1.0 / m);
    }
  }
  return mean;
}

SizeHardening size_hardening_from_string(const std::string& name) {
  if (name == "3/m") return SizeHardening::volume;
  if (name == "2/m") return SizeHardening::surface;
  if (name == "1/2") return SizeHardening::griffith;
  throw std::invalid_argument("size hardening '" + name + "': expected 3/m, 2/m or 1/2");
}

std::string to_string(SizeHardening law) {
  switch (law) {
    case SizeHardening::volume: return "3/m";
    case SizeHardening::surface: return "2/m";
    case SizeHardening::griffith: return "1/2";
  }
  return "?";
}

void GrainStrengthModel::validate() const {
  distribution.validate();
  if (!(q0 > 0.0) || !std::isfinite(q0))
    throw std::invalid_argument("grain strength q0 = " + num(q0) + " Pa: expected > 0");
  if (!(d0 > 0.0) || !std::isfinite(d0))
    throw std::invalid_argument("grain strength reference size d0 = " + num(d0) + " m: expected > 0");
  if (!(comminution_limit >= 0.0))
    throw std::invalid_argument("comminution limit = " + num(comminution_limit) + " m: expected >= 0");
}

double GrainStrengthModel::hardening_exponent() const {
  switch (hardening) {
    case SizeHardening::volume: return 3.0 / distribution.weibull_modulus;
    case SizeHardening::surface: return 2.0 / distribution.weibull_modulus;
    case SizeHardening::griffith: return 0.5;
  }
  return 0.0;
}

double GrainStrengthModel::characteristic(double d) const {
  return q0 * std::pow(d / d0, -hardening_exponent());
}

double GrainStrengthModel::mean(double d) const {
  return characteristic(d) * std::tgamma(1.0 + 1.0 / distribution.weibull_modulus);
}

double GrainStrengthModel::sample(double d, Rng& rng) const {
  if (d <= comminution_limit) return std::numeric_limits<double>::infinity();
  return distribution.sample(mean(d), rng);
}

}  // namespace demfe::dem
