#pragma once
// Internal-consistency assertions, beside the input checks that are always on (InputError and
// the std::invalid_argument of the public interfaces). SANDBRIDGE_ASSERT(condition, message)
// states what the code itself guarantees, for example an index inside its array or two arrays
// of one length; a failure is a defect of the program, not of the input. It is compiled in when
// SANDBRIDGE_ASSERTS is defined (the `release-with-asserts` preset, CMake option
// SANDBRIDGE_ASSERTS) or in a build without NDEBUG (Debug), and compiled out otherwise, so
// that it costs nothing in the hot loops of a release build (as deal.II's Assert beside its
// always-on AssertThrow).

#include <stdexcept>
#include <string>

namespace sandbridge::dem {

/// Thrown by a failed SANDBRIDGE_ASSERT: names the condition, the file and line and what it means.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] inline void assertion_failed(const char* condition, const char* file, int line,
                                          const std::string& message) {
  throw InternalError(std::string("internal error: ") + message + " (" + condition +
                      " is false at " + file + ":" + std::to_string(line) + ")");
}

}  // namespace sandbridge::dem

#if defined(SANDBRIDGE_ASSERTS) || !defined(NDEBUG)
#define SANDBRIDGE_ASSERT(condition, message)                                         \
  do {                                                                                \
    if (!(condition))                                                                 \
      ::sandbridge::dem::assertion_failed(#condition, __FILE__, __LINE__, (message)); \
  } while (false)
#else
#define SANDBRIDGE_ASSERT(condition, message) \
  do {                                        \
  } while (false)
#endif
