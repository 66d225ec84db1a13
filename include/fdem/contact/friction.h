#ifndef fdem_contact_friction_h
#define fdem_contact_friction_h

#include <fdem/base/geometry.h>

#include <cmath>

namespace fdem
{
  /**
   * Coulomb friction of a contact pair over one step, eq 6-8: the
   * tangential force @p h of the last step is turned into the current
   * tangent plane (normal @p n), the trial force adds the spring @p k
   * (p_t S_B, N/m) times the tangential slip of this step (relative
   * velocity @p vrel of a against b times @p dt), and the result is capped
   * at @p cap = mu |f_n|. @p h receives the new tangential force on a.
   */
  inline void
  coulomb_friction(double      *h,
                   const Vec3  &n,
                   const Vec3  &vrel,
                   const double k,
                   const double dt,
                   const double cap)
  {
    const double vn = dot(vrel, n);
    const double hn = h[0] * n[0] + h[1] * n[1] + h[2] * n[2];
    double       trial[3], t2 = 0;
    for (unsigned int d = 0; d < 3; ++d)
      {
        trial[d] = h[d] - hn * n[d] - k * (vrel[d] - vn * n[d]) * dt;
        t2 += trial[d] * trial[d];
      }
    if (t2 > cap * cap)
      {
        const double s = cap / std::sqrt(t2);
        for (auto &tr : trial)
          tr *= s;
      }
    for (unsigned int d = 0; d < 3; ++d)
      h[d] = trial[d];
  }
} // namespace fdem

#endif
