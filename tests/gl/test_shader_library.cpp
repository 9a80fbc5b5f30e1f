// The GLSL library as files: structure rules, and every entry point compiles in both dialects
// (glslangValidator, the Khronos reference front end, independent of the GL driver).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <lvst/runtime/gl/shader_library.hpp>

#include "gl/gl_test_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::gl;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The text without // comments (the files describe themselves in comments).
std::string code_only(std::string_view text) {
    std::string out;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        line = line.substr(0, line.find("//"));
        out.append(line).push_back('\n');
        pos = end + 1;
    }
    return out;
}

fs::path source_path(const std::string& tag, const std::string& stage) {
    return fs::path(LVST_TEST_TMP) / "glslang" / (tag + "." + stage);
}

void write_source(const std::string& source, const std::string& tag, const std::string& stage) {
    fs::create_directories(source_path(tag, stage).parent_path());
    std::ofstream f(source_path(tag, stage));
    f << source;
}

// Runs glslangValidator on the (quoted) file list; returns its exit status, output in `log`.
int run_validator(const std::string& files, std::string& log) {
    const fs::path out = fs::path(LVST_TEST_TMP) / "glslang" / "validator.log";
    const std::string cmd = "glslangValidator" + files + " > \"" + out.string() + "\" 2>&1";
    const int rc = std::system(cmd.c_str());
    log = gl::test::read_text_file(out);
    return rc;
}

}  // namespace

TEST_CASE("shader include files are guarded and have neither #version nor main", "[gl][shaders]") {
    int includes = 0;
    for (const std::string& name : shader_file_names()) {
        const std::string text = code_only(shader_file(name));
        INFO(name);
        CHECK(text.find("#version") == std::string::npos);
        if (ends_with(name, ".glsl")) {
            ++includes;
            CHECK(text.find("main(") == std::string::npos);
            std::string guard = name.substr(0, name.size() - 5);
            for (char& c : guard)
                c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
            guard += "_GLSL";
            CHECK(text.find("#ifndef " + guard) != std::string::npos);
            CHECK(text.find("#define " + guard) != std::string::npos);
        } else {
            CHECK(text.find("void main()") != std::string::npos);
        }
    }
    CHECK(includes >= 3);
}

TEST_CASE("shader library functions are lvst_ prefixed", "[gl][shaders]") {
    // Top-level function definitions: "<type> <name>(" at the start of a line.
    const std::regex def(R"(^(?:void|float|int|bool|vec[234]|mat[34]|LvstTexel)\s+(\w+)\s*\()");
    int functions = 0;
    for (const std::string& name : shader_file_names()) {
        if (!ends_with(name, ".glsl")) continue;
        std::istringstream in{std::string(shader_file(name))};
        std::string line;
        while (std::getline(in, line)) {
            std::smatch m;
            if (std::regex_search(line, m, def)) {
                ++functions;
                INFO(name << ": " << line);
                CHECK(m[1].str().rfind("lvst_", 0) == 0);
            }
        }
    }
    CHECK(functions >= 10);
}

TEST_CASE("every entry point compiles as GLSL 3.30 core and GLSL ES 3.00", "[gl][shaders]") {
    REQUIRE(std::system("glslangValidator --version > /dev/null 2>&1") == 0);
    struct Variant {
        const char* name;
        ShaderFeatures features;
    };
    std::vector<Variant> variants;
    {
        ShaderFeatures f;
        f.layer_count = 3;
        variants.push_back({"diffuse3", f});
        f.brdf = BrdfModel::Lafortune;
        variants.push_back({"lafortune3", f});
        f.shadows = false;
        f.shell_coverage = true;
        variants.push_back({"lafortune3_noshadow_coverage", f});
        f = ShaderFeatures{};
        f.layer_count = 1;
        variants.push_back({"diffuse1", f});
        f.layer_count = kMaxShaderLayers;
        f.brdf = BrdfModel::Lafortune;
        variants.push_back({"lafortune16", f});
        f = ShaderFeatures{};
        f.layer_count = 4;
        f.level_of_detail = true;
        variants.push_back({"diffuse4_lod", f});
        f.slab = true;
        variants.push_back({"diffuse4_lod_slab", f});
        f.slab = false;
        f.brdf = BrdfModel::Lafortune;
        f.shadows = false;
        variants.push_back({"lafortune4_noshadow_lod", f});
    }
    // Every (entry, variant, dialect, stage) is written out; one glslangValidator run checks
    // them all, and only when it fails are the files checked one by one to name the culprit.
    std::vector<std::pair<std::string, std::string>> files;  // tag, stage
    for (const ShaderEntry entry : kAllShaderEntries) {
        const ShaderStageFiles stages = shader_entry_files(entry);
        for (const auto& v : variants) {
            for (const GlslDialect d : {GlslDialect::Glsl330Core, GlslDialect::Essl300}) {
                const std::string tag = std::string(shader_entry_name(entry)) + "_" + v.name +
                                        (d == GlslDialect::Essl300 ? "_es300" : "_gl330");
                write_source(assemble_shader(stages.vertex, d, v.features), tag, "vert");
                write_source(assemble_shader(stages.fragment, d, v.features), tag, "frag");
                files.emplace_back(tag, "vert");
                files.emplace_back(tag, "frag");
            }
        }
    }
    CHECK(files.size() == 4 * 8 * 2 * 2);
    std::string all;
    for (const auto& [tag, stage] : files) all += " \"" + source_path(tag, stage).string() + "\"";
    std::string log;
    if (run_validator(all, log) != 0) {
        for (const auto& [tag, stage] : files) {
            const int rc = run_validator(" \"" + source_path(tag, stage).string() + "\"", log);
            INFO(tag << "." << stage << ":\n" << log);
            CHECK(rc == 0);
        }
    }
}

TEST_CASE("assembled shaders start with the dialect's version and carry the feature switches",
          "[gl][shaders]") {
    ShaderFeatures f;
    f.layer_count = 5;
    f.brdf = BrdfModel::Lafortune;
    f.shadows = false;
    const std::string gl = assemble_shader("lvst_parallax.frag", GlslDialect::Glsl330Core, f);
    const std::string es = assemble_shader("lvst_parallax.frag", GlslDialect::Essl300, f);
    CHECK(gl.rfind("#version 330 core\n", 0) == 0);
    CHECK(es.rfind("#version 300 es\n", 0) == 0);
    for (const std::string* s : {&gl, &es}) {
        CHECK(s->find("#define LVST_LAYER_COUNT 5\n") != std::string::npos);
        CHECK(s->find("#define LVST_BRDF_LAFORTUNE 1\n") != std::string::npos);
        CHECK(s->find("#define LVST_SHADOWS 0\n") != std::string::npos);
        CHECK(s->find("#define LVST_SLAB 0\n") != std::string::npos);
        // The bindings are stated, for GLSL that can use them and for the #ifndef defaults.
        CHECK(s->find("#define LVST_MATERIAL_BINDING 2\n") != std::string::npos);
        CHECK(s->find("#define LVST_BASE_COLOR_UNIT 2\n") != std::string::npos);
        CHECK(s->find("#include") == std::string::npos);
        // lvst_common.glsl is included by two files but expanded once.
        const auto first = s->find("uniform LvstMaterial {");
        REQUIRE(first != std::string::npos);
        CHECK(s->find("uniform LvstMaterial {", first + 1) == std::string::npos);
        // The lookups map window positions through the layer textures' extent.
        CHECK(s->find("vec4 lvst_extent;", first) != std::string::npos);
    }
    // The material decides the slab reading (and the layers and the BRDF).
    const float heights[] = {1.f, 0.f};
    Material slab = Material::create(4, 4, BrdfModel::Diffuse, heights, true);
    slab.transmittance = Transmittance::Slab;
    const ShaderFeatures of_slab = ShaderFeatures::of(slab);
    CHECK(of_slab.layer_count == 2);
    CHECK(assemble_shader("lvst_parallax.frag", GlslDialect::Glsl330Core, of_slab)
              .find("#define LVST_SLAB 1\n") != std::string::npos);
    f.layer_count = kMaxShaderLayers + 1;
    CHECK_THROWS_AS(assemble_shader("lvst_parallax.frag", GlslDialect::Glsl330Core, f),
                    std::invalid_argument);
    CHECK_THROWS_AS(shader_file("no_such.glsl"), std::out_of_range);
}
