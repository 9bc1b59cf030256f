// The oedometer program's stress-overshoot limit (coupling/load_program.h): a platen stress above
// overshoot_limit * max(target, increment) for hold_steps consecutive steps stops the run, naming
// the stage, the stresses and the knobs; a shorter excursion, or one just below it, does not. The
// platen forces are set by hand each step (no grains), so the stress the program reads is exact.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "coupling/load_program.h"
#include "dem/servo.h"
#include "dem/system.h"
#include "dem/walls.h"

using namespace demfe;

namespace {

constexpr double kArea = 1e-4;       // platen area [m^2]
constexpr double kHeight = 0.01;     // specimen height [m]
constexpr double kIncrement = 1e6;   // stage increment [Pa]
constexpr unsigned kHold = 50;       // hold steps

struct Platens {
  dem::System system;
  coupling::OedometerProgram program;
  explicit Platens(double overshoot_limit)
      : system({dem::Material{}}, dem::LinearSpring{}, dem::KernelSettings{}),
        program(0, 1, kArea, kHeight, settings(overshoot_limit), dem::ServoController{}) {
    dem::make_cylinder_container(system.walls(), 0.0, kHeight, 0.0, 0);
    system.set_time_step(1e-7);
  }
  static coupling::OedometerSettings settings(double overshoot_limit) {
    coupling::OedometerSettings s;
    s.stress_increment = kIncrement;
    s.maximum_stress = 3 * kIncrement;
    s.hold_steps = kHold;
    s.overshoot_limit = overshoot_limit;
    return s;
  }
  // One step of the program with both platens pressed by `sigma` [Pa].
  void step(double sigma) {
    auto& w = system.walls().planes;
    w[0].force = -sigma * kArea * w[0].normal;
    w[1].force = -sigma * kArea * w[1].normal;
    program.apply(system);
  }
};

std::string error_of(Platens& p, double sigma, unsigned steps) {
  try {
    for (unsigned k = 0; k < steps; ++k) p.step(sigma);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(OedometerOvershoot, SustainedOvershootStopsTheRunNamingStageStressAndKnobs) {
  Platens p(3.0);
  // Stage 1 (target 1 MPa): 3.5 MPa on both platens; the run stops at the kHold-th step, not before.
  EXPECT_EQ(error_of(p, 3.5e6, kHold - 1), "");
  const std::string what = error_of(p, 3.5e6, 1);
  EXPECT_NE(what.find("oedometer stage 1 (target 1e+06 Pa)"), std::string::npos) << what;
  EXPECT_NE(what.find("above 3 times 1e+06 Pa (Oedometer/stress overshoot limit) for 50 steps"), std::string::npos)
      << what;
  EXPECT_NE(what.find("sigma_top 3.5e+06 Pa"), std::string::npos) << what;
  // Both causes with their remedies: a platen too fast to stop, a cascade it cannot retreat from.
  EXPECT_NE(what.find("(lower Oedometer/max platen speed or raise Oedometer/max platen acceleration)"),
            std::string::npos) << what;
  EXPECT_NE(what.find("(raise Oedometer/max platen speed, lower Numerics/density scaling step)"), std::string::npos)
      << what;
}

TEST(OedometerOvershoot, ShortExcursionsAndStressesBelowTheLimitRunOn) {
  Platens p(3.0);
  // Excursions one step shorter than the hold, separated by one step below the limit, never add up.
  for (int round = 0; round < 5; ++round) {
    EXPECT_EQ(error_of(p, 3.5e6, kHold - 1), "");
    EXPECT_EQ(error_of(p, 2.0e6, 1), "");
  }
  // Just below the limit (0.3 %, far above the round-off of force / area) runs on for good.
  EXPECT_EQ(error_of(p, 2.99e6, 10 * kHold), "");
  EXPECT_EQ(p.program.stage(), "load 1/3 to 1e+06 Pa");
}

TEST(OedometerOvershoot, TheLimitScalesWithTheLargerOfTargetAndIncrement) {
  // Stage 3 (target 3 MPa): 3.5 MPa is above 3 times the increment but not 3 times the target.
  Platens p(3.0);
  EXPECT_EQ(error_of(p, 1e6, kHold), "");
  EXPECT_EQ(error_of(p, 2e6, kHold), "");
  EXPECT_EQ(p.program.stage(), "load 3/3 to 3e+06 Pa");
  EXPECT_EQ(error_of(p, 3.5e6, 10 * kHold), "");
  EXPECT_NE(error_of(p, 9.5e6, kHold).find("oedometer stage 3 (target 3e+06 Pa)"), std::string::npos);
}

TEST(OedometerOvershoot, ZeroTurnsTheLimitOff) {
  Platens p(0.0);
  EXPECT_EQ(error_of(p, 1e9, 10 * kHold), "");
}
