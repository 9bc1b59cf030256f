// Incompressible neo-Hookean membrane in closed-form plane stress (DESIGN §4), kept apart from the
// element assembly: the law maps the in-plane right Cauchy-Green tensor C (2x2, in an orthonormal
// frame of the reference triangle) to the second Piola-Kirchhoff stress S, the strain energy and
// the material tangent. Optional tension-field relaxation models wrinkling.
#pragma once

#include <Eigen/Dense>

namespace demfe::membrane_fe {

// How the law treats an in-plane compressive principal stress.
enum class Wrinkling {
  none,           // plain elastic law: compressive membrane stress is carried
  tension_field,  // tension-field theory: no compressive principal stress (wrinkled or slack)
};

// State of the membrane at a point under tension-field theory.
enum class MembraneState { taut, wrinkled, slack };

// Material tangent 2 dS_IJ/dC_KL, indexed (2I+J, 2K+L).
using MaterialTangent = Eigen::Matrix4d;

class NeoHookeanMembrane {
 public:
  // Throws std::invalid_argument naming shear_modulus if it is not positive.
  explicit NeoHookeanMembrane(double shear_modulus, Wrinkling wrinkling = Wrinkling::none);
  // Incompressible solid: mu = E/3 (nu = 1/2).
  static NeoHookeanMembrane from_young_modulus(double young_modulus, Wrinkling wrinkling = Wrinkling::none);

  double shear_modulus() const { return mu_; }
  Wrinkling wrinkling() const { return wrinkling_; }

  // Thickness stretch squared C33 = 1/det C (incompressibility, J = 1).
  static double c33(const Eigen::Matrix2d& C);

  // S [Pa]. Elastic law (Holzapfel, Nonlinear Solid Mechanics, §6.5, plane stress with the
  // pressure eliminated through S33 = 0): S = mu (I - C33 C^-1). With tension-field relaxation the
  // stress of a wrinkled point is the uniaxial state along the major principal direction N1 of C,
  // S = mu (1 - lambda1^-3) N1 N1^T, and a slack point (lambda1 <= 1) carries none.
  Eigen::Matrix2d second_piola_kirchhoff(const Eigen::Matrix2d& C) const;

  // Strain energy per unit reference volume [J/m^3]: W = (mu/2)(tr C + C33 - 3), or for a wrinkled
  // point the energy of the relaxed uniaxial state W = (mu/2)(lambda1^2 + 2/lambda1 - 3).
  double strain_energy_density(const Eigen::Matrix2d& C) const;

  // 2 dS/dC [Pa]. Elastic law: 2 mu C33 (Ci_IJ Ci_KL + (Ci_IK Ci_JL + Ci_IL Ci_JK)/2), Ci = C^-1.
  // Wrinkled points: the exact tangent of S = s(c1) N1 N1^T, c1 = lambda1^2, including the turn of
  // N1 with C: 2 s'(c1) N1N1 (x) N1N1 + 4 s/(c1 - c2) sym(N1N2) (x) sym(N1N2).
  MaterialTangent tangent(const Eigen::Matrix2d& C) const;

  // State, S [Pa] and W [J/m^3] of one point together, from a single principal decomposition of C
  // (the element force loop needs all three every step).
  struct Response {
    MembraneState state;
    Eigen::Matrix2d stress;
    double energy_density;
  };
  Response response(const Eigen::Matrix2d& C) const;

  // Taut, wrinkled or slack under the mixed criterion of tension-field theory (minor principal
  // stress of the elastic law, major principal stretch); always taut without relaxation.
  MembraneState state(const Eigen::Matrix2d& C) const;

 private:
  double mu_;
  Wrinkling wrinkling_;
};

}  // namespace demfe::membrane_fe
