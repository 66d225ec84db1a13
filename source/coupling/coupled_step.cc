#include <fdem/base/wall_clock.h>
#include <fdem/coupling/coupled_step.h>

#include <algorithm>
#include <ostream>

namespace fdem
{
  CoupledStep::CoupledStep(const Parameters::Coupling &coupling,
                           const bool                  steady,
                           ExplicitSolver             &mechanics,
                           HeatSolver                 &heat,
                           ThermalLoad                &thermal_load,
                           CrackConduction            *crack_conduction,
                           const FDEMModel            &model,
                           Counters                   &counters,
                           std::ostream               &log)
    : coupling(coupling)
    , steady(steady)
    , mechanics(mechanics)
    , heat(heat)
    , thermal_load(thermal_load)
    , crack_conduction(crack_conduction)
    , model(model)
    , count(counters)
    , log(log)
  {
  }

  void
  CoupledStep::advance()
  {
    const auto timed = [this](const unsigned int part, const auto &work) {
      const double start = wall_seconds();
      work();
      wall[part].second += wall_seconds() - start;
    };
    timed(0, [&]() {
      if (crack_conduction) // the pairs' forces: each from its owner
        crack_conduction->update(model,
                                 *mechanics.contact(),
                                 mechanics.n_broken(true));
      if (steady)
        heat.solve_steady();
      else
        heat.advance();
      heat.check_finite();
    });
    mechanics.start_coupled_step(steady ? count.n_coupled + 1 : heat.step);
    timed(1, [&]() { apply_thermal_load(); });
    timed(2, [&]() {
      count.n_mech_last = relax_mechanics();
      mechanics.check_stability();
    });
    count.n_mech_total += count.n_mech_last;
    ++count.n_coupled;
  }

  void
  CoupledStep::apply_thermal_load()
  {
    thermal_load.apply(mechanics);
  }

  unsigned int
  CoupledStep::relax_mechanics()
  {
    const auto  &c = coupling;
    unsigned int n = 0;
    while (n < c.mechanical_steps)
      {
        mechanics.advance();
        ++n;
        if (c.kinetic_tolerance > 0 && n % c.check_interval == 0)
          {
            const Energies e = mechanics.energies(); // collective
            count.last_kinetic_ratio =
              e.kinetic / std::max(e.strain + e.joint_elastic, 1e-300);
            if (count.last_kinetic_ratio < c.kinetic_tolerance)
              break;
          }
      }
    // what the heat and the crack conduction read: the breaks (the damage
    // stays with each joint's processes; a checkpoint makes the whole state
    // whole)
    mechanics.synchronize_breaks();
    return n;
  }

  void
  CoupledStep::check_settled()
  {
    if (!coupling.stop_when_settled || steady)
      return;
    const auto         &c      = coupling;
    auto               &s      = mechanics;
    const std::uint64_t broken = s.n_broken();
    auto               &l      = count;
    const bool          softer = s.damage_grew(); // collective
    if (softer || broken != l.broken_seen ||
        heat.temperature_rate() > c.settled_temperature_rate)
      {
        l.settled_for = 0;
        l.broken_seen = broken;
        return;
      }
    ++l.settled_for;
    // the energies cost about a mechanical step: checked every 100
    if (l.settled_for < c.settled_steps || l.settled_for % 100 != 0)
      return;
    const Energies e = s.energies(); // collective, whole state not needed
    const double   ratio =
      e.kinetic / std::max(e.strain + e.joint_elastic, 1e-300);
    if (ratio >= c.settled_kinetic_ratio)
      return;
    l.settled = 1;
    log << "Settled at coupled step " << heat.step << " (t = " << heat.time
        << " s): no joint has softened further or broken for " << l.settled_for
        << " coupled steps, no temperature changes faster "
        << "than " << heat.temperature_rate() << " degC/s and kinetic / "
        << "elastic energy is " << ratio
        << "; stopping here ('coupling/stop when settled')." << std::endl;
  }

  bool
  CoupledStep::finished(const double end_time) const
  {
    return steady ? count.n_coupled >= 1 :
                    heat.time >= end_time * (1 - 1e-12) || count.settled;
  }

  unsigned long
  CoupledStep::step() const
  {
    return steady ? count.n_coupled : heat.step;
  }

  double
  CoupledStep::time() const
  {
    return heat.time;
  }
} // namespace fdem
