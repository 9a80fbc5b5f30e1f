#pragma once
// Force-included into every test file (see tests/CMakeLists.txt). ctest runs each test case in
// its own process, several at once, so scratch folders are per process: two cases that write
// "LVST_TEST_TMP/cli" at the same time must not replace each other's files.
#include <string>

#include <unistd.h>

inline std::string lvst_test_scratch_root(const char* base) {
    return std::string(base) + "/pid-" + std::to_string(::getpid());
}

// The scratch root of this test process: <build>/tests/tmp_<part>/pid-<pid>.
#define LVST_TEST_TMP (lvst_test_scratch_root(LVST_TEST_TMP_BASE))
