#ifndef fdem_base_parameter_tools_h
#define fdem_base_parameter_tools_h

#include <deal.II/base/parameter_handler.h>

#include <fdem/base/exceptions.h>

#include <array>
#include <map>
#include <string>
#include <vector>

/**
 * @file
 * The helpers every module's parameter block uses: checked number lists,
 * the refusal of bad values with a message that names the parameter, and
 * numbered blocks ('material N', 'bc N') whose count is read from the file.
 */

namespace fdem
{
  namespace Parameters
  {
    // What every module's parameter code names.
    using dealii::ParameterHandler;
    namespace Patterns = dealii::Patterns;

    /// Throws InputError(@p message) unless @p condition holds.
    void
    require(bool condition, const std::string &message);

    /// @p n comma-separated numbers (n = 0: one or more) of the parameter
    /// @p name (InputError naming the parameter otherwise).
    std::vector<double>
    parse_doubles(const std::string &text,
                  unsigned int       n,
                  const std::string &name);

    /// The expressions of a boundary function: as many as its type needs.
    void
    require_function_components(const std::string &section,
                                const std::string &function,
                                unsigned int       n,
                                const std::string &name = "function");

    /// The index of @p value in @p names (the entry was checked against a
    /// Patterns::Selection of these names when it was read).
    /// (@p names: a std::array or std::vector of const char *)
    template <typename Enum, typename Names>
    Enum
    to_enum(const std::string &value, const Names &names)
    {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (value == names[i])
          return static_cast<Enum>(i);
      throw InputError("Unknown selection '" + value + "'.");
    }

    /// The names of a selection as Patterns::Selection wants them: "a|b|c".
    template <typename Names>
    std::string
    selection_names(const Names &names)
    {
      std::string s;
      for (std::size_t i = 0; i < names.size(); ++i)
        s += (i > 0 ? "|" : "") + std::string(names[i]);
      return s;
    }

    /**
     * Numbered blocks 'prefix 0', 'prefix 1', ... inside the subsection path
     * @p outer ("" for the top level, "a/b" for nested ones): how many a
     * parameter file sets, the largest number plus one (0 if none). Reads
     * the text the way ParameterHandler does: comments from '#', lines
     * joined by a trailing '\', 'subsection' and 'end' nesting.
     */
    unsigned int
    count_numbered_subsections(const std::string &text,
                               const std::string &outer,
                               const std::string &prefix);

    /// Every 'set' line of a parameter text as ('subsection/.../entry',
    /// value), in the order of the text.
    std::vector<std::pair<std::string, std::string>>
    entries_of(const std::string &text);

    /// The entries that @p text sets more than once, each as a sentence for
    /// a warning (ParameterHandler takes the last value silently).
    std::vector<std::string>
    entries_set_twice(const std::string &text);

    /// Declare the numbered blocks 'prefix 0' ... 'prefix n-1' of @p Block
    /// inside the subsection @p outer (none if empty).
    template <typename Block>
    void
    declare_numbered_blocks(dealii::ParameterHandler &prm,
                            const std::string        &outer,
                            const std::string        &prefix,
                            const unsigned int        n)
    {
      if (!outer.empty())
        prm.enter_subsection(outer);
      for (unsigned int i = 0; i < n; ++i)
        {
          prm.enter_subsection(prefix + " " + std::to_string(i));
          Block::declare_parameters(prm);
          prm.leave_subsection();
        }
      if (!outer.empty())
        prm.leave_subsection();
    }

    /// Parse the numbered blocks declared by declare_numbered_blocks().
    template <typename Block>
    void
    parse_numbered_blocks(dealii::ParameterHandler &prm,
                          const std::string        &outer,
                          const std::string        &prefix,
                          const unsigned int        n,
                          std::vector<Block>       &blocks)
    {
      blocks.resize(n);
      if (!outer.empty())
        prm.enter_subsection(outer);
      for (unsigned int i = 0; i < n; ++i)
        {
          prm.enter_subsection(prefix + " " + std::to_string(i));
          blocks[i].parse_parameters(prm);
          prm.leave_subsection();
        }
      if (!outer.empty())
        prm.leave_subsection();
    }

    /// A block with every entry at its default.
    template <typename Block>
    Block
    default_block()
    {
      dealii::ParameterHandler prm;
      Block::declare_parameters(prm);
      Block b;
      b.parse_parameters(prm);
      return b;
    }
  } // namespace Parameters

  /// The whole text of a file (InputError if it cannot be read).
  std::string
  read_text_file(const std::string &file_name);

  /// Refuse a boundary condition whose boundary id the mesh does not have;
  /// the message lists the ids the mesh has.
  void
  require_boundary_id_in_mesh(const std::map<unsigned int, bool> &ids_in_mesh,
                              int                                 id,
                              const std::string                  &section);
} // namespace fdem

#endif
