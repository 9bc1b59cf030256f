#include "membrane_fe/neo_hookean.h"

#include "membrane_fe/format_number.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace demfe::membrane_fe {

namespace {

// Principal values c2 <= c1 of C and the matching unit vectors N2, N1.
struct PrincipalFrame {
  double c1, c2;
  Eigen::Vector2d n1, n2;
};

// Closed form for the symmetric positive definite C = [a b; b d] (an iterative solver here cost a
// third of a coupled run): c1 = m + h with m = (a + d)/2, h = sqrt(((a - d)/2)^2 + b^2), and
// c2 = det C / c1, which unlike m - h keeps its digits when c2 << c1. Both (h + (a - d)/2, b) and
// (b, h - (a - d)/2) solve (C - c1 I) N1 = 0; the one whose large entry adds two non-negative
// numbers is taken, so no digits cancel. Equal principal values (h = 0) make any N1 right.
PrincipalFrame principal_frame(const Eigen::Matrix2d& C) {
  const double a = C(0, 0), b = 0.5 * (C(0, 1) + C(1, 0)), d = C(1, 1);
  const double half_difference = 0.5 * (a - d);
  const double h = std::sqrt(half_difference * half_difference + b * b);
  const double c1 = 0.5 * (a + d) + h;
  Eigen::Vector2d n1 = half_difference >= 0.0 ? Eigen::Vector2d(h + half_difference, b)
                                              : Eigen::Vector2d(b, h - half_difference);
  const double length = n1.norm();
  n1 = length > 0.0 ? Eigen::Vector2d(n1 / length) : Eigen::Vector2d(1.0, 0.0);
  return {c1, (a * d - b * b) / c1, n1, Eigen::Vector2d(-n1.y(), n1.x())};
}

// Uniaxial relaxed stress along N1, s(c1) = mu (1 - c1^-3/2), and its derivative ds/dc1.
double uniaxial_stress(double mu, double c1) { return mu * (1.0 - 1.0 / (c1 * std::sqrt(c1))); }
double uniaxial_stress_slope(double mu, double c1) { return 1.5 * mu / (c1 * c1 * std::sqrt(c1)); }

}  // namespace

NeoHookeanMembrane::NeoHookeanMembrane(double shear_modulus, Wrinkling wrinkling)
    : mu_(shear_modulus), wrinkling_(wrinkling) {
  if (!(shear_modulus > 0.0) || !std::isfinite(shear_modulus))
    throw std::invalid_argument("shear_modulus must be positive, got " + format_number(shear_modulus));
}

NeoHookeanMembrane NeoHookeanMembrane::from_young_modulus(double young_modulus, Wrinkling wrinkling) {
  if (!(young_modulus > 0.0) || !std::isfinite(young_modulus))
    throw std::invalid_argument("young_modulus must be positive, got " + format_number(young_modulus));
  return NeoHookeanMembrane(young_modulus / 3.0, wrinkling);
}

double NeoHookeanMembrane::c33(const Eigen::Matrix2d& C) { return 1.0 / C.determinant(); }

namespace {

// The mixed criterion of tension-field theory: the minor elastic principal stress
// S2 = mu (1 - C33/c2) >= 0 <=> c2 >= C33 (taut); else the uniaxial stress mu (1 - lambda1^-3) > 0
// <=> lambda1 > 1 (wrinkled); else slack.
MembraneState classify(const PrincipalFrame& pf, double c33) {
  if (pf.c2 >= c33) return MembraneState::taut;
  return pf.c1 > 1.0 ? MembraneState::wrinkled : MembraneState::slack;
}

}  // namespace

NeoHookeanMembrane::Response NeoHookeanMembrane::response(const Eigen::Matrix2d& C) const {
  const double c33_of_c = c33(C);
  const auto taut = [&] {
    return Response{MembraneState::taut, mu_ * (Eigen::Matrix2d::Identity() - c33_of_c * C.inverse()),
                    0.5 * mu_ * (C.trace() + c33_of_c - 3.0)};
  };
  if (wrinkling_ == Wrinkling::none) return taut();
  const PrincipalFrame pf = principal_frame(C);
  switch (classify(pf, c33_of_c)) {
    case MembraneState::taut:
      return taut();
    case MembraneState::wrinkled: {
      const double lambda1 = std::sqrt(pf.c1);
      return {MembraneState::wrinkled, uniaxial_stress(mu_, pf.c1) * pf.n1 * pf.n1.transpose(),
              0.5 * mu_ * (pf.c1 + 2.0 / lambda1 - 3.0)};
    }
    case MembraneState::slack:
      break;
  }
  return {MembraneState::slack, Eigen::Matrix2d::Zero(), 0.0};
}

MembraneState NeoHookeanMembrane::state(const Eigen::Matrix2d& C) const { return response(C).state; }

Eigen::Matrix2d NeoHookeanMembrane::second_piola_kirchhoff(const Eigen::Matrix2d& C) const {
  return response(C).stress;
}

double NeoHookeanMembrane::strain_energy_density(const Eigen::Matrix2d& C) const {
  return response(C).energy_density;
}

MaterialTangent NeoHookeanMembrane::tangent(const Eigen::Matrix2d& C) const {
  MaterialTangent D = MaterialTangent::Zero();
  const PrincipalFrame pf = wrinkling_ == Wrinkling::none ? PrincipalFrame{} : principal_frame(C);
  switch (wrinkling_ == Wrinkling::none ? MembraneState::taut : classify(pf, c33(C))) {
    case MembraneState::taut: {
      const Eigen::Matrix2d Ci = C.inverse();
      const double k = 2.0 * mu_ * c33(C);
      for (int I = 0; I < 2; ++I)
        for (int J = 0; J < 2; ++J)
          for (int K = 0; K < 2; ++K)
            for (int L = 0; L < 2; ++L)
              D(2 * I + J, 2 * K + L) =
                  k * (Ci(I, J) * Ci(K, L) + 0.5 * (Ci(I, K) * Ci(J, L) + Ci(I, L) * Ci(J, K)));
      break;
    }
    case MembraneState::wrinkled: {
      const Eigen::Matrix2d n1n1 = pf.n1 * pf.n1.transpose();
      const Eigen::Matrix2d n1n2 = 0.5 * (pf.n1 * pf.n2.transpose() + pf.n2 * pf.n1.transpose());
      // d(N1 N1^T) = 2 sym(N1 N2^T) (N2 . dC N1)/(c1 - c2): first-order perturbation of N1.
      const double a = 2.0 * uniaxial_stress_slope(mu_, pf.c1);
      const double b = 4.0 * uniaxial_stress(mu_, pf.c1) / (pf.c1 - pf.c2);
      for (int I = 0; I < 2; ++I)
        for (int J = 0; J < 2; ++J)
          for (int K = 0; K < 2; ++K)
            for (int L = 0; L < 2; ++L)
              D(2 * I + J, 2 * K + L) = a * n1n1(I, J) * n1n1(K, L) + b * n1n2(I, J) * n1n2(K, L);
      break;
    }
    case MembraneState::slack:
      break;
  }
  return D;
}

}  // namespace demfe::membrane_fe
