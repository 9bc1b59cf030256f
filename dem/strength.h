// Strength distributions (DESIGN §3 "Particle breakage", "Bonds"): one sampling code for grain
// strengths and bond strengths, seeded and reproducible across platforms.
//
// A distribution is described by its kind and shape; sample(mean) draws a value with the given
// mean, so that a size-dependent grain strength and a bond strength use the same code.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace demfe::dem {

// The random engine of the DEM (seeded by the scene). Uniform numbers are made from its raw
// 64-bit output by our own conversion, so a seed gives the same strengths on every platform.
using Rng = std::mt19937_64;

// Uniform on the open interval (0, 1): 53 random bits, offset by half a unit.
double uniform_open01(Rng& rng);

enum class StrengthDistributionKind {
  single,        // every value equals the mean
  uniform_range, // uniform on [mean - half_range, mean + half_range], cut at 0
  uniform_cv,    // uniform with coefficient of variation cv: half-width sqrt(3) cv mean, cut at 0
  normal,        // normal with coefficient of variation cv, negative draws redrawn
  weibull,       // Weibull of modulus m, scale mean / Gamma(1 + 1/m)
};

// Parses "single", "uniform range", "uniform cv", "normal", "weibull"; throws
// std::invalid_argument naming the value otherwise.
StrengthDistributionKind strength_distribution_from_string(const std::string& name);
std::string to_string(StrengthDistributionKind kind);

struct StrengthDistribution {
  StrengthDistributionKind kind = StrengthDistributionKind::weibull;
  double weibull_modulus = 3.3;           // m [-] (weibull)
  double half_range = 0.0;                // uniform_range: half-width, units of the strength
  double coefficient_of_variation = 0.0;  // uniform_cv, normal [-]

  // Throws std::invalid_argument when the shape parameters are out of range.
  void validate() const;
  // One value with the given mean (mean >= 0; units of the strength).
  double sample(double mean, Rng& rng) const;
};

// Size hardening of grain strength: the 37 % strength scales as q_0(d) = q_0 (d/d_0)^(-b).
enum class SizeHardening {
  volume,   // b = 3/m: flaws distributed in the volume (Weibull statistics)
  surface,  // b = 2/m: flaws on the surface
  griffith, // b = 1/2: Griffith's crack-size scaling
};
SizeHardening size_hardening_from_string(const std::string& name);  // "3/m", "2/m", "1/2"
std::string to_string(SizeHardening law);

// Grain strengths against the octahedral shear stress q (DESIGN §3): Weibull of modulus m with
// 37 % value q_0(d) = q_0 (d/d_0)^(-b); alternative distributions have the Weibull mean
// q_m(d) = q_0(d) Gamma(1 + 1/m). Grains with d <= comminution_limit never break.
struct GrainStrengthModel {
  StrengthDistribution distribution;  // its weibull_modulus is m
  double q0 = 37.5e6;                 // 37 % strength at the reference size [Pa]
  double d0 = 2e-3;                   // reference size [m]
  SizeHardening hardening = SizeHardening::volume;
  double comminution_limit = 0.0;     // [m]; 0: no limit

  void validate() const;
  double hardening_exponent() const;   // b [-]
  double characteristic(double d) const;  // q_0(d) [Pa]
  double mean(double d) const;            // q_m(d) [Pa]
  // A strength for a grain of diameter d [m]: +infinity at or below the comminution limit.
  double sample(double d, Rng& rng) const;
};

}  // namespace demfe::dem
