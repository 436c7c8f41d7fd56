// The ABI headers and the C++ SDK compile as C++17 and C++20 with every warning an error, and the
// ABI layout is the same as C sees it.
#include "abi_layout.h"
#include "avt/sdk/sdk.h"

int AVT_TEST_ABI_CXX_FUNCTION() { return AVT_ABI_VERSION_MAJOR; }
