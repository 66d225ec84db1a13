#ifndef fdem_simulator_parameters_h
#define fdem_simulator_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <fdem/contact/parameters.h>
#include <fdem/coupling/parameters.h>
#include <fdem/discretization/parameters.h>
#include <fdem/mechanics/parameters.h>
#include <fdem/mesh/parameters.h>
#include <fdem/output/parameters.h>
#include <fdem/thermal/parameters.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// What a run solves.
    enum class Physics
    {
      mechanical,
      thermal,
      thermo_mechanical
    };

    /**
     * One material block (subsection "material N", N the material id): each
     * module declares and parses its own entries of the shared block.
     */
    struct Material
    {
      Body               body;
      MechanicalMaterial mechanics;
      ContactMaterial    contact;
      ThermalMaterial    thermal;
      ExpansionMaterial  expansion;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
    };

    /// When the run writes checkpoints (subsection "checkpoint").
    struct Checkpointing
    {
      unsigned int interval;      ///< steps (coupled steps in coupled runs)
      double       wall_interval; ///< minutes
      unsigned int keep;          ///< newest checkpoints kept

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// How many numbered blocks of each kind the parameter tree has.
    struct BlockCounts
    {
      unsigned int materials  = 1; ///< 'material N'
      unsigned int boundaries = 1; ///< 'boundary conditions/bc N'
      unsigned int thermal_boundaries =
        1; ///< 'thermal boundary conditions/bc N'

      /// As many as @p text sets (at least one of each).
      static BlockCounts
      from_text(const std::string &text);
    };

    /**
     * The parameter tree of a run: the top-level entries and each module's
     * blocks, which the modules declare, parse and check themselves.
     */
    struct All
    {
      Mesh                         mesh;
      Grains                       grains;
      GrainBoundary                grain_boundary;
      Time                         time;
      Mechanics                    mechanics;
      Contact                      contact;
      std::vector<Material>        materials; ///< indexed by material id
      std::vector<Boundary>        boundaries;
      Output                       output;
      unsigned int                 n_threads;
      Physics                      physics;
      Coupling                     coupling;
      Heat                         heat;
      std::vector<ThermalBoundary> thermal_boundaries;
      Monitors                     monitors;
      Checkpointing                checkpoint;

      /// The command-line overrides ('path/entry=value') that were applied.
      std::vector<std::string> overrides;
      /// Every entry with the value in effect, as a .prm text.
      std::string parameters_in_effect;
      /// What the run warns of at the start (entries set twice).
      std::vector<std::string> warnings;

      static void
      declare_parameters(dealii::ParameterHandler &prm,
                         const BlockCounts        &counts = BlockCounts());
      void
      parse_parameters(dealii::ParameterHandler &prm,
                       const std::string        &input_directory,
                       const BlockCounts        &counts);
      void
      check() const;
      /// The checks that span blocks (part of check()): each block's
      /// check handed the other blocks it needs.
      void
      check_across_blocks() const;

      /// Read, parse and check a .prm file, then apply the overrides
      /// 'path/entry=value' (throws InputError).
      static All
      from_file(const std::string              &file_name,
                const std::vector<std::string> &overrides = {});
      /// Parse and check .prm text (tests; relative paths to @p directory).
      static All
      from_string(const std::string              &text,
                  const std::string              &directory = ".",
                  const std::vector<std::string> &overrides = {});

      /// Materials 0 to @p n - 1: ids that no block sets take the defaults.
      void
      cover_material_ids(unsigned int n);

      /// One part of every material, in the order of material ids.
      template <typename Part>
      std::vector<Part>
      material_parts(Part Material::*part) const
      {
        std::vector<Part> parts;
        for (const auto &m : materials)
          parts.push_back(m.*part);
        return parts;
      }
    };

    /// The text of a parameter file that sets one entry: 'a/b/entry=value'
    /// becomes 'subsection a / subsection b / set entry = value / end / end'
    /// (InputError if @p assignment is not of that form).
    std::string
    override_text(const std::string &assignment);
  } // namespace Parameters
} // namespace fdem

#endif
