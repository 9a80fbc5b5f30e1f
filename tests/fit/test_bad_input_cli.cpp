// Bad input that must lose nothing (README.md, "The command line": one clear line, a non-zero
// exit, nothing existing overwritten), each case found by a probe of the `lvst` command line:
// manifest names that reach outside the data set, render-btf and synth outputs that would
// replace their inputs, unreadable parts of a UBO2003 folder, and option values out of range.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"
#include "test_fit_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

namespace {

fs::path scratch(const std::string& name) {
    return lvst::test_cli::scratch_dir("bad_input_cli", name);
}

std::string q(const fs::path& p) { return lvst::test_cli::quoted(p); }

using lvst::test_cli::Run;

// Runs `lvst ARGS` with its output logged in `dir`.
Run lvst_run(const std::string& args, const fs::path& dir) {
    return lvst::test_cli::lvst_run(args, dir / "lvst.log");
}

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void spit(const fs::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
}

// A 4-sample 8x8 data set and a material of the same size, both made in well under a second.
struct Fixture {
    fs::path dir, data, material;
    explicit Fixture(const std::string& name) : dir(scratch(name)) {
        data = dir / "btf";
        material = dir / "m.lvst";
        const Run r = lvst_run("-q gen plane --size 8 --views 2 --lights 2 -o " + q(data), dir);
        REQUIRE(r.status == 0);
        write_material(fit::test::known_material(8, {0.f}, BrdfModel::Diffuse, 3), material);
    }
    nlohmann::json manifest() const { return nlohmann::json::parse(slurp(data / "btf.json")); }
};

// Names of the entries of `folder` that start with '.' (temporary folders left behind).
int hidden_entries(const fs::path& folder) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(folder))
        n += e.path().filename().string().starts_with(".");
    return n;
}

}  // namespace

TEST_CASE("manifest file names must stay inside the data set folder", "[fit][cli][bad-input][slow]") {
    Fixture f("manifest_names");
    const nlohmann::json good = f.manifest();
    const std::string first = good["samples"][0]["file"].get<std::string>();
    // A '..' that stays inside ("a/../b.png") is refused as well: names are checked as written.
    const std::string escapes[] = {"../escaped.png", (f.dir / "absolute.png").string(),
                                   "tv000_pv000/../../escaped.png", "a/../" + first};
    for (const std::string& name : escapes) {
        INFO(name);
        nlohmann::json j = good;
        j["samples"][1]["file"] = name;
        spit(f.data / "btf.json", j.dump(2));
        // A reader (info) and the writer that joins names onto -o (render-btf) both refuse.
        Run r = lvst_run("info " + q(f.data), f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("btf.json") != std::string::npos);
        CHECK(r.output.find("samples[1].file") != std::string::npos);
        if (name == escapes[0]) {  // one is enough: the refusal is the reader's
            r = lvst_run("-q render-btf " + q(f.material) + " --like " + q(f.data) + " -o " +
                             q(f.dir / "out"),
                         f.dir);
            CHECK(r.status != 0);
            CHECK(r.output.find("samples[1].file") != std::string::npos);
        }
        CHECK_FALSE(fs::exists(f.dir / "escaped.png"));
        CHECK_FALSE(fs::exists(f.dir / "absolute.png"));
        CHECK_FALSE(fs::exists(f.dir / "out"));
    }
    // A relative name spelled with './' is fine.
    nlohmann::json j = good;
    j["samples"][0]["file"] = "./" + first;
    spit(f.data / "btf.json", j.dump(2));
    CHECK(lvst_run("info " + q(f.data), f.dir).status == 0);
}

TEST_CASE("render-btf never writes into its inputs or a foreign folder, and replaces its own "
          "output whole",
          "[fit][cli][bad-input][slow]") {
    Fixture f("render_btf_outputs");
    const std::string truth = slurp(f.data / "btf.json");
    const std::string render = "-q render-btf " + q(f.material) + " --like " + q(f.data) + " -o ";

    SECTION("the --like folder, inside it, or the material") {
        for (const fs::path& out : {f.data, f.data / "sub", f.data / ".", f.material,
                                    f.material / "x"}) {
            INFO(out);
            const Run r = lvst_run(render + q(out), f.dir);
            CHECK(r.status != 0);
            CHECK(r.output.find("choose another output folder") != std::string::npos);
        }
        CHECK(slurp(f.data / "btf.json") == truth);
        CHECK_FALSE(fs::exists(f.data / "sub"));
        CHECK(read_material(f.material).width == 8);
    }
    SECTION("a folder holding an input") {
        // -o the scratch folder itself would replace btf/ and m.lvst with it.
        const Run r = lvst_run(render + q(f.dir), f.dir);
        CHECK(r.status != 0);
        CHECK(slurp(f.data / "btf.json") == truth);
    }
    SECTION("an existing folder that is not a render-btf output") {
        fs::create_directories(f.dir / "mine");
        spit(f.dir / "mine" / "notes.txt", "keep me");
        const Run r = lvst_run(render + q(f.dir / "mine"), f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("not a render-btf output") != std::string::npos);
        CHECK(slurp(f.dir / "mine" / "notes.txt") == "keep me");
        // Another data set is not a render-btf output either (no "rendered_from").
        fs::copy(f.data, f.dir / "other", fs::copy_options::recursive);
        CHECK(lvst_run(render + q(f.dir / "other"), f.dir).status != 0);
        CHECK(slurp(f.dir / "other" / "btf.json") == truth);
    }
    SECTION("a fresh, an empty and a previous output") {
        fs::create_directories(f.dir / "empty");
        REQUIRE(lvst_run(render + q(f.dir / "empty"), f.dir).status == 0);
        const Run r = lvst_run(render + q(f.dir / "out"), f.dir);
        REQUIRE(r.status == 0);
        const nlohmann::json j = nlohmann::json::parse(slurp(f.dir / "out" / "btf.json"));
        REQUIRE(j.contains("rendered_from"));
        CHECK(j["samples"].size() == f.manifest()["samples"].size());
        // The rerun replaces the whole folder: what was added in between is gone, and no
        // temporary sibling is left.
        spit(f.dir / "out" / "stale.png", "x");
        REQUIRE(lvst_run(render + q(f.dir / "out/"), f.dir).status == 0);
        CHECK_FALSE(fs::exists(f.dir / "out" / "stale.png"));
        CHECK(fs::exists(f.dir / "out" / j["samples"][0]["file"].get<std::string>()));
        CHECK(hidden_entries(f.dir) == 0);
        // The output is a data set in its own right.
        CHECK(lvst_run("info " + q(f.dir / "out"), f.dir).status == 0);
    }
}

TEST_CASE("synth --map may not land inside the exemplar or the output material",
          "[fit][cli][bad-input]") {
    const fs::path dir = scratch("synth_map");
    write_material(fit::test::known_material(16, {1.f, 0.f}, BrdfModel::Diffuse, 5),
                   dir / "ex.lvst");
    const std::string layer = slurp(dir / "ex.lvst" / "layer_00.exr");
    const std::string synth =
        "-q synth " + q(dir / "ex.lvst") + " -o " + q(dir / "big.lvst") + " --size 20 --map ";
    Run r = lvst_run(synth + q(dir / "ex.lvst" / "layer_00.exr"), dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("inside the exemplar") != std::string::npos);
    CHECK(slurp(dir / "ex.lvst" / "layer_00.exr") == layer);
    r = lvst_run(synth + q(dir / "big.lvst" / "layer_01.exr"), dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("inside the output material") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "big.lvst"));
    // The output inside the exemplar is refused too.
    r = lvst_run("-q synth " + q(dir / "ex.lvst") + " -o " + q(dir / "ex.lvst" / "in.lvst") +
                     " --size 20",
                 dir);
    CHECK(r.status != 0);
    CHECK_FALSE(fs::exists(dir / "ex.lvst" / "in.lvst"));
}

TEST_CASE("synth leaves the existing output and its map as they were when the map cannot be "
          "written",
          "[fit][cli][bad-input]") {
    const fs::path dir = scratch("synth_map_fails");
    write_material(fit::test::known_material(16, {1.f, 0.f}, BrdfModel::Diffuse, 5),
                   dir / "ex.lvst");
    const std::string synth = "-q synth " + q(dir / "ex.lvst") + " -o " + q(dir / "out.lvst");
    REQUIRE(lvst_run(synth + " --size 12", dir).status == 0);
    const std::string json = slurp(dir / "out.lvst" / "material.json");
    const std::string map = slurp(dir / "out.lvst" / "synth_map.exr");
    // No writer for the extension: found only when the map is written, after the work.
    const Run r = lvst_run(synth + " --size 14 --map " + q(dir / "map.txt"), dir);
    INFO(r.output);
    CHECK(r.status != 0);
    CHECK(r.output.find("map.txt: cannot write coordinate map") != std::string::npos);
    CHECK(r.output.find("/.") == std::string::npos);  // not the hidden temporary's name
    CHECK(slurp(dir / "out.lvst" / "material.json") == json);
    CHECK(slurp(dir / "out.lvst" / "synth_map.exr") == map);
    CHECK(read_material(dir / "out.lvst").width == 12);
    CHECK(hidden_entries(dir) == 0);
}

TEST_CASE("an unreadable part of a UBO2003 folder is an error, not a smaller data set",
          "[fit][cli][bad-input][slow]") {
    Fixture f("ubo2003_unreadable");
    fs::remove(f.data / "btf.json");  // the UBO2003 scan, not the manifest
    REQUIRE(lvst_run("info " + q(f.data), f.dir).status == 0);
    // Tests run as root, where permission bits do not stop a listing; a dangling link where a
    // view folder is expected (and one where an image is) reaches the same refusal: the entry
    // cannot be read, so the data set is not what the folder says it is.
    SECTION("a view folder") {
        fs::create_directory_symlink(f.dir / "gone", f.data / "tv045_pv090");
        const Run r = lvst_run("-q fit " + q(f.data) + " -o " + q(f.dir / "fit.lvst") +
                                   " --layers 1 --heights 0:1",
                               f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("tv045_pv090") != std::string::npos);
        CHECK_FALSE(fs::exists(f.dir / "fit.lvst"));
    }
    SECTION("an image in a view folder") {
        fs::path view;
        for (const auto& e : fs::directory_iterator(f.data))
            if (e.is_directory()) view = e.path();
        REQUIRE(!view.empty());
        fs::create_symlink(f.dir / "gone.png", view / "00099 tl010 pl010 tv010 pv010.png");
        const Run r = lvst_run("info " + q(f.data), f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("00099 tl010") != std::string::npos);
    }
    SECTION("hidden entries and non-image names are not data") {
        fs::create_directory_symlink(f.dir / "gone", f.data / ".tmp-writer");
        fs::create_symlink(f.dir / "gone.txt", f.data / "notes.txt");
        CHECK(lvst_run("info " + q(f.data), f.dir).status == 0);
    }
}

TEST_CASE("option values out of range and outputs that cannot be written fail up front",
          "[fit][cli][bad-input][slow]") {
    Fixture f("options");
    for (const char* cap : {"-1", "nan", "90"}) {
        INFO(cap);
        const Run r = lvst_run("-q eval " + q(f.material) + " " + q(f.data) + " --theta-cap " + cap,
                         f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("--theta-cap") != std::string::npos);
        CHECK(r.output.find("RMSE") == std::string::npos);
    }
    // render-btf's range check lets no NaN through either.
    Run r = lvst_run("-q render-btf " + q(f.material) + " --like " + q(f.data) + " -o " +
                         q(f.dir / "out") + " --theta-cap nan",
                     f.dir);
    CHECK(r.status != 0);
    CHECK_FALSE(fs::exists(f.dir / "out"));
    // fit checks its output before it reads anything: with a missing data set the error still
    // names the output.
    fs::create_directories(f.dir / "notes");
    spit(f.dir / "notes" / "a.txt", "keep me");
    r = lvst_run("-q fit " + q(f.dir / "missing") + " -o " + q(f.dir / "notes"), f.dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("not an .lvst material folder") != std::string::npos);
    spit(f.dir / "file", "x");
    r = lvst_run("-q fit " + q(f.dir / "missing") + " -o " + q(f.dir / "file" / "m.lvst"), f.dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("is not a folder") != std::string::npos);

    // The refinement's budget: a count of steps or off, before any work is done.
    for (const char* steps : {"-3", "nan", "2x", "1e9"}) {
        INFO(steps);
        r = lvst_run("-q fit " + q(f.data) + " -o " + q(f.dir / "refined.lvst") + " --refine " + steps,
                     f.dir);
        CHECK(r.status != 0);
        CHECK(r.output.find("--refine") != std::string::npos);
        CHECK_FALSE(fs::exists(f.dir / "refined.lvst"));
    }
    r = lvst_run("--threads -1 info " + q(f.material), f.dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("0..4096") != std::string::npos);
    CHECK(r.output.size() < 200);  // no 309-digit bound
    r = lvst_run("frobnicate", f.dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("unknown command 'frobnicate'") != std::string::npos);
    r = lvst_run("-q", f.dir);
    CHECK(r.status != 0);
    CHECK(r.output.find("a command is required") != std::string::npos);
}
