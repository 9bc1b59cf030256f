#include "dem/step_loop.h"

#include <stdexcept>

namespace demfe::dem {

StepLoop::StepLoop(const std::vector<std::string>& phase_names) {
  for (const auto& n : phase_names) phases_.push_back(Phase{n, {}, 0.0, 0});
}

StepLoop::Phase& StepLoop::find(const std::string& name) {
  for (auto& p : phases_)
    if (p.name == name) return p;
  throw std::invalid_argument("StepLoop: no phase named '" + name + "'");
}

void StepLoop::attach(const std::string& phase, std::function<void()> hook) {
  find(phase).hooks.push_back(std::move(hook));
}

bool StepLoop::active(const std::string& phase) const {
  for (const auto& p : phases_)
    if (p.name == phase) return !p.hooks.empty();
  return false;
}

void StepLoop::step() {
  using clock = std::chrono::steady_clock;
  for (auto& p : phases_) {
    if (p.hooks.empty()) continue;
    const auto t0 = clock::now();
    for (auto& h : p.hooks) h();
    p.seconds += std::chrono::duration<double>(clock::now() - t0).count();
    ++p.calls;
  }
}

void StepLoop::add_time(const std::string& phase, double seconds) { find(phase).seconds += seconds; }

}  // namespace demfe::dem
