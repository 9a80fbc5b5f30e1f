// The output rule (lvst/io/output_policy.hpp, docs/testing.md "Outputs"): every command that
// writes refuses, before any work and with one line, an output that is, lies inside or holds
// one of its inputs, an existing output that is not its own kind made by lvst, and a parent
// folder that does not exist or takes no file; the inputs stay byte for byte as they were.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"
#include "test_fit_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

namespace {

std::string q(const fs::path& p) { return lvst::test_cli::quoted(p); }

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Every regular file under `folder` with its bytes.
std::map<std::string, std::string> contents(const fs::path& folder) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(folder))
        if (e.is_regular_file()) files[e.path().string()] = slurp(e.path());
    return files;
}

struct Fixture {
    fs::path dir, data, material;
    explicit Fixture(const std::string& name)
        : dir(lvst::test_cli::scratch_dir("output_policy_cli", name)) {
        data = dir / "btf";
        material = dir / "m.lvst";
        const auto r = lvst::test_cli::lvst_run(
            "-q gen plane --size 8 --views 2 --lights 2 -o " + q(data), dir / "gen.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        write_material(fit::test::known_material(8, {0.f}, BrdfModel::Diffuse, 3), material);
    }
    std::string first_image() const {
        const nlohmann::json j = nlohmann::json::parse(slurp(data / "btf.json"));
        return (data / j["samples"][0]["file"].get<std::string>()).string();
    }
};

struct Refusal {
    std::string args;
    std::string expected;  // a part of the one error line
};

void check_refused(const Fixture& f, const std::vector<Refusal>& cases) {
    const auto before = contents(f.dir);
    for (const Refusal& c : cases) {
        const auto r = lvst::test_cli::lvst_run(c.args, f.dir / "lvst.log");
        INFO(c.args << "\n -> " << r.output);
        CHECK(r.status != 0);
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK(r.output.find("error") != std::string::npos);
        CHECK(r.output.find(c.expected) != std::string::npos);
        // No hidden temporary name in the message.
        CHECK(r.output.find("/.") == std::string::npos);
        auto now = contents(f.dir);
        now.erase((f.dir / "lvst.log").string());
        auto was = before;
        was.erase((f.dir / "lvst.log").string());
        CHECK(now == was);
    }
}

}  // namespace

TEST_CASE("every command refuses an output that is, lies inside or holds one of its inputs",
          "[fit][cli][bad-input][output-policy][slow]") {
    Fixture f("into_inputs");
    const std::string m = q(f.material), d = q(f.data);
    const std::string layer = q(f.material / "layer_00.exr");
    const std::string manifest = q(f.data / "btf.json");
    const std::string image = q(f.first_image());
    // A data set laid out by UBO2003 names alone (no btf.json): a material written into it
    // would be read as more of its images.
    const fs::path ubo2003 = f.dir / "ubo2003";
    fs::copy(f.data, ubo2003, fs::copy_options::recursive);
    fs::remove(ubo2003 / "btf.json");
    std::vector<Refusal> cases{
        {"-q fit " + q(ubo2003) + " -o " + q(ubo2003 / "M.lvst") + " --layers 1 --heights 0:1",
         "lies inside the data set"},
        // eval --json onto the data set's manifest, the material's files, an image.
        {"-q eval " + m + " " + d + " --json " + manifest, "lies inside the data set"},
        {"-q eval " + m + " " + d + " --json " + q(f.material / "material.json"),
         "lies inside the material"},
        {"-q eval " + m + " " + d + " --json " + image, "lies inside the data set"},
        {"-q eval " + m + " " + manifest + " --json " + manifest, "lies inside the data set"},
        // pack -o onto the material's own files.
        {"-q pack " + m + " -o " + q(f.material / "material.json"), "lies inside the material"},
        {"-q pack " + m + " -o " + m, "is the material"},
        // export and synth into or over their input.
        {"-q export " + m + " --format exr-half -o " + q(f.material / "x.lvst"),
         "lies inside the material"},
        {"-q export " + m + " --format exr-half -o " + q(f.dir), "holds the material"},
        {"-q synth " + m + " -o " + q(f.dir) + " --size 12", "holds the exemplar"},
        // synth --map onto a data set image: not a coordinate map.
        {"-q synth " + m + " -o " + q(f.dir / "big.lvst") + " --size 12 --map " + image,
         "exists and is not a coordinate map"},
        // fit into the data set (a UBO2003 layout would then read the material's EXRs).
        {"-q fit " + d + " -o " + q(f.data / "m.lvst") + " --layers 1 --heights 0:1",
         "lies inside the data set"},
        {"-q fit " + manifest + " -o " + q(f.data / "m.lvst") + " --layers 1 --heights 0:1",
         "lies inside the data set"},
        // gen --from into the material it renders.
        {"-q gen --from " + m + " --views 1 --lights 1 -o " + q(f.material / "btf"),
         "lies inside the --from material"},
    };
#ifdef LVST_TEST_HAVE_GL
    cases.push_back({"-q render " + m + " -o " + layer + " --size 8x8", "lies inside the material"});
    cases.push_back({"-q render " + m + " -o " + image + " --size 8x8", "exists and is not an image"});
    cases.push_back({"view " + m + " --frames 1 --screenshot " + layer, "lies inside the material"});
#endif
    check_refused(f, cases);
}

TEST_CASE("a command replaces an existing output only when it made one of that kind",
          "[fit][cli][bad-input][output-policy][slow]") {
    Fixture f("foreign_outputs");
    const std::string m = q(f.material), d = q(f.data);
    // A measured data set: images and a manifest that lvst did not write.
    const fs::path measured = f.dir / "measured";
    fs::copy(f.data, measured, fs::copy_options::recursive);
    nlohmann::json j = nlohmann::json::parse(slurp(measured / "btf.json"));
    j.erase("written_by");
    j.erase("truth");
    {
        std::ofstream out(measured / "btf.json", std::ios::binary | std::ios::trunc);
        out << j.dump(2);
    }
    const fs::path notes = f.dir / "notes.json";
    {
        std::ofstream out(notes);
        out << "{\"mine\": true}\n";
    }
    check_refused(f, {
        {"-q demo -o " + q(measured), "exists and is not the output of lvst demo"},
        {"-q gen plane --size 8 --views 2 --lights 2 -o " + q(measured),
         "exists and is not a data set written by lvst"},
        {"-q eval " + m + " " + d + " --json " + q(notes), "exists and is not a report"},
        {"-q pack " + m + " -o " + q(notes), "exists and is not a packed material"},
        {"-q export " + m + " --format exr-half -o " + q(measured),
         "exists and is not an .lvst material folder"},
    });
    // What a command made itself it replaces: gen its own data set, eval its own report.
    for (int run = 0; run < 2; ++run) {
        const auto g = lvst::test_cli::lvst_run(
            "-q gen plane --size 8 --views 2 --lights 2 -o " + q(f.dir / "again"), f.dir / "g.log");
        INFO(g.output);
        CHECK(g.status == 0);
        const auto e = lvst::test_cli::lvst_run(
            "-q eval " + m + " " + d + " --json " + q(f.dir / "report.json"), f.dir / "e.log");
        INFO(e.output);
        CHECK(e.status == 0);
    }
    CHECK(lvst::test_cli::read_json(f.dir / "report.json")["written_by"] == "lvst eval");
}

TEST_CASE("an output whose folder does not exist or takes no file is refused before the work",
          "[fit][cli][bad-input][output-policy][slow]") {
    Fixture f("parents");
    const std::string m = q(f.material), d = q(f.data);
    const fs::path missing = f.dir / "no" / "such";
    check_refused(f, {
        {"-q fit " + d + " -o " + q(missing / "m.lvst") + " --layers 1 --heights 0:1",
         "does not exist"},
        {"-q fit " + d + " -o /proc/m.lvst --layers 1 --heights 0:1",
         "cannot be written: no new file can be made in /proc"},
        {"-q eval " + m + " " + d + " --json " + q(missing / "r.json"), "does not exist"},
        {"-q pack " + m + " -o /proc/m.lvstpack", "no new file can be made in /proc"},
        {"-q synth " + m + " -o /proc/big.lvst --size 12", "no new file can be made in /proc"},
        {"-q gen plane --size 8 -o " + q(missing / "set"), "does not exist"},
        {"-q demo -o " + q(missing / "demo"), "does not exist"},
        {"-q render-btf " + m + " --like " + d + " -o /proc/rendered",
         "no new file can be made in /proc"},
    });
    CHECK_FALSE(fs::exists(f.dir / "no"));
}

TEST_CASE("a failed demo leaves an earlier demo's output as it was", "[fit][cli][bad-input]") {
    const fs::path dir = lvst::test_cli::scratch_dir("output_policy_cli", "demo_restore");
    const fs::path old = dir / "demo";
    fs::create_directories(old / "btf");
    {
        std::ofstream(old / "report.md") << "# lvst demo: pile\n\nthe earlier run\n";
        std::ofstream(old / "btf" / "btf.json") << "{}\n";
    }
    const auto before = contents(dir);
    // The first step (gen) refuses the preset: the new run fails after the old output was
    // moved aside, which must come back whole, with no temporary name left beside it.
    const auto r = lvst::test_cli::lvst_run("-q demo --preset no-such-preset -o " + q(old),
                                            dir / "lvst.log");
    INFO(r.output);
    CHECK(r.status != 0);
    auto now = contents(dir);
    now.erase((dir / "lvst.log").string());
    CHECK(now == before);
    for (const auto& e : fs::directory_iterator(dir))
        CHECK(e.path().filename().string().rfind(".demo", 0) != 0);
}

TEST_CASE("fit and eval refuse option values out of range naming the option",
          "[fit][cli][bad-input][slow]") {
    const fs::path dir = lvst::test_cli::scratch_dir("output_policy_cli", "option_values");
    // Parsed before anything is read: the data set and material need not exist.
    const std::string fit = "-q fit " + q(dir / "btf") + " -o " + q(dir / "m.lvst") + " ";
    const std::string eval = "-q eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + " ";
    const std::vector<std::pair<std::string, std::string>> cases{
        {fit + "--max-samples -1", "--max-samples"},   // was 2^64-1 samples
        {fit + "--max-bytes -1", "--max-bytes"},
        {fit + "--max-bytes 0", "--max-bytes"},
        {fit + "--target-psnr 0", "--target-psnr"},
        {fit + "--target-psnr nan", "--target-psnr"},
        {fit + "--sweeps -1", "--sweeps"},
        {fit + "--seed ''", "--seed"},                  // was 0, not the default
        {fit + "--seed -3", "--seed"},
        {fit + "--holdout 1", "--holdout"},
        {fit + "--refine-passes 0", "--refine-passes"},  // no images: the default budget
        {fit + "--refine-passes inf", "--refine-passes"},
        {eval + "--holdout nan", "--holdout"},          // evaluated everything
        {eval + "--holdout -1", "--holdout"},
        {eval + "--holdout 1e300", "--holdout"},
        // 10000 is a square: the message said it was not.
        {"-q gen plane --size 8 --spp 10000 -o " + q(dir / "set"), "--spp 10000: at most 1024"},
    };
    for (const auto& [args, option] : cases) {
        const auto r = lvst::test_cli::lvst_run(args, dir / "lvst.log");
        INFO(args << " -> " << r.output);
        CHECK(r.status != 0);
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK(r.output.find(option) != std::string::npos);
        CHECK(r.output.size() < 200);  // the range as a person writes it, no 300-digit bound
    }
    CHECK_FALSE(fs::exists(dir / "m.lvst"));
}

TEST_CASE("a path that cannot be looked at is one line naming it and the reason",
          "[fit][cli][bad-input]") {
    const fs::path dir = lvst::test_cli::scratch_dir("output_policy_cli", "link_loop");
    fs::create_symlink(dir / "loop", dir / "loop");  // every lookup through it fails (ELOOP)
    const fs::path m = dir / "loop" / "m.lvst";
    for (const std::string& args :
         {"info " + q(m), "pack " + q(m) + " -o " + q(dir / "m.lvstpack"),
          "eval " + q(m) + " " + q(dir / "loop" / "btf"),
          "synth " + q(m) + " -o " + q(dir / "big.lvst") + " --size 64"}) {  // (view: gl tests)
        const auto r = lvst::test_cli::lvst_run("-q " + args, dir / "lvst.log");
        INFO(args << " -> " << r.output);
        CHECK(r.status != 0);
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK(r.output.find("loop/") != std::string::npos);
        CHECK(r.output.find("Too many levels of symbolic links") != std::string::npos);
        CHECK(r.output.find("filesystem error") == std::string::npos);  // the library's form
    }
}
