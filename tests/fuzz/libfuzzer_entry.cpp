// libFuzzer's entry points for one target (fuzz_target.hpp); linked with -fsanitize=fuzzer,
// which supplies main().
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    lvst::fuzz::prepare(lvst::fuzz::make_scratch());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    lvst::fuzz::run_guarded({data, size});
    return 0;
}
