#include <fdem/base/parameter_tools.h>
#include <fdem/contact/parameters.h>

namespace fdem
{
  namespace Parameters
  {
    // ------------------------------------------------------------- contact
    void
    Contact::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("contact");
      prm.declare_entry("enable",
                        "false",
                        Patterns::Bool(),
                        "Contact between tets with a free face (boundary or "
                        "broken joint) that are not bonded by intact joints: "
                        "potential normal force (eq 2-5) and Coulomb "
                        "friction (eq 6-8) with each material's penalties "
                        "and fracture friction angle.");
      prm.declare_entry("search buffer",
                        "0",
                        Patterns::Double(0),
                        "Distance d_b added to the bounding boxes of the "
                        "broad phase; detection runs again when a node has "
                        "moved more than d_b / 2 since the last one. 0: a "
                        "fifth of the mean edge length. Units: m.");
      prm.leave_subsection();
    }

    void
    Contact::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("contact");
      enabled       = prm.get_bool("enable");
      search_buffer = prm.get_double("search buffer");
      prm.leave_subsection();
    }


    void
    ContactMaterial::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry(
        "fracture friction angle",
        "30",
        Patterns::Double(),
        "Friction angle of fractures (contact friction). Units: degrees.");
      prm.declare_entry("normal contact penalty",
                        "2000e9",
                        Patterns::Double(),
                        "Normal penalty p of the potential contact force eq "
                        "2-5; between two materials the smaller is used. "
                        "Across a broken joint it is lowered so that the "
                        "contact is as stiff as the joint was (p_f / h). "
                        "Units: Pa.");
      prm.declare_entry("tangential contact penalty",
                        "2000e9",
                        Patterns::Double(),
                        "Tangential penalty p_t of eq 6: the friction spring "
                        "of a contact is p_t S_B (S_B: the contact area). "
                        "Units: Pa/m.");
    }

    void
    ContactMaterial::parse_parameters(ParameterHandler &prm)
    {
      fracture_friction_angle    = prm.get_double("fracture friction angle");
      normal_contact_penalty     = prm.get_double("normal contact penalty");
      tangential_contact_penalty = prm.get_double("tangential contact penalty");
    }

    void
    ContactMaterial::check(const std::string &s) const
    {
      const std::string p = "Parameter '" + s + "/";
      require(fracture_friction_angle >= 0 && fracture_friction_angle < 90,
              p + "fracture friction angle' must lie in [0, 90) degrees.");
      require(normal_contact_penalty > 0,
              p + "normal contact penalty' must be positive.");
      require(tangential_contact_penalty >= 0,
              p + "tangential contact penalty' must be >= 0 (0: no "
                  "friction spring, no friction).");
    }
  } // namespace Parameters
} // namespace fdem
