#ifndef fdem_contact_parameters_h
#define fdem_contact_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// Contact between tets that broke apart (subsection "contact").
    struct Contact
    {
      bool   enabled;
      double search_buffer; ///< m; 0: automatic

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// The contact's entries of a material block (subsection "material N"):
    /// penalties and the friction of fractures.
    struct ContactMaterial
    {
      double fracture_friction_angle;    ///< degrees
      double normal_contact_penalty;     ///< Pa
      double tangential_contact_penalty; ///< Pa/m

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
    };
  } // namespace Parameters
} // namespace fdem

#endif
