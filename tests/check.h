// Minimal test harness: CHECK macros that count failures, and a runner that
// executes one named test (ctest registers each name) or all of them.
#ifndef fdem_tests_check_h
#define fdem_tests_check_h

#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <string>

inline int &
failure_count()
{
  static int n = 0;
  return n;
}

#define CHECK(cond)                                                    \
  do                                                                   \
    {                                                                  \
      if (!(cond))                                                     \
        {                                                              \
          ++failure_count();                                           \
          std::cerr << __FILE__ << ":" << __LINE__ << ": CHECK(" #cond \
                    << ") failed\n";                                   \
        }                                                              \
    }                                                                  \
  while (false)

#define CHECK_CLOSE(a, b, tol)                                              \
  do                                                                        \
    {                                                                       \
      const double va_ = (a), vb_ = (b);                                    \
      if (!(std::abs(va_ - vb_) <= (tol)))                                  \
        {                                                                   \
          ++failure_count();                                                \
          std::cerr << __FILE__ << ":" << __LINE__ << ": " #a " = " << va_  \
                    << " differs from " #b " = " << vb_ << " by more than " \
                    << (tol) << "\n";                                       \
        }                                                                   \
    }                                                                       \
  while (false)

inline int
run_tests(const std::map<std::string, std::function<void()>> &tests,
          int                                                 argc,
          char                                              **argv)
{
  int passed = 0, failed = 0;
  for (const auto &t : tests)
    {
      if (argc > 1 && t.first != argv[1])
        continue;
      const int before = failure_count();
      try
        {
          t.second();
        }
      catch (const std::exception &e)
        {
          ++failure_count();
          std::cerr << t.first << ": exception: " << e.what() << "\n";
        }
      const bool ok = failure_count() == before;
      std::cout << (ok ? "PASS " : "FAIL ") << t.first << std::endl;
      (ok ? passed : failed)++;
    }
  if (passed + failed == 0)
    {
      std::cerr << "no test named '" << (argc > 1 ? argv[1] : "") << "'\n";
      return 1;
    }
  return failed == 0 ? 0 : 1;
}

#endif
