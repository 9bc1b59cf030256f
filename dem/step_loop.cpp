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
  // One clock reading per phase: a phase ends where the next begins (the skipped phases between
  // them cost a test each). Two readings per phase added 3 % to a step of 155 grains
  // (docs/performance.md, "The scene's loop against the bare kernel").
  auto t = clock::now();
  for (auto& p : phases_) {
    if (p.hooks.empty()) continue;
    for (auto& h : p.hooks) h();
    const auto t_end = clock::now();
    p.seconds += std::chrono::duration<double>(t_end - t).count();
    t = t_end;
    ++p.calls;
  }
}

void StepLoop::add_time(const std::string& phase, double seconds) { find(phase).seconds += seconds; }

std::vector<std::pair<double, std::uint64_t>> StepLoop::timings() const {
  std::vector<std::pair<double, std::uint64_t>> t;
  for (const auto& ph : phases_) t.emplace_back(ph.seconds, ph.calls);
  return t;
}

void StepLoop::set_timings(const std::vector<std::pair<double, std::uint64_t>>& timings) {
  for (std::size_t k = 0; k < timings.size() && k < phases_.size(); ++k) {
    phases_[k].seconds = timings[k].first;
    phases_[k].calls = timings[k].second;
  }
}

}  // namespace demfe::dem
