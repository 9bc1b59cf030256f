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

PrincipalFrame principal_frame(const Eigen::Matrix2d& C) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(C);
  return {eig.eigenvalues()(1), eig.eigenvalues()(0), eig.eigenvectors().col(1), eig.eigenvectors().col(0)};
}

// Uniaxial relaxed stress along N1, s(c1) = mu (1 - c1^-3/2), and its derivative ds/dc1.
double uniaxial_stress(double mu, double c1) { return mu * (1.0 - std::pow(c1, -1.5)); }
double uniaxial_stress_slope(double mu, double c1) { return 1.5 * mu * std::pow(c1, -2.5); }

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

MembraneState NeoHookeanMembrane::state(const Eigen::Matrix2d& C) const {
  if (wrinkling_ == Wrinkling::none) return MembraneState::taut;
  const PrincipalFrame pf = principal_frame(C);
  // Minor elastic principal stress S2 = mu (1 - C33/c2) >= 0 <=> c2 >= C33.
  if (pf.c2 >= c33(C)) return MembraneState::taut;
  // Uniaxial stress mu (1 - lambda1^-3) > 0 <=> lambda1 > 1.
  return pf.c1 > 1.0 ? MembraneState::wrinkled : MembraneState::slack;
}

Eigen::Matrix2d NeoHookeanMembrane::second_piola_kirchhoff(const Eigen::Matrix2d& C) const {
  switch (state(C)) {
    case MembraneState::taut:
      return mu_ * (Eigen::Matrix2d::Identity() - c33(C) * C.inverse());
    case MembraneState::wrinkled: {
      const PrincipalFrame pf = principal_frame(C);
      return uniaxial_stress(mu_, pf.c1) * pf.n1 * pf.n1.transpose();
    }
    case MembraneState::slack:
      break;
  }
  return Eigen::Matrix2d::Zero();
}

double NeoHookeanMembrane::strain_energy_density(const Eigen::Matrix2d& C) const {
  switch (state(C)) {
    case MembraneState::taut:
      return 0.5 * mu_ * (C.trace() + c33(C) - 3.0);
    case MembraneState::wrinkled: {
      const double lambda1 = std::sqrt(principal_frame(C).c1);
      return 0.5 * mu_ * (lambda1 * lambda1 + 2.0 / lambda1 - 3.0);
    }
    case MembraneState::slack:
      break;
  }
  return 0.0;
}

MaterialTangent NeoHookeanMembrane::tangent(const Eigen::Matrix2d& C) const {
  MaterialTangent D = MaterialTangent::Zero();
  switch (state(C)) {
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
      const PrincipalFrame pf = principal_frame(C);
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
