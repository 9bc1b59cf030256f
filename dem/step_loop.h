// A time step as a fixed, ordered list of named phases (the shape of LAMMPS' Verlet loop).
//
// The list of phase names is fixed when the loop is made; a scene attaches a hook only to the
// phases its effects need. Phases without a hook are skipped and report zero time, so the
// per-phase timing shows both what each active effect costs and that inactive ones cost nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace demfe::dem {

class StepLoop {
 public:
  struct Phase {
    std::string name;
    std::vector<std::function<void()>> hooks;
    double seconds = 0.0;     // accumulated wall time [s]
    std::uint64_t calls = 0;  // steps in which the phase ran
  };

  explicit StepLoop(const std::vector<std::string>& phase_names);

  // Appends a hook to the named phase; throws std::invalid_argument for an unknown name.
  void attach(const std::string& phase, std::function<void()> hook);

  // Runs every phase that has hooks, in order, timing each.
  void step();

  // Adds time spent outside step() (setup, output at the end) to a phase.
  void add_time(const std::string& phase, double seconds);

  const std::vector<Phase>& phases() const { return phases_; }
  // Accumulated times and calls of a previous part of the run (resume): a list of
  // (seconds, calls) per phase, in order; entries beyond the phase count are ignored.
  std::vector<std::pair<double, std::uint64_t>> timings() const;
  void set_timings(const std::vector<std::pair<double, std::uint64_t>>& timings);
  bool active(const std::string& phase) const;

 private:
  Phase& find(const std::string& name);
  std::vector<Phase> phases_;
};

}  // namespace demfe::dem
