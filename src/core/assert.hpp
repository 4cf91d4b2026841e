#pragma once
/// \file BREAKSIM_ASSERT: a check of a programmer's invariant (not of user input, which raises
/// InputError). On in Debug builds and in the sanitizer build, off in Release: it is on unless
/// NDEBUG is defined, or when BREAKSIM_ASSERTIONS is defined to 1 (forced on) or 0 (forced off).
/// A failed check prints the condition, file and line to stderr and aborts.
#include <cstdio>
#include <cstdlib>

#ifndef BREAKSIM_ASSERTIONS
#ifdef NDEBUG
#define BREAKSIM_ASSERTIONS 0
#else
#define BREAKSIM_ASSERTIONS 1
#endif
#endif

namespace breaksim::detail {

[[noreturn]] inline void assertion_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "breaksim: internal error: assertion '%s' failed at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace breaksim::detail

#if BREAKSIM_ASSERTIONS
#define BREAKSIM_ASSERT(condition) \
  ((condition) ? static_cast<void>(0) : ::breaksim::detail::assertion_failed(#condition, __FILE__, __LINE__))
#else
// Not evaluated, but still compiled (names stay checked, no unused-variable warnings).
#define BREAKSIM_ASSERT(condition) static_cast<void>(sizeof((condition) ? 1 : 0))
#endif
