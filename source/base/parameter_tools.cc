#include <deal.II/base/utilities.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/parameter_tools.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fdem
{
  std::string
  clean_message(const std::string &what)
  {
    const std::string key = "Additional information:";
    const auto        p   = what.find(key);
    std::string m = p == std::string::npos ? what : what.substr(p + key.size());
    const auto  q = m.find("Stacktrace:");
    if (q != std::string::npos)
      m = m.substr(0, q);
    const auto b = m.find_first_not_of(" \n\t");
    const auto e = m.find_last_not_of(" \n\t-");
    return b == std::string::npos ? m : m.substr(b, e - b + 1);
  }

  std::string
  deal_ii_message(const std::exception &e)
  {
    return clean_message(e.what());
  }

  namespace Parameters
  {
    void
    require(const bool condition, const std::string &message)
    {
      if (!condition)
        throw InputError(message);
    }

    std::vector<double>
    parse_doubles(const std::string &text,
                  const unsigned int n,
                  const std::string &name)
    {
      std::vector<double> v;
      try
        {
          v = dealii::Utilities::string_to_double(
            dealii::Utilities::split_string_list(text, ','));
        }
      catch (...)
        {
          v.clear();
        }
      if (n == 0 ? v.empty() : v.size() != n)
        throw InputError(
          "Parameter '" + name + "' = '" + text + "': expected " +
          (n == 0 ? std::string("one or more") : std::to_string(n)) +
          " comma-separated numbers.");
      return v;
    }

    void
    require_function_components(const std::string &section,
                                const std::string &function,
                                const unsigned int n,
                                const std::string &name)
    {
      const auto parts = dealii::Utilities::split_string_list(function, ';');
      require(parts.size() == n,
              "Parameter '" + section + "/" + name + "' = '" + function +
                "' must have " + std::to_string(n) +
                " expression(s) separated by ';' for this type.");
    }

    namespace
    {
      /// Read a parameter text the way ParameterHandler does (comments from
      /// '#', lines joined by a trailing '\\', 'subsection' and 'end'
      /// nesting) and call @p f(path, line, line number) for each line
      /// left, path being the subsections it stands in.
      template <typename F>
      void
      for_each_line(const std::string &text, const F &f)
      {
        std::vector<std::string> path;
        std::istringstream       in(text);
        std::string              line, joined;
        for (unsigned int number = 1; std::getline(in, line); ++number)
          {
            const auto hash = line.find('#');
            if (hash != std::string::npos)
              line.erase(hash);
            line = dealii::Utilities::trim(line);
            if (!line.empty() && line.back() == '\\')
              {
                joined += line.substr(0, line.size() - 1) + " ";
                continue;
              }
            line = dealii::Utilities::trim(joined + line);
            joined.clear();
            f(path, line, number);
            if (line.rfind("subsection ", 0) == 0)
              path.push_back(dealii::Utilities::trim(line.substr(11)));
            else if (line == "end" && !path.empty())
              path.pop_back();
          }
      }
    } // namespace

    unsigned int
    count_numbered_subsections(const std::string &text,
                               const std::string &outer,
                               const std::string &prefix)
    {
      const std::vector<std::string> target =
        outer.empty() ? std::vector<std::string>() :
                        dealii::Utilities::split_string_list(outer, '/');
      unsigned int count = 0;
      for_each_line(text,
                    [&](const std::vector<std::string> &path,
                        const std::string              &line,
                        unsigned int) {
                      if (line.rfind("subsection ", 0) != 0 || path != target)
                        return;
                      const std::string name =
                        dealii::Utilities::trim(line.substr(11));
                      if (name.rfind(prefix + " ", 0) != 0)
                        return;
                      const std::string digits = name.substr(prefix.size() + 1);
                      if (!digits.empty() && digits.size() < 9 &&
                          digits.find_first_not_of("0123456789") ==
                            std::string::npos &&
                          std::to_string(std::stoul(digits)) == digits)
                        count =
                          std::max<unsigned int>(count, std::stoul(digits) + 1);
                    });
      return count;
    }

    std::vector<std::pair<std::string, std::string>>
    entries_of(const std::string &text)
    {
      std::vector<std::pair<std::string, std::string>> entries;
      for_each_line(text,
                    [&](const std::vector<std::string> &path,
                        const std::string              &line,
                        unsigned int) {
                      const auto eq = line.find('=');
                      if (line.rfind("set ", 0) != 0 || eq == std::string::npos)
                        return;
                      std::string entry;
                      for (const auto &p : path)
                        entry += p + "/";
                      entries.emplace_back(
                        entry + dealii::Utilities::trim(line.substr(4, eq - 4)),
                        dealii::Utilities::trim(line.substr(eq + 1)));
                    });
      return entries;
    }

    std::vector<std::string>
    entries_set_twice(const std::string &text)
    {
      std::map<std::string, unsigned int> first_line;
      std::vector<std::string>            repeated;
      for_each_line(
        text,
        [&](const std::vector<std::string> &path,
            const std::string              &line,
            const unsigned int              number) {
          if (line.rfind("set ", 0) != 0 || line.find('=') == std::string::npos)
            return;
          std::string entry;
          for (const auto &p : path)
            entry += p + "/";
          entry += dealii::Utilities::trim(line.substr(4, line.find('=') - 4));
          const auto it = first_line.find(entry);
          if (it == first_line.end())
            first_line[entry] = number;
          else
            repeated.push_back("'" + entry + "' is set on line " +
                               std::to_string(it->second) +
                               " and again on line " + std::to_string(number) +
                               "; the last value is used.");
        });
      return repeated;
    }
  } // namespace Parameters

  std::string
  read_text_file(const std::string &file_name)
  {
    if (std::filesystem::is_directory(file_name))
      throw InputError("'" + file_name +
                       "' is a folder: give the parameter file (.prm).");
    std::ifstream in(file_name);
    if (!in)
      throw InputError("Cannot open the file '" + file_name + "'.");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    // a UTF-8 byte-order mark, as some editors write, is no parameter text
    if (text.rfind("\xEF\xBB\xBF", 0) == 0)
      text.erase(0, 3);
    return text;
  }

  void
  require_boundary_id_in_mesh(const std::map<unsigned int, bool> &ids_in_mesh,
                              const int                           id,
                              const std::string                  &section)
  {
    if (ids_in_mesh.count(id) > 0)
      return;
    std::ostringstream ids;
    for (const auto &i : ids_in_mesh)
      ids << " " << i.first;
    throw InputError("Parameter '" + section +
                     "/boundary id' = " + std::to_string(id) +
                     ": the mesh has no boundary face with this id (ids in "
                     "the mesh:" +
                     ids.str() + ").");
  }
} // namespace fdem
