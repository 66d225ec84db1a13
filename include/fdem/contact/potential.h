#ifndef fdem_contact_potential_h
#define fdem_contact_potential_h

#include <fdem/base/geometry.h>

namespace fdem
{
  /**
   * The normal contact force of Munjiza's potential method (eq 2-5) between
   * two tets a and b, computed exactly for the piecewise-linear potential
   * phi = 4 min(lambda_k): each face of one tet is clipped against the four
   * sub-tets of the other (where phi is linear), so that eq 3 integrates as
   * area times the value at the clipped polygon's centroid. Every piece of
   * force acts at its phi-weighted centroid and is spread to both tets'
   * nodes by their barycentric coordinates there: the pair's forces are
   * equal and opposite and have no net moment.
   */
  struct PotentialContact
  {
    bool   touching = false; ///< the tets overlap
    double fa[12];           ///< normal nodal forces on a (on b: fb)
    double fb[12];
    Vec3   force;    ///< total normal force on a
    Vec3   point;    ///< point of action (phi-weighted centroid)
    double area;     ///< S_B: mean area of the two tets' faces in overlap
    double la[4];    ///< barycentric coordinates of the point in a
    double lb[4];    ///< ... and in b
    double integral; ///< sum of the potential integrals (m^2)
  };

  /// Eq 2-5 for the tets with node coordinates @p xa[12], @p xb[12] and
  /// normal penalty @p penalty (Pa): force on a = p (int_{dB in A} phi_a n_B
  /// - int_{dA in B} phi_b n_A).
  PotentialContact
  potential_contact(const double *xa, const double *xb, double penalty);

} // namespace fdem

#endif
