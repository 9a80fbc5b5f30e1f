// lvst::io::write_text_file, the writer of the reports and manifests: the old file survives a
// failed write, and a failure names the file and the reason.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <lvst/io/text_file.hpp>
#include <lvst/runtime/error.hpp>

namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST_CASE("a text file is replaced whole, with no temporary left beside it", "[io]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "text_file";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path file = dir / "report.json";
    lvst::io::write_text_file(file, "first\n");
    lvst::io::write_text_file(file, "second, longer\n");
    CHECK(read_all(file) == "second, longer\n");
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
    CHECK(entries == 1);
}

TEST_CASE("a text file that cannot be written is an error naming it and why", "[io]") {
    // /proc takes no new files, whoever runs the test (also root, whom permissions do not stop).
    const fs::path file = "/proc/lvst-test-report.json";
    try {
        lvst::io::write_text_file(file, "text");
        FAIL("no error");
    } catch (const lvst::InputError& e) {
        const std::string what = e.what();
        CHECK(what.find(file.string()) != std::string::npos);
        CHECK(what.find("cannot write: ") != std::string::npos);
        // The reason is errno's text, never a bare "cannot write".
        CHECK(what.size() > what.find("cannot write: ") + std::string("cannot write: ").size());
    }
}
