#include <deal.II/base/exceptions.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/parameter_tools.h>
#include <fdem/simulator/parameters.h>

#include <filesystem>
#include <sstream>

namespace fdem
{
  namespace Parameters
  {
    namespace
    {
      constexpr std::array<const char *, 3> physics_names = {
        {"mechanical", "thermal", "thermo-mechanical"}};
    } // namespace

    // ------------------------------------------------------------ material
    void
    Material::declare_parameters(ParameterHandler &prm)
    {
      Body::declare_parameters(prm);
      MechanicalMaterial::declare_parameters(prm);
      ContactMaterial::declare_parameters(prm);
      ThermalMaterial::declare_parameters(prm);
      ExpansionMaterial::declare_parameters(prm);
    }

    void
    Material::parse_parameters(ParameterHandler &prm)
    {
      body.parse_parameters(prm);
      mechanics.parse_parameters(prm);
      contact.parse_parameters(prm);
      thermal.parse_parameters(prm);
      expansion.parse_parameters(prm);
    }

    void
    Material::check(const std::string &section) const
    {
      body.check(section);
      mechanics.check(section);
      contact.check(section);
      thermal.check(section);
      expansion.check(section);
    }

    // ---------------------------------------------------------- checkpoint
    void
    Checkpointing::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("checkpoint");
      prm.declare_entry("interval",
                        "0",
                        Patterns::Integer(0),
                        "Steps between checkpoints (coupled steps in coupled "
                        "runs, mechanical or heat steps otherwise); 0: none. "
                        "A checkpoint holds the whole state of the run: "
                        "'fdem-tm3d case.prm --resume' continues from the "
                        "newest one in the output folder. Units: steps.");
      prm.declare_entry("wall interval",
                        "0",
                        Patterns::Double(0),
                        "Wall-clock time between checkpoints; 0: none. "
                        "Units: minutes.");
      prm.declare_entry("keep",
                        "2",
                        Patterns::Integer(1),
                        "How many of the newest checkpoints are kept; older "
                        "ones are removed. Units: none.");
      prm.leave_subsection();
    }

    void
    Checkpointing::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("checkpoint");
      interval      = prm.get_integer("interval");
      wall_interval = prm.get_double("wall interval");
      keep          = prm.get_integer("keep");
      prm.leave_subsection();
    }

    // -------------------------------------------------------------- counts
    BlockCounts
    BlockCounts::from_text(const std::string &text)
    {
      BlockCounts c;
      c.materials =
        std::max(1u, count_numbered_subsections(text, "", "material"));
      c.boundaries =
        std::max(1u,
                 count_numbered_subsections(text, "boundary conditions", "bc"));
      c.thermal_boundaries = std::max(
        1u,
        count_numbered_subsections(text, "thermal boundary conditions", "bc"));
      // material ids are stored in a byte, and so are the condition slots
      // (the boundary slots, then one per fixed or moved material)
      require(c.materials <= 256,
              "Subsection 'material " + std::to_string(c.materials - 1) +
                "': material ids go from 0 to 255.");
      require(c.boundaries <= 128 && c.thermal_boundaries <= 256,
              "Subsection 'boundary conditions/bc N': at most 128 "
              "mechanical and 256 thermal boundary conditions (N from 0).");
      return c;
    }

    // ----------------------------------------------------------------- all
    void
    All::declare_parameters(ParameterHandler &prm, const BlockCounts &counts)
    {
      prm.declare_entry("number of threads",
                        "0",
                        Patterns::Integer(0),
                        "The most threads of the time loop; 0 uses all cores "
                        "(or OMP_NUM_THREADS). The run times its steps with "
                        "one thread and with these, now and then, and keeps "
                        "the faster. Results do not depend on it.");
      Mesh::declare_parameters(prm);
      Grains::declare_parameters(prm);
      GrainBoundary::declare_parameters(prm);
      Time::declare_parameters(prm);
      Mechanics::declare_parameters(prm);
      Contact::declare_parameters(prm);
      declare_numbered_blocks<Material>(prm, "", "material", counts.materials);
      declare_numbered_blocks<Boundary>(prm,
                                        "boundary conditions",
                                        "bc",
                                        counts.boundaries);
      Output::declare_parameters(prm);
      prm.declare_entry("physics",
                        "mechanical",
                        Patterns::Selection(selection_names(physics_names)),
                        "What the run solves: the FDEM mechanics, heat "
                        "conduction alone, or both coupled by the thermal "
                        "stress (Fig. 8).");
      Coupling::declare_parameters(prm);
      Heat::declare_parameters(prm);
      declare_numbered_blocks<ThermalBoundary>(prm,
                                               "thermal boundary conditions",
                                               "bc",
                                               counts.thermal_boundaries);
      Monitors::declare_parameters(prm);
      Checkpointing::declare_parameters(prm);
    }

    void
    All::parse_parameters(ParameterHandler  &prm,
                          const std::string &input_directory,
                          const BlockCounts &counts)
    {
      n_threads = prm.get_integer("number of threads");
      mesh.parse_parameters(prm, input_directory);
      grains.parse_parameters(prm);
      grain_boundary.parse_parameters(prm);
      time.parse_parameters(prm);
      mechanics.parse_parameters(prm);
      contact.parse_parameters(prm);
      parse_numbered_blocks(prm, "", "material", counts.materials, materials);
      parse_numbered_blocks(
        prm, "boundary conditions", "bc", counts.boundaries, boundaries);
      output.parse_parameters(prm);
      physics = to_enum<Physics>(prm.get("physics"), physics_names);
      coupling.parse_parameters(prm);
      heat.parse_parameters(prm);
      parse_numbered_blocks(prm,
                            "thermal boundary conditions",
                            "bc",
                            counts.thermal_boundaries,
                            thermal_boundaries);
      monitors.parse_parameters(prm);
      checkpoint.parse_parameters(prm);
    }

    void
    All::check() const
    {
      mesh.check();
      grains.check();
      if (grains.enabled())
        {
          grain_boundary.check();
          for (const unsigned int m : grains.minerals)
            require(m < materials.size(),
                    "Parameter 'grains/minerals' names material " +
                      std::to_string(m) + ", but the file has no 'material " +
                      std::to_string(m) +
                      "' block: add one with the mineral's properties.");
        }
      time.check();
      for (unsigned int m = 0; m < materials.size(); ++m)
        materials[m].check("material " + std::to_string(m));
      for (unsigned int b = 0; b < boundaries.size(); ++b)
        boundaries[b].check("boundary conditions/bc " + std::to_string(b));
      output.check();
      heat.check();
      for (unsigned int b = 0; b < thermal_boundaries.size(); ++b)
        thermal_boundaries[b].check("thermal boundary conditions/bc " +
                                    std::to_string(b));
      check_across_blocks();
    }

    void
    All::check_across_blocks() const
    {
      // each block's check against the blocks it needs, for the physics
      // that reads them
      if (physics == Physics::mechanical)
        for (unsigned int m = 0; m < materials.size(); ++m)
          require(materials[m].mechanics.modulus_factor == "1",
                  "Parameter 'material " + std::to_string(m) +
                    "/young's modulus factor' makes E depend on the "
                    "temperature, which a mechanical run does not have: set "
                    "'physics = thermo-mechanical' or remove the entry.");
      if (physics != Physics::thermal)
        mechanics.check(contact.enabled);
      if (physics != Physics::mechanical)
        heat.check(thermal_boundaries);
      coupling.check(physics == Physics::thermo_mechanical,
                     contact.enabled,
                     heat);
    }

    void
    All::cover_material_ids(const unsigned int n)
    {
      if (materials.size() < n)
        materials.resize(n, default_block<Material>());
    }

    std::string
    override_text(const std::string &assignment)
    {
      const auto        eq = assignment.find('=');
      const std::string path =
        dealii::Utilities::trim(assignment.substr(0, eq));
      const auto parts = dealii::Utilities::split_string_list(path, '/');
      require(eq != std::string::npos && !parts.empty() &&
                !parts.back().empty(),
              "Option --set '" + assignment +
                "': write 'path/entry=value', for example --set "
                "\"mechanics/mass damping=2e4\" (the path is the "
                "subsections of the entry, separated by '/').");
      std::string text;
      for (unsigned int i = 0; i + 1 < parts.size(); ++i)
        text += "subsection " + parts[i] + "\n";
      text += "set " + parts.back() + " = " +
              dealii::Utilities::trim(assignment.substr(eq + 1)) + "\n";
      for (unsigned int i = 0; i + 1 < parts.size(); ++i)
        text += "end\n";
      return text;
    }

    All
    All::from_string(const std::string              &text,
                     const std::string              &directory,
                     const std::vector<std::string> &overrides)
    {
      std::vector<std::string> override_texts;
      std::string              all_text = text;
      for (const auto &o : overrides)
        {
          override_texts.push_back(override_text(o));
          all_text += "\n" + override_texts.back();
        }
      // the numbered blocks the file and the overrides set
      const BlockCounts counts = BlockCounts::from_text(all_text);
      ParameterHandler  prm;
      declare_parameters(prm, counts);
      try
        {
          prm.parse_input_from_string(text);
        }
      catch (const dealii::ExceptionBase &e)
        {
          throw InputError(
            "Cannot read the parameters: " + clean_message(e.what()) +
            " Run 'fdem-tm3d --print-parameters' for the list "
            "of parameters, their types and ranges.");
        }
      for (unsigned int i = 0; i < overrides.size(); ++i)
        try
          {
            prm.parse_input_from_string(override_texts[i]);
          }
        catch (const dealii::ExceptionBase &e)
          {
            throw InputError("Option --set '" + overrides[i] +
                             "': " + clean_message(e.what()) +
                             " Run 'fdem-tm3d --print-parameters' for the list "
                             "of parameters, their types and ranges.");
          }
      All all;
      all.parse_parameters(prm, directory, counts);
      all.check();
      all.overrides = overrides;
      all.warnings  = entries_set_twice(text);
      std::ostringstream in_effect;
      prm.print_parameters(in_effect, ParameterHandler::ShortPRM);
      all.parameters_in_effect = in_effect.str();
      return all;
    }

    All
    All::from_file(const std::string              &file_name,
                   const std::vector<std::string> &overrides)
    {
      const std::string text = read_text_file(file_name);
      if (dealii::Utilities::trim(text).empty())
        throw InputError(file_name +
                         ": the parameter file is empty (run 'fdem-tm3d "
                         "--print-parameters' for what it can set).");
      const auto dir = std::filesystem::path(file_name).parent_path().string();
      try
        {
          return from_string(text, dir.empty() ? "." : dir, overrides);
        }
      catch (const InputError &e)
        {
          throw InputError(file_name + ": " + e.what());
        }
    }
  } // namespace Parameters
} // namespace fdem
