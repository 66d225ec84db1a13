#include <fdem/mechanics/cohesive_law.h>

namespace fdem
{
  double
  softening_integral(const SofteningLaw law)
  {
    if (law == SofteningLaw::linear)
      return 0.5;
    // composite Simpson rule; z is smooth on [0, 1]
    static const double munjiza = [] {
      const unsigned int n = 20000;
      double             s = munjiza_softening(0) + munjiza_softening(1);
      for (unsigned int i = 1; i < n; ++i)
        s += (i % 2 ? 4. : 2.) * munjiza_softening(double(i) / n);
      return s / (3. * n);
    }();
    return munjiza;
  }

} // namespace fdem
