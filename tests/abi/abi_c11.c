/* The ABI headers compile as C11 with every warning an error, and their layout is pinned. */
#include "abi_layout.h"

int avt_test_abi_c11(void) { return AVT_ABI_VERSION_MAJOR; }
