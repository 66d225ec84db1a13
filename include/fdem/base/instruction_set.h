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
#if defined(__AVX512F__)
    if (!__builtin_cpu_supports("avx512f"))
      return "AVX-512";
#endif
#if defined(__AVX2__)
    if (!__builtin_cpu_supports("avx2"))
      return "AVX2";
#endif
#if defined(__AVX__)
    if (!__builtin_cpu_supports("avx"))
      return "AVX";
#endif
#if defined(__SSE4_2__)
    if (!__builtin_cpu_supports("sse4.2"))
      return "SSE4.2";
#endif
#endif
    return nullptr;
  }
} // namespace fdem

#endif
