// `lvst eval` end to end on data made by `lvst gen`: whole-image figures and coverage in the
// JSON, and `--baselines` (kNN, PCA at equal storage, one layer) printed as one table and
// written under "baselines".
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using lvst::test_cli::lvst_run;
using lvst::test_cli::read_json;
using lvst::test_cli::Run;

namespace {

fs::path scratch(const std::string& name) { return lvst::test_cli::scratch_dir("eval_cli", name); }

std::string q(const fs::path& p) { return lvst::test_cli::quoted(p); }

}  // namespace

// The data of every section, made once per test process (Catch2 runs the test case's body
// again for each section): a 16x16 window onto pebbles (not tileable: oblique views look beyond
// it), 9 lights x 81 views, and a fast two-layer fit on 80% of it.
static const fs::path& prepared() {
    static const fs::path dir = [] {
        const fs::path d = scratch("baselines");
        Run r = lvst_run("-q gen pebbles --size 16 --lights 9 --height 2 -o " + q(d / "btf"),
                         d / "gen.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        r = lvst_run("-q --threads 2 fit " + q(d / "btf") + " -o " + q(d / "m.lvst") +
                         " --layers 2 --heights 0:2 --sweeps 1 --max-samples 64 --holdout 0.2 "
                         "--seed 4 --refine off",  // layers where placed: the baseline's middle at 1
                     d / "fit.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        return d;
    }();
    return dir;
}

TEST_CASE("lvst eval --baselines prints one table and writes the baselines to the JSON",
          "[fit][eval][cli][slow]") {
    const fs::path dir = prepared();
    const std::string split = " --holdout 0.2 --seed 4";
    Run r;

    SECTION("training set from the --holdout split") {
        r = lvst_run("-q --threads 2 eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + split +
                         " --baselines --json " + q(dir / "eval.json"),
                     dir / "eval.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        for (const char* row : {"LVST (2 layers)", "kNN (k=4)", "PCA (", "one layer", "view theta"})
            CHECK(r.output.find(row) != std::string::npos);
        const nlohmann::json j = read_json(dir / "eval.json");
        // The keys that existed before stay.
        CHECK(j["subset"] == "holdout");
        CHECK(j["overall"].contains("psnr_srgb"));
        CHECK(j["overall"].contains("rmse"));
        CHECK(j["by_view_theta"].size() == 6);
        // Whole images: every pixel of every held-out image counts.
        const std::size_t samples = j["overall"]["samples"].get<std::size_t>();
        CHECK(j["overall"]["pixels"].get<std::size_t>() == samples * 16 * 16);
        CHECK(j["coverage"].get<double>() > 0.0);
        CHECK(j["coverage"].get<double>() <= 1.0);
        CHECK(j["overall"].contains("psnr_srgb_half"));
        CHECK(j.contains("valid_only"));

        const nlohmann::json& b = j["baselines"];
        const std::size_t held = samples;
        CHECK(b["train_samples"].get<std::size_t>() == 729 - held);
        for (const char* m : {"lvst", "knn", "pca", "one_layer"}) {
            INFO(m);
            REQUIRE(b["methods"].contains(m));
            const nlohmann::json& e = b["methods"][m];
            for (const char* key : {"psnr_srgb", "psnr_srgb_half", "rmse", "floats",
                                    "build_seconds", "eval_seconds", "by_view_theta"})
                CHECK(e.contains(key));
            CHECK(e["samples"].get<std::size_t>() == held);
            // On ray-traced pebbles every method is far from exact and far from noise.
            CHECK(e["psnr_srgb"].get<double>() > 8.0);
            CHECK(e["psnr_srgb"].get<double>() < 60.0);
        }
        const auto floats = [&](const char* m) {
            return b["methods"][m]["floats"].get<std::size_t>();
        };
        CHECK(floats("pca") <= floats("lvst"));
        CHECK(floats("knn") == (729 - held) * 16 * 16 * 3);
        CHECK(b["methods"]["one_layer"]["height"].get<double>() == Approx(1.0));
        CHECK(b["methods"]["lvst"]["build_seconds"].get<double>() > 0.0);  // from material.json
        CHECK(b["methods"]["one_layer"]["build_seconds"].get<double>() > 0.0);
        CHECK(b["methods"]["lvst"]["psnr_srgb"] == j["overall"]["psnr_srgb"]);
    }

    SECTION("a separate training set with --train") {
        // Evaluate on views the capture never had, the baselines trained on all of it.
        r = lvst_run(
            "-q gen pebbles --size 16 --lights 9 --height 2 --grazing -o " + q(dir / "grazing"),
            dir / "gen_g.log");
        REQUIRE(r.status == 0);
        r = lvst_run("-q --threads 2 eval " + q(dir / "m.lvst") + " " + q(dir / "grazing") +
                         " --baselines --train " + q(dir / "btf") + " --json " +
                         q(dir / "grazing.json"),
                     dir / "eval_g.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        const nlohmann::json j = read_json(dir / "grazing.json");
        CHECK(j["baselines"]["train_samples"] == 729);
        CHECK(j["subset"] == "all");
        // At 76-80 degrees a 2-texel-high layer is seen up to 11 texels beyond the window.
        CHECK(j["coverage"].get<double>() < 1.0);
        CHECK(r.output.find("coverage") != std::string::npos);
    }

    SECTION("bad combinations are refused with one line naming the option") {
        r = lvst_run("-q eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + " --baselines",
                     dir / "bad1.log");
        CHECK(r.status != 0);
        CHECK(r.output.find("--baselines") != std::string::npos);
        r = lvst_run(
            "-q eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + " --train " + q(dir / "btf"),
            dir / "bad2.log");
        CHECK(r.status != 0);
        CHECK(r.output.find("--train") != std::string::npos);
        r = lvst_run("-q eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + split +
                         " --baselines --methods knn,spline",
                     dir / "bad3.log");
        CHECK(r.status != 0);
        CHECK(r.output.find("unknown baseline 'spline'") != std::string::npos);
        r = lvst_run("-q eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + split +
                         " --methods knn",
                     dir / "bad4.log");
        CHECK(r.status != 0);
        CHECK(r.output.find("--methods") != std::string::npos);
    }

    SECTION("--methods evaluates the baselines it names and no other") {
        r = lvst_run("-q --threads 2 eval " + q(dir / "m.lvst") + " " + q(dir / "btf") + split +
                         " --baselines --methods knn --json " + q(dir / "knn.json"),
                     dir / "knn.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        const nlohmann::json methods = read_json(dir / "knn.json")["baselines"]["methods"];
        CHECK(methods.contains("lvst"));
        CHECK(methods.contains("knn"));
        CHECK(!methods.contains("pca"));
        CHECK(!methods.contains("one_layer"));
    }
}
