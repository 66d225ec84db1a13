#include "steppers.h"

#include <algorithm>
#include <cstdint>
#include <ostream>
#include <sstream>

namespace fdem
{
  namespace
  {
    /// "broken joints: N mode I, ..." for the closing summary.
    std::string
    broken_text(const ExplicitSolver &s)
    {
      const auto &b    = s.broken_count;
      std::string text = "broken joints: " + std::to_string(b[1]) +
                         " mode I, " + std::to_string(b[2]) + " mode II, " +
                         std::to_string(b[3]) + " mode I-II";
      if (s.mass_scaled())
        {
          std::ostringstream m;
          m << "; mass scaling added " << 100 * s.added_mass_fraction()
            << "% of the mass";
          text += m.str();
        }
      return text;
    }

    /// The FDEM mechanics alone: steps to 'time/end time'.
    class MechanicalStepper : public Stepper
    {
    public:
      explicit MechanicalStepper(const StepperContext &c)
        : Stepper("step",
                  c.parameters.time.end_time,
                  c.parameters.output.statistics_interval,
                  c.parameters.monitors.interval,
                  SnapshotSchedule(c.parameters.output.vtu_interval, 0))
        , c(c)
        , s(*c.mechanics)
      {
      }

      void
      advance() override
      {
        s.advance();
      }
      bool
      finished() const override
      {
        const auto &t = c.parameters.time;
        return s.time >= t.end_time * (1 - 1e-12) ||
               (t.max_steps > 0 && s.step >= t.max_steps);
      }
      double
      time() const override
      {
        return s.time;
      }
      unsigned long
      step() const override
      {
        return s.step;
      }
      // no row or snapshot of an unstable state
      void
      write_statistics() override
      {
        s.check_stability();
        c.output.write_statistics(s);
        c.output.write_new_events(s);
      }
      void
      write_monitors() override
      {
        s.check_stability();
        c.output.write_monitors(s.time, s.step, &s, nullptr);
      }
      void
      write_snapshot() override
      {
        s.check_stability();
        c.output.write_snapshot(s.time, s.step, c.model, &s, nullptr);
      }
      bool
      has_breaks() const override
      {
        return true;
      }
      unsigned int
      broken() const override
      {
        return s.n_broken();
      }
      void
      summary() override
      {
        s.check_stability();
        c.log << "Done: " << s.step << " steps, t = " << s.time << " s; "
              << broken_text(s) << std::endl;
      }

    private:
      const StepperContext c;
      ExplicitSolver      &s;
    };

    /// Heat conduction alone: heat steps to 'heat/end time'.
    class HeatStepper : public Stepper
    {
    public:
      explicit HeatStepper(const StepperContext &c)
        : Stepper("heat step",
                  c.parameters.heat.end_time,
                  c.parameters.heat.statistics_interval,
                  c.parameters.monitors.interval,
                  SnapshotSchedule(c.parameters.output.vtu_interval,
                                   c.parameters.heat.output_interval))
        , c(c)
        , h(*c.heat)
      {
      }

      // the whole field is checked after every step: a NaN from a
      // boundary function is caught before any file is written with it
      void
      advance() override
      {
        h.advance();
        h.check_finite();
      }
      bool
      finished() const override
      {
        return h.time >= c.parameters.heat.end_time * (1 - 1e-12);
      }
      double
      time() const override
      {
        return h.time;
      }
      unsigned long
      step() const override
      {
        return h.step;
      }
      void
      write_statistics() override
      {
        c.output.write_heat_statistics(h);
      }
      void
      write_monitors() override
      {
        c.output.write_monitors(h.time, h.step, nullptr, &h);
      }
      void
      write_snapshot() override
      {
        c.output.write_snapshot(h.time, h.step, nullptr, nullptr, &h);
      }
      void
      summary() override
      {
        c.log << "Done: " << h.step << " heat steps, t = " << h.time
              << " s; stored heat " << h.stored_heat() << " J" << std::endl;
      }

    private:
      const StepperContext c;
      HeatSolver          &h;
    };

    /// The coupled step of Fig. 8 (CoupledStep), with its rows: the
    /// coupled-step row, the heat's and the mechanics' statistics.
    class CoupledStepper : public Stepper
    {
    public:
      explicit CoupledStepper(const StepperContext &c)
        : Stepper("coupled step",
                  c.parameters.heat.end_time,
                  c.parameters.heat.statistics_interval,
                  c.parameters.monitors.interval,
                  SnapshotSchedule(c.parameters.output.vtu_interval,
                                   c.parameters.coupling.output_interval))
        , c(c)
        , s(*c.mechanics)
        , h(*c.heat)
        , coupled(*c.coupled)
        , counters(coupled.counters())
        , mech_at_start(counters.n_mech_total) // > 0 when resumed
      {
      }

      void
      advance() override
      {
        coupled.advance();
        c.output.write_new_events(s);
        coupled.check_settled();
      }
      bool
      finished() const override
      {
        return coupled.finished(c.parameters.heat.end_time);
      }
      double
      time() const override
      {
        return coupled.time();
      }
      unsigned long
      step() const override
      {
        return coupled.step();
      }
      void
      write_statistics() override
      {
        if (counters.n_coupled > 0)
          c.output.write_coupled_step(step(),
                                      h.time,
                                      counters.n_mech_last,
                                      counters.last_kinetic_ratio,
                                      s.softening_joints(), // collective
                                      s);
        c.output.write_heat_statistics(h);
        c.output.write_statistics(s);
      }
      void
      write_monitors() override
      {
        c.output.write_monitors(h.time, step(), &s, &h);
      }
      void
      write_snapshot() override
      {
        c.output.write_snapshot(h.time, step(), c.model, &s, &h);
      }
      bool
      has_breaks() const override
      {
        return true;
      }
      unsigned int
      broken() const override
      {
        return s.n_broken();
      }
      void
      summary() override
      {
        c.log << "Done: " << step() << " coupled steps, "
              << counters.n_mech_total << " mechanical steps, t = " << h.time
              << " s; " << broken_text(s) << std::endl;
        if (c.crack_conduction)
          c.log << "Cracks: " << h.n_thermal_nodes() - c.n_vertex_nodes
                << " thermal nodes split off, "
                << c.crack_conduction->touching() << " broken joints touching, "
                << h.crack_heat() << " J crossed cracks; " << h.sub_steps()
                << " explicit heat sub-steps per step" << std::endl;
      }
      std::vector<std::pair<std::string, double>>
      parts() const override
      {
        const auto &p = coupled.parts();
        return {p.begin(), p.end()};
      }
      void
      after_loop() override
      {
        c.log << "Mechanics: " << counters.n_mech_total << " steps, "
              << 1e3 * coupled.parts()[2].second /
                   std::max<std::uint64_t>(counters.n_mech_total -
                                             mech_at_start,
                                           1)
              << " ms per mechanical step" << std::endl;
      }

    private:
      const StepperContext         c;
      ExplicitSolver              &s;
      HeatSolver                  &h;
      CoupledStep                 &coupled;
      const CoupledStep::Counters &counters;
      const std::uint64_t          mech_at_start;
    };
  } // namespace

  std::unique_ptr<Stepper>
  make_stepper(const StepperContext &context)
  {
    if (context.coupled)
      return std::make_unique<CoupledStepper>(context);
    if (context.mechanics)
      return std::make_unique<MechanicalStepper>(context);
    return std::make_unique<HeatStepper>(context);
  }
} // namespace fdem
