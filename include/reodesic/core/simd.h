#pragma once
// Which vector instructions the inner loops take: the polishing's search (polish.cpp) and the sparse
// stage's L_inf (sparse_map.cpp) each have an AVX2, an SSE2 and a scalar form that give the same
// results bit for bit. AVX2 is taken where the CPU has it (checked at run time, so one binary serves
// any x86-64 machine); `Avx2Off` turns it off while alive, so that the tests compare the forms.
#include <atomic>

// The AVX2 forms are compiled (by GCC's or Clang's target attribute, without -mavx2) on x86-64.
#if defined(__x86_64__) && defined(__GNUC__)
#define REODESIC_AVX2_FORMS 1
#include <immintrin.h>
#endif

namespace reodesic {

namespace detail {
extern const bool cpu_has_avx2;
extern std::atomic<int> avx2_off;
}  // namespace detail

// The CPU has AVX2 and no Avx2Off is alive.
inline bool avx2_enabled() { return detail::cpu_has_avx2 && detail::avx2_off.load(std::memory_order_relaxed) == 0; }

// The SSE2 and scalar forms while alive (nests).
class Avx2Off {
 public:
  Avx2Off() { detail::avx2_off.fetch_add(1); }
  ~Avx2Off() { detail::avx2_off.fetch_sub(1); }
  Avx2Off(const Avx2Off&) = delete;
  Avx2Off& operator=(const Avx2Off&) = delete;
};

}  // namespace reodesic
