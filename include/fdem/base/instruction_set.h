#ifndef fdem_base_instruction_set_h
#define fdem_base_instruction_set_h

namespace fdem
{
  /**
   * The instructions this build was compiled for (cmake option FDEM_NATIVE:
   * the instruction set of the machine that built it) that the processor it
   * runs on lacks, or nullptr: a program calls it first, to stop with a
   * message instead of an illegal instruction.
   */
  inline const char *
  missing_instruction_set()
  {
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
// each instruction set the compiler may use in this build (-march=native
// turns on all the machine has), the one with the widest registers first
#define FDEM_NEEDS(feature, name)       \
  if (!__builtin_cpu_supports(feature)) \
    return name;
#if defined(__AVX512F__)
    FDEM_NEEDS("avx512f", "AVX-512F")
#endif
#if defined(__AVX512DQ__)
    FDEM_NEEDS("avx512dq", "AVX-512DQ")
#endif
#if defined(__AVX512BW__)
    FDEM_NEEDS("avx512bw", "AVX-512BW")
#endif
#if defined(__AVX512VL__)
    FDEM_NEEDS("avx512vl", "AVX-512VL")
#endif
#if defined(__AVX2__)
    FDEM_NEEDS("avx2", "AVX2")
#endif
#if defined(__FMA__)
    FDEM_NEEDS("fma", "FMA")
#endif
#if defined(__BMI2__)
    FDEM_NEEDS("bmi2", "BMI2")
#endif
#if defined(__AVX__)
    FDEM_NEEDS("avx", "AVX")
#endif
#if defined(__SSE4_2__)
    FDEM_NEEDS("sse4.2", "SSE4.2")
#endif
#undef FDEM_NEEDS
#endif
    return nullptr;
  }
} // namespace fdem

#endif
