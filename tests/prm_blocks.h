// The pieces of .prm text that several tests put their cases together from:
// a box mesh, boundary-condition blocks, material blocks. A .prm file cannot
// include another, so the pieces that the tests concatenate live here, each
// once; whole cases that tests share are files in tests/inputs/.
#ifndef fdem_tests_prm_blocks_h
#define fdem_tests_prm_blocks_h

#include <sstream>
#include <string>

namespace fdem::prm_blocks
{
  /// subsection mesh: the box generator's box from the origin to @p upper
  /// ("x, y, z", m), of @p subdivisions ("nx, ny, nz") cubes. Its boundary
  /// ids: 0/1 at x min/max, 2/3 at y min/max, 4/5 at z min/max.
  inline std::string
  box(const std::string &upper, const std::string &subdivisions)
  {
    return "subsection mesh\n set source = box\n subsection box\n"
           "  set lower corner = 0, 0, 0\n  set upper corner = " +
           upper + "\n  set subdivisions = " + subdivisions + "\n end\nend\n";
  }

  /// The same box, its upper corner and its counts of cubes as numbers.
  inline std::string
  box(const double   lx,
      const double   ly,
      const double   lz,
      const unsigned nx,
      const unsigned ny,
      const unsigned nz)
  {
    std::ostringstream upper, subdivisions;
    upper << lx << ", " << ly << ", " << lz;
    subdivisions << nx << ", " << ny << ", " << nz;
    return box(upper.str(), subdivisions.str());
  }

  /// subsection mesh: the mesh that gmsh makes of tests/meshes/@p geo.
  inline std::string
  test_mesh(const std::string &geo)
  {
    return "subsection mesh\n set source = gmsh\n set file = " +
           std::string(FDEM_TEST_SOURCE_DIR) + "/meshes/" + geo + "\nend\n";
  }

  /// One block 'subsection bc N' of a list of boundary conditions
  /// (mechanical or thermal): on the faces of boundary @p id a condition of
  /// @p type, with @p function and the constrained @p components (a list of
  /// x, y, z) if given (an empty one is not written: the default).
  inline std::string
  bc(const unsigned int slot,
     const int          id,
     const std::string &type,
     const std::string &function   = "",
     const std::string &components = "")
  {
    std::string s = " subsection bc " + std::to_string(slot) +
                    "\n  set boundary id = " + std::to_string(id) +
                    "\n  set type = " + type + "\n";
    if (!components.empty())
      s += "  set components = " + components + "\n";
    if (!function.empty())
      s += "  set function = " + function + "\n";
    return s + " end\n";
  }

  /// The blocks bc 0 to bc 5: the same condition on each of the six faces
  /// of a box (the block of boundary id b is bc b).
  inline std::string
  on_box_faces(const std::string &type, const std::string &function)
  {
    std::string s;
    for (unsigned int b = 0; b < 6; ++b)
      s += bc(b, b, type, function);
    return s;
  }

  /// A roller: boundary @p id held in @p components (type fixed).
  inline std::string
  fixed(const unsigned int slot, const int id, const std::string &components)
  {
    return bc(slot, id, "fixed", "", components);
  }

  /// subsection boundary conditions holding the blocks @p blocks.
  inline std::string
  boundary_conditions(const std::string &blocks)
  {
    return "subsection boundary conditions\n" + blocks + "end\n";
  }

  /// subsection thermal boundary conditions holding the blocks @p blocks.
  inline std::string
  thermal_boundary_conditions(const std::string &blocks)
  {
    return "subsection thermal boundary conditions\n" + blocks + "end\n";
  }

  /// A bar of a box mesh along z on rollers: its end z = 0 held in z
  /// (bc 0), its sides x = 0 and y = 0 in x and y (bc 2 and 3), so that it
  /// is free laterally; @p far_end is the block bc 1 of its end z = max
  /// (boundary 5).
  inline std::string
  bar_on_rollers(const std::string &far_end)
  {
    return boundary_conditions(fixed(0, 4, "z") + far_end + fixed(2, 0, "x") +
                               fixed(3, 2, "y"));
  }

  /// material 0: Table 1's rock (E = 20 GPa, nu = 0.2, rho = 2500 kg/m^3)
  /// with alpha = 1e-5 /K and joints that neither break (f_t = c = 1 GPa)
  /// nor yield noticeably (p_f = 1000 E), for tests of the thermal stress;
  /// @p extra: further entries of the block.
  inline std::string
  stiff_rock(const std::string &extra = "")
  {
    return "subsection material 0\n set young's modulus = 20e9\n"
           " set poisson's ratio = 0.2\n set thermal expansion = 1e-5\n"
           " set density = 2500\n set tensile strength = 1e9\n"
           " set cohesion = 1e9\n set fracture penalty = 20000e9\n" +
           extra + "end\n";
  }

  /// material @p id: rho = 2300 kg/m^3, E = 20 GPa, nu = 0.2, the joints'
  /// penalty @p penalty (Pa) and joints too strong to break (f_t = c =
  /// 1 GPa, G_I = G_II = 1 MJ/m^2): the tests that break nothing stay
  /// elastic; @p extra: further entries of the block.
  inline std::string
  strong_material(const unsigned int id,
                  const std::string &penalty,
                  const std::string &extra = "")
  {
    return "subsection material " + std::to_string(id) +
           "\n"
           "  set density = 2300\n  set young's modulus = 20e9\n"
           "  set poisson's ratio = 0.2\n  set fracture penalty = " +
           penalty +
           "\n"
           "  set tensile strength = 1e9\n  set cohesion = 1e9\n"
           "  set mode I fracture energy = 1e6\n"
           "  set mode II fracture energy = 1e6\n" +
           extra + "end\n";
  }

} // namespace fdem::prm_blocks

#endif
