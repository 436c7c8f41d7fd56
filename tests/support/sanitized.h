// Whether this test binary is built with AddressSanitizer (scripts/sanitize).
#pragma once

namespace avt::test {

// Built with AddressSanitizer (scripts/sanitize): the code runs several times slower. Checks of a
// wall-clock pace, or of what a slower frame rate changes, are relaxed there and say so; they hold
// in the normal build, which CI runs first. Memory errors and undefined behaviour are what the
// sanitized run is for.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace avt::test
