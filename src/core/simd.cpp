#include "reodesic/core/simd.h"

namespace reodesic::detail {

#if defined(REODESIC_AVX2_FORMS)
const bool cpu_has_avx2 = __builtin_cpu_supports("avx2");
#else
const bool cpu_has_avx2 = false;
#endif
std::atomic<int> avx2_off{0};

}  // namespace reodesic::detail
