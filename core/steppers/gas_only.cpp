// A single-phase gas flow (a scene with an enabled [gas] and no particles):
// the stepper is the gas solver alone (core/gas/gas_solver.hpp), advanced once
// per DT. Host code: with the default backend its cell loops run on Kokkos'
// default host space, with "serial" on the calling thread.
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {
namespace {

class GasOnlySimulation final : public Simulation {
 public:
  GasOnlySimulation(const Scene& s, bool parallel)
      : gas_(s.gas, s.domain.width, s.domain.height, s.time.dt, s.effects.g(), parallel),
        backend_(parallel ? "host" : "serial"), dim_(s.dimension), probes_(s.probes) {
    stages_["gas"] = StageStat{};
  }
  void advance() override {
    const auto a = std::chrono::steady_clock::now();
    gas_.step();
    StageStat& st = stages_["gas"];
    st.calls += 1;
    st.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  }
  double time() const override { return gas_.time(); }
  long step() const override { return gas_.step_count(); }
  Ledger ledger() override {
    Ledger l;
    l.time = gas_.time();
    for (const ProbeSpec& pr : probes_) l.probe_values.push_back(probe_value(gas_, pr));
    return l;
  }
  HostParticles snapshot() const override {
    HostParticles p;
    p.dimension = dim_;
    return p;
  }
  const std::map<std::string, StageStat>& stages() const override { return stages_; }
  long particle_count() const override { return 0; }
  long substeps_done() const override { return 0; }
  std::size_t bytes() const override { return gas_.bytes(); }
  std::string backend() const override { return backend_; }
  const GasSolver* gas() const override { return &gas_; }
  void save_state(StateWriter& w) const override { gas_.save_state(w); }
  void restore_state(const StateReader& r) override { gas_.restore_state(r); }

 private:
  GasSolver gas_;
  std::string backend_;
  int dim_;
  std::vector<ProbeSpec> probes_;
  std::map<std::string, StageStat> stages_;
};

}  // namespace

std::unique_ptr<Simulation> make_gas_only(const Scene& s, bool parallel) {
  try {
    return std::make_unique<GasOnlySimulation>(s, parallel);
  } catch (const std::invalid_argument& e) {  // the parser checks the same first
    throw SceneError(s.path + ": " + e.what());
  }
}

}  // namespace dpm
