// Membrane parameters (ParameterHandler subsection "FE membrane") and VTU/PVD output.
#include <gtest/gtest.h>

#include <deal.II/base/parameter_handler.h>
#include <deal.II/grid/tria.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "membrane_fe/membrane.h"
#include "membrane_fe/output.h"
#include "membrane_fe/parameters.h"
#include "membrane_fe/sleeve.h"

using namespace demfe::membrane_fe;

TEST(MembraneParameters, DefaultsAndParsing) {
  dealii::ParameterHandler prm;
  MembraneParameters::declare(prm);
  MembraneParameters p = MembraneParameters::parse(prm);
  EXPECT_DOUBLE_EQ(p.young_modulus, 1.4e6);
  EXPECT_DOUBLE_EQ(p.thickness, 3e-4);
  EXPECT_DOUBLE_EQ(p.density, 1000.0);
  EXPECT_EQ(p.wrinkling, Wrinkling::tension_field);
  EXPECT_EQ(p.bending, Bending::none);
  EXPECT_EQ(p.pressure_load, PressureLoad::follower);
  EXPECT_EQ(p.axial_motion, AxialMotion::free);
  EXPECT_EQ(p.pressure_correction, PressureCorrection::none);
  std::istringstream in(
      "subsection FE membrane\n  set thickness = 5e-4\n  set wrinkling = none\n  set pressure load = dead\n"
      "  set damping = 300\n  set bending = discrete hinge\n  set axial motion = affine\n"
      "  set pressure correction = hoop tension\nend\n");
  prm.parse_input(in, "test.prm");
  p = MembraneParameters::parse(prm);
  EXPECT_DOUBLE_EQ(p.thickness, 5e-4);
  EXPECT_DOUBLE_EQ(p.damping, 300.0);
  EXPECT_EQ(p.wrinkling, Wrinkling::none);
  EXPECT_EQ(p.pressure_load, PressureLoad::dead);
  EXPECT_EQ(p.bending, Bending::discrete_hinge);
  EXPECT_EQ(p.axial_motion, AxialMotion::affine);
  EXPECT_EQ(p.pressure_correction, PressureCorrection::hoop_tension);
  EXPECT_DOUBLE_EQ(p.bending_stiffness(), p.young_modulus * 1.25e-10 / 9.0);  // E H^3/9, H = 5e-4 m
  std::istringstream membrane_tension("subsection FE membrane\n  set pressure correction = membrane tension\nend\n");
  prm.parse_input(membrane_tension, "test.prm");
  EXPECT_EQ(MembraneParameters::parse(prm).pressure_correction, PressureCorrection::membrane_tension);
}

TEST(MembraneParameters, RejectsBadValues) {
  dealii::ParameterHandler prm;
  MembraneParameters::declare(prm);
  prm.enter_subsection("FE membrane");
  EXPECT_ANY_THROW(prm.set("thickness", "-1"));
  EXPECT_ANY_THROW(prm.set("wrinkling", "sometimes"));
  EXPECT_ANY_THROW(prm.set("axial motion", "sideways"));
  EXPECT_ANY_THROW(prm.set("pressure correction", "some"));
  prm.set("thickness", "0");
  prm.leave_subsection();
  try {
    MembraneParameters::parse(prm);
    FAIL() << "zero thickness accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thickness"), std::string::npos) << e.what();
  }
  MembraneParameters p;
  p.damping = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  // The two relief criteria exclude each other; the message names both.
  MembraneParameters both;
  both.hoop_relief_stretch = 0.01;
  both.hoop_relief_tension = 0.02;
  try {
    both.validate();
    FAIL() << "two relief criteria accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("hoop relief stretch"), std::string::npos) << what;
    EXPECT_NE(what.find("hoop relief tension"), std::string::npos) << what;
  }
}

TEST(MembraneOutput, WritesVtuSeriesWithTheFields) {
  SleeveGeometry g;
  g.radius = 0.019;
  g.length = 0.04;
  g.element_size = 0.004;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  Membrane m(tria, MembraneParameters{});
  m.clamp_ring(0);
  m.clamp_ring(1);
  m.set_pressure([](double) { return -2.0e3; });
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "demfe_membrane_output_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  MembraneOutput out(m, dir.string());
  out.write(0.0);
  const double dt = 0.5 * m.stable_time_step();
  for (int k = 0; k < 50; ++k) m.step(k * dt, dt);
  // The output is written between steps: it shows the external (contact) forces that acted in
  // the last step, which the step has cleared from the coming step's sum.
  m.add_external_force(m.n_nodes() / 2, dealii::Tensor<1, 3>({0.0, 0.0, 1e-3}));
  m.step(50 * dt, dt);
  EXPECT_EQ(m.external_forces()[m.n_nodes() / 2][2], 0.0);
  EXPECT_EQ(m.last_step_external_forces()[m.n_nodes() / 2][2], 1e-3);
  const std::string last = out.write(51 * dt);
  EXPECT_EQ(std::filesystem::path(last).filename(), "membrane_00001.vtu");
  std::ifstream vtu(last);
  const std::string text((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  for (const char* field : {"displacement", "velocity", "external_force", "contact_pressure", "stretch_1",
                            "stretch_2", "thickness_stretch", "stress_1", "stress_2", "thickness", "tension_state",
                            "applied_pressure"})
    EXPECT_NE(text.find(std::string("Name=\"") + field + "\""), std::string::npos) << field;
  std::ifstream pvd(dir / "membrane.pvd");
  const std::string index((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
  EXPECT_NE(index.find("membrane_00000.vtu"), std::string::npos);
  EXPECT_NE(index.find("membrane_00001.vtu"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MembraneOutput, TriangleStateOfUniformInflation) {
  // Hoop stretch lambda, axial 1: stretches (lambda, 1, 1/lambda) and Cauchy hoop stress
  // lambda^2 S = mu (lambda^2 - lambda^-2), axial mu (1 - lambda^-2).
  SleeveGeometry g;
  g.radius = 0.019;
  g.length = 0.04;
  g.element_size = 0.004;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  MembraneParameters p;
  p.wrinkling = Wrinkling::none;
  Membrane m(tria, p);
  const double lambda = 1.3, mu = p.young_modulus / 3.0;
  std::vector<dealii::Point<3>> x = m.reference_positions();
  for (auto& point : x) point = dealii::Point<3>(lambda * point[0], lambda * point[1], point[2]);
  m.set_positions(x);
  const TriangleState s = triangle_state(m, 0);
  EXPECT_NEAR(s.stretch_1, lambda, 1e-12);
  EXPECT_NEAR(s.stretch_2, 1.0, 1e-12);
  EXPECT_NEAR(s.thickness_stretch, 1.0 / lambda, 1e-12);
  EXPECT_NEAR(s.stress_1 / (mu * (lambda * lambda - 1.0 / (lambda * lambda))), 1.0, 1e-10);
  EXPECT_NEAR(s.stress_2 / (mu * (1.0 - 1.0 / (lambda * lambda))), 1.0, 1e-10);
}
