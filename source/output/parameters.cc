#include <fdem/base/parameter_tools.h>
#include <fdem/output/parameters.h>

namespace fdem
{
  namespace Parameters
  {
    namespace
    {
      constexpr std::array<const char *, 2> field_formats = {{"vtu", "hdf5"}};
      constexpr std::array<const char *, 3> compressions  = {
         {"fast", "default", "small"}};
    } // namespace

    void
    Monitors::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("monitors");
      prm.declare_entry("points",
                        "",
                        Patterns::Anything(),
                        "Named points 'name: x, y, z; name2: x, y, z' (m) "
                        "where the fields are recorded in monitors.csv.");
      prm.declare_entry("interval",
                        "100",
                        Patterns::Integer(1),
                        "Steps between rows of monitors.csv (coupled steps in "
                        "thermo-mechanical runs).");
      prm.declare_entry("cylinder axis",
                        "",
                        Patterns::Anything(),
                        "A point on and the direction of an axis, 'x, y, z, "
                        "dx, dy, dz' (m): the stress is also written as radial "
                        "and tangential components about it. Empty: none.");
      prm.declare_entry("stress",
                        "element",
                        Patterns::Selection("element|recovered"),
                        "The stress a monitor reports: 'element', the "
                        "constant stress of the tet that holds the point, or "
                        "'recovered', the recovered nodal stress (the "
                        "volume-weighted mean of the bonded tets around each "
                        "vertex) interpolated linearly in that tet.");
      prm.leave_subsection();
    }

    void
    Monitors::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("monitors");
      names.clear();
      points.clear();
      for (const auto &entry :
           dealii::Utilities::split_string_list(prm.get("points"), ';'))
        {
          const auto colon = entry.find(':');
          require(colon != std::string::npos,
                  "Parameter 'monitors/points': entry '" + entry +
                    "' must read 'name: x, y, z'.");
          const auto c = parse_doubles(entry.substr(colon + 1),
                                       3,
                                       "monitors/points (" + entry + ")");
          names.push_back(dealii::Utilities::trim(entry.substr(0, colon)));
          points.emplace_back(c[0], c[1], c[2]);
        }
      interval    = prm.get_integer("interval");
      recovered   = prm.get("stress") == "recovered";
      cylindrical = !prm.get("cylinder axis").empty();
      if (cylindrical)
        {
          const auto a   = parse_doubles(prm.get("cylinder axis"),
                                       6,
                                       "monitors/cylinder axis");
          axis_point     = dealii::Point<3>(a[0], a[1], a[2]);
          axis_direction = dealii::Tensor<1, 3>({a[3], a[4], a[5]});
          require(axis_direction.norm() > 0,
                  "Parameter 'monitors/cylinder axis': the direction is zero.");
          axis_direction /= axis_direction.norm();
        }
      prm.leave_subsection();
    }

    // -------------------------------------------------------------- output
    void
    Output::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("output");
      prm.declare_entry("directory",
                        "output",
                        Patterns::Anything(),
                        "Folder for all output (created if missing); relative "
                        "to the current working directory.");
      prm.declare_entry("vtu interval",
                        "0",
                        Patterns::Double(0),
                        "Simulated time between VTU snapshots (mechanical time "
                        "in mechanical runs, thermal time in heat and coupled "
                        "runs, which can also count steps: heat/output "
                        "interval, coupling/output interval); 0 writes the "
                        "first and the last state only. Units: s.");
      prm.declare_entry("field format",
                        "vtu",
                        Patterns::Selection(selection_names(field_formats)),
                        "vtu: solution_NNNNN.vtu and cracks_NNNNN.vtu, listed "
                        "in solution.pvd and cracks.pvd; hdf5: the same "
                        "snapshots as .h5 files (HDF5), listed in "
                        "solution.xdmf and cracks.xdmf, in double precision "
                        "and uncompressed (larger than the compressed VTU: "
                        "2.0 MB against 0.54 MB per snapshot of the default "
                        "example), one file written by all processes at once. "
                        "ParaView opens the .pvd or the .xdmf files (XDMF "
                        "reader).");
      prm.declare_entry(
        "vtu compression",
        "default",
        Patterns::Selection(selection_names(compressions)),
        "The zlib level of the VTU snapshots' data (the values are the "
        "same): fast (level 1), default (level 6), small (level 9). "
        "Measured on a 140,000-tet box, two snapshots and four statistics "
        "rows: 1.58 s and 7.4 MB (fast), 2.37 s and 5.6 MB (default), 4.12 s "
        "and 5.4 MB (small).");
      prm.declare_entry("statistics interval",
                        "100",
                        Patterns::Integer(1),
                        "Steps between rows of statistics.csv.");
      prm.declare_entry("progress interval",
                        "10",
                        Patterns::Double(0),
                        "Wall-clock time between progress lines on the "
                        "screen. Units: s.");
      prm.declare_entry("recovered stress",
                        "false",
                        Patterns::Bool(),
                        "Also write the recovered nodal stress to the "
                        "solution snapshots (recovered_stress_xx ... and "
                        "recovered_max_principal_stress): at each tet corner "
                        "the volume-weighted mean of the stress of the tets "
                        "bonded to it at its vertex.");
      prm.leave_subsection();
    }

    void
    Output::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("output");
      directory    = prm.get("directory");
      vtu_interval = prm.get_double("vtu interval");
      field_format =
        to_enum<FieldFormat>(prm.get("field format"), field_formats);
      vtu_compression =
        to_enum<VtuCompression>(prm.get("vtu compression"), compressions);
      statistics_interval = prm.get_integer("statistics interval");
      progress_interval   = prm.get_double("progress interval");
      recovered_stress    = prm.get_bool("recovered stress");
      prm.leave_subsection();
    }

    void
    Output::check() const
    {
      require(!directory.empty(), "Parameter 'output/directory' is empty.");
    }
  } // namespace Parameters
} // namespace fdem
