// The GLSL library as files: structure rules, every entry point compiles in every dialect
// (glslangValidator, the Khronos reference front end, independent of the GL driver), and under
// Vulkan to SPIR-V that spirv-val accepts, with stages that match by location and descriptors
// that do not collide.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

struct Variant {
    std::string name;
    ShaderFeatures features;
};

// Representative switch combinations for the GL dialects.
std::vector<Variant> gl_variants() {
    std::vector<Variant> variants;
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
    f.collapse = true;
    variants.push_back({"diffuse4_lod_collapse", f});
    f.collapse = false;
    f.shell_layer = 2;  // one layer per shells program
    f.visible_normals = f.particle_phase = f.correlated_shadows = false;
    variants.push_back({"diffuse4_lod_layer2_plain_reading", f});
    f.shell_layer = -1;
    f.visible_normals = f.particle_phase = f.correlated_shadows = true;
    f.slab = true;
    variants.push_back({"diffuse4_lod_slab", f});
    f.slab = false;
    f.brdf = BrdfModel::Lafortune;
    f.shadows = false;
    variants.push_back({"lafortune4_noshadow_lod", f});
    // Every light and the SH environment (the loop over lvst_lights, ints in the block).
    f = ShaderFeatures{};
    f.layer_count = 3;
    f.brdf = BrdfModel::Lafortune;
    f.level_of_detail = true;
    f.max_lights = kMaxLights;
    f.environment = true;
    variants.push_back({"lafortune3_lod_lights_sh", f});
    // The asset's planes in place of lvst_layers, with and without level of detail.
    f = ShaderFeatures{};
    f.layer_count = 4;
    f.planes = true;
    variants.push_back({"diffuse4_planes", f});
    f.brdf = BrdfModel::Lafortune;
    f.level_of_detail = true;
    variants.push_back({"lafortune4_planes_lod", f});
    return variants;
}

// Every combination of the switches that `entry` reads (LVST_SHELL_COVERAGE: shells only), the
// layer count cycling through 1, 3 and 16.
std::vector<Variant> all_switch_combinations(ShaderEntry entry) {
    const int switches = entry == ShaderEntry::Shells ? 6 : 5;
    const int counts[] = {1, 3, kMaxShaderLayers};
    std::vector<Variant> variants;
    for (int bits = 0; bits < (1 << switches); ++bits) {
        ShaderFeatures f;
        f.layer_count = counts[bits % 3];
        f.brdf = (bits & 1) ? BrdfModel::Lafortune : BrdfModel::Diffuse;
        f.slab = (bits & 2) != 0;
        f.shadows = (bits & 4) != 0;
        f.level_of_detail = (bits & 8) != 0;
        f.object_push_constant = (bits & 16) != 0;
        f.shell_coverage = (bits & 32) != 0;
        // The switches that only take lookups or terms out, folded onto the bits above (each
        // value is compiled with every other switch in some variant).
        f.ambient = (bits & 1) == 0;
        f.shadow_layers = (bits & 8) != 0 ? 2 : 0;
        f.transmittance_cutoff = (bits & 2) != 0 ? 1.f / 256.f : 0.f;
        // XORs of two bits each: every value of these meets both values of those bits.
        f.environment = f.ambient && (((bits >> 1) ^ (bits >> 3)) & 1) != 0;
        f.max_lights = (((bits >> 2) ^ (bits >> 4)) & 1) != 0 ? kMaxLights : 1;
        f.planes = ((bits ^ (bits >> 3)) & 1) != 0;
        f.collapse = f.level_of_detail && !f.planes && (bits & 4) != 0;
        f.visible_normals = ((bits ^ (bits >> 2)) & 1) != 0;
        f.particle_phase = (((bits >> 1) ^ (bits >> 4)) & 1) != 0;
        f.correlated_shadows = (((bits >> 3) ^ (bits >> 4)) & 1) != 0;
        // Shells: the instanced program and the one of a single layer (the last, the first).
        if (entry == ShaderEntry::Shells && ((bits >> 2) & 1) != 0)
            f.shell_layer = ((bits >> 4) & 1) != 0 ? f.layer_count - 1 : 0;
        std::ostringstream name;
        name << 'n' << f.layer_count << '_' << bits;
        variants.push_back({name.str(), f});
    }
    return variants;
}

// What a SPIR-V module shows of its interface, read from the spirv-dis text: user inputs and
// outputs by location ("type" or "type flat"), descriptors by resource name (set, binding)
// and the push constant blocks.
struct SpirvInterface {
    std::map<int, std::string> inputs;
    std::map<int, std::string> outputs;
    std::map<std::string, std::pair<int, int>> descriptors;
    std::set<std::string> push_constants;
    int unlocated = 0;  // user inputs and outputs without a location
};

SpirvInterface read_interface(const std::string& disassembly) {
    std::map<std::string, std::string> names, pointee;
    std::map<std::string, int> location, set, binding;
    std::set<std::string> flat, builtin;
    std::vector<std::pair<std::string, std::pair<std::string, std::string>>> variables;
    std::istringstream in(disassembly);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::vector<std::string> w;
        for (std::string word; words >> word;) w.push_back(word);
        if (w.size() >= 3 && w[0] == "OpName") {
            names[w[1]] = w[2].size() >= 2 ? w[2].substr(1, w[2].size() - 2) : "";
        } else if (w.size() >= 3 && w[0] == "OpDecorate") {
            if (w[2] == "Location" && w.size() >= 4) location[w[1]] = std::stoi(w[3]);
            if (w[2] == "DescriptorSet" && w.size() >= 4) set[w[1]] = std::stoi(w[3]);
            if (w[2] == "Binding" && w.size() >= 4) binding[w[1]] = std::stoi(w[3]);
            if (w[2] == "Flat") flat.insert(w[1]);
            if (w[2] == "BuiltIn") builtin.insert(w[1]);
        } else if (w.size() >= 5 && w[1] == "=" && w[2] == "OpTypePointer") {
            pointee[w[0]] = w[4];
        } else if (w.size() >= 5 && w[1] == "=" && w[2] == "OpVariable") {
            variables.push_back({w[0], {w[3], w[4]}});
        }
    }
    SpirvInterface r;
    for (const auto& [id, type_and_storage] : variables) {
        const auto& [pointer, storage] = type_and_storage;
        const std::string type = pointee.count(pointer) ? pointee[pointer] : pointer;
        if (storage == "Input" || storage == "Output") {
            // Built-ins: decorated variables, or the gl_PerVertex block (member decorations).
            if (builtin.count(id) || names[type] == "gl_PerVertex") continue;
            if (!location.count(id)) {
                ++r.unlocated;
                continue;
            }
            (storage == "Input" ? r.inputs : r.outputs)[location[id]] =
                type + (flat.count(id) ? " flat" : "");
        } else if (storage == "Uniform" || storage == "UniformConstant" ||
                   storage == "PushConstant") {
            // Anonymous blocks are named by their block type.
            const std::string name = names[id].empty() ? names[type] : names[id];
            if (storage == "PushConstant") {
                r.push_constants.insert(name);
            } else {
                r.descriptors[name] = {set.count(id) ? set[id] : -1,
                                       binding.count(id) ? binding[id] : -1};
            }
        }
    }
    return r;
}

fs::path spirv_dir(const std::string& tag) { return fs::path(LVST_TEST_TMP) / "spirv" / tag; }

// Compiles the vertex and fragment source of one pipeline for Vulkan 1.0 (glslangValidator -V
// links the two stages, which checks the varyings that share a name), validates both modules
// with spirv-val and disassembles them. Returns the exit status, the tools' output in `log`.
int compile_spirv(const std::string& tag, const std::string& vertex, const std::string& fragment,
                  std::string& log, SpirvInterface& vs, SpirvInterface& fs_) {
    const fs::path dir = spirv_dir(tag);
    fs::create_directories(dir);
    std::ofstream(dir / "lvst.vert") << vertex;
    std::ofstream(dir / "lvst.frag") << fragment;
    const std::string env = " --target-env vulkan1.0 ";
    const std::string cmd = "cd \"" + dir.string() + "\" && rm -f vert.spv frag.spv && " +
                            "glslangValidator -w -V" + env + "lvst.vert lvst.frag > log.txt 2>&1" +
                            " && spirv-val" + env + "vert.spv >> log.txt 2>&1" + " && spirv-val" +
                            env + "frag.spv >> log.txt 2>&1" +
                            " && spirv-dis -o vert.dis vert.spv >> log.txt 2>&1" +
                            " && spirv-dis -o frag.dis frag.spv >> log.txt 2>&1";
    const int rc = std::system(cmd.c_str());
    log = gl::test::read_text_file(dir / "log.txt");
    if (rc == 0) {
        vs = read_interface(gl::test::read_text_file(dir / "vert.dis"));
        fs_ = read_interface(gl::test::read_text_file(dir / "frag.dis"));
    }
    return rc;
}

bool spirv_tools_present() {
    return std::system("glslangValidator --version > /dev/null 2>&1") == 0 &&
           std::system("spirv-val --version > /dev/null 2>&1") == 0 &&
           std::system("spirv-dis --version > /dev/null 2>&1") == 0;
}

// A vertex stage's varyings against the fragment stage's: the same locations with the same
// types and interpolation, each way. Empty when they match, else what differs.
std::string interface_mismatch(const SpirvInterface& vs, const SpirvInterface& fs_) {
    std::ostringstream out;
    for (const auto& [loc, type] : vs.outputs) {
        const auto it = fs_.inputs.find(loc);
        if (it == fs_.inputs.end()) {
            out << "vertex output location " << loc << " (" << type << ") is not read\n";
        } else if (it->second != type) {
            out << "location " << loc << ": vertex " << type << ", fragment " << it->second
                << '\n';
        }
    }
    for (const auto& [loc, type] : fs_.inputs) {
        if (!vs.outputs.count(loc))
            out << "fragment input location " << loc << " (" << type << ") is not written\n";
    }
    return out.str();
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

TEST_CASE("every entry point compiles as GLSL 3.30 core, GLSL ES 3.00 and GLSL 4.50 core",
          "[gl][shaders]") {
    REQUIRE(std::system("glslangValidator --version > /dev/null 2>&1") == 0);
    const std::vector<Variant> variants = gl_variants();
    // Every (entry, variant, dialect, stage) is written out; one glslangValidator run checks
    // them all, and only when it fails are the files checked one by one to name the culprit.
    std::vector<std::pair<std::string, std::string>> files;  // tag, stage
    for (const ShaderEntry entry : kAllShaderEntries) {
        const ShaderStageFiles stages = shader_entry_files(entry);
        for (const auto& v : variants) {
            for (const GlslDialect d :
                 {GlslDialect::Glsl330Core, GlslDialect::Essl300, GlslDialect::Glsl450}) {
                const std::string tag = std::string(shader_entry_name(entry)) + "_" + v.name +
                                        (d == GlslDialect::Essl300       ? "_es300"
                                         : d == GlslDialect::Glsl330Core ? "_gl330"
                                                                         : "_gl450");
                write_source(assemble_shader(stages.vertex, d, v.features), tag, "vert");
                write_source(assemble_shader(stages.fragment, d, v.features), tag, "frag");
                files.emplace_back(tag, "vert");
                files.emplace_back(tag, "frag");
            }
        }
    }
    CHECK(files.size() == 4 * 13 * 3 * 2);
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
    const std::string vk = assemble_shader("lvst_parallax.frag", GlslDialect::Glsl450, f);
    CHECK(gl.rfind("#version 330 core\n", 0) == 0);
    CHECK(es.rfind("#version 300 es\n", 0) == 0);
    CHECK(vk.rfind("#version 450\n", 0) == 0);
    CHECK(vk.find("#define LVST_LAYERS_BINDING 3\n") != std::string::npos);
    CHECK(vk.find("#define LVST_MATERIAL_SET 0\n") != std::string::npos);
    for (const std::string* s : {&gl, &es, &vk}) {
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
    // A reading the material leaves out is compiled out, one it has is kept.
    CHECK(!of_slab.visible_normals);
    CHECK(!of_slab.particle_phase);
    CHECK(!of_slab.correlated_shadows);
    slab.slope_variance = 0.1f;
    slab.phase_weight = 0.2f;
    slab.shadow_correlation = 3.f;
    const ShaderFeatures of_reading = ShaderFeatures::of(slab);
    CHECK(of_reading.visible_normals);
    CHECK(of_reading.particle_phase);
    CHECK(of_reading.correlated_shadows);
    // A shells program draws one of the material's layers, or all of them.
    ShaderFeatures shell = of_slab;
    shell.shell_layer = 2;
    CHECK_THROWS_AS(assemble_shader("lvst_shells.frag", GlslDialect::Glsl330Core, shell),
                    std::invalid_argument);
    shell.shell_layer = -2;
    CHECK_THROWS_AS(assemble_shader("lvst_shells.frag", GlslDialect::Glsl330Core, shell),
                    std::invalid_argument);
    f.layer_count = kMaxShaderLayers + 1;
    CHECK_THROWS_AS(assemble_shader("lvst_parallax.frag", GlslDialect::Glsl330Core, f),
                    std::invalid_argument);
    CHECK_THROWS_AS(shader_file("no_such.glsl"), std::out_of_range);
}

TEST_CASE("every entry point and switch combination compiles to SPIR-V that spirv-val accepts",
          "[gl][shaders][spirv][slow]") {
    REQUIRE(spirv_tools_present());
    int pipelines = 0;
    for (const ShaderEntry entry : kAllShaderEntries) {
        const ShaderStageFiles stages = shader_entry_files(entry);
        const bool fins = entry == ShaderEntry::Fins;
        for (Variant& v : all_switch_combinations(entry)) {
            v.features.fins = fins;
            const std::string tag = std::string(shader_entry_name(entry)) + "_" + v.name;
            std::string log;
            SpirvInterface vs, fs_;
            const int rc = compile_spirv(
                tag, assemble_shader(stages.vertex, GlslDialect::Glsl450, v.features),
                assemble_shader(stages.fragment, GlslDialect::Glsl450, v.features), log, vs, fs_);
            INFO(tag << ":\n" << log);
            REQUIRE(rc == 0);
            ++pipelines;
            // Every user input and output has a location (glslang -V insists; this keeps the
            // check independent of it), the varyings match by location, and the vertex
            // attributes and the colour output are where docs/integration.md says.
            CHECK(vs.unlocated == 0);
            CHECK(fs_.unlocated == 0);
            CHECK(interface_mismatch(vs, fs_).empty());
            const std::map<int, std::string> attributes =
                fins ? std::map<int, std::string>{{0, "%v3float"}, {1, "%v3float"}, {2, "%v4float"}}
                     : std::map<int, std::string>{
                           {0, "%v3float"}, {1, "%v3float"}, {2, "%v4float"}, {3, "%v2float"}};
            CHECK(vs.inputs == attributes);
            CHECK(fs_.outputs == std::map<int, std::string>{{0, "%v4float"}});
            // No two resources of the pipeline on one set and binding; a resource both stages
            // declare is at the same place in both.
            std::map<std::pair<int, int>, std::string> slots;
            for (const SpirvInterface* stage : {&vs, &fs_}) {
                for (const auto& [name, slot] : stage->descriptors) {
                    INFO(name << " at set " << slot.first << " binding " << slot.second);
                    CHECK(slot.first >= 0);
                    CHECK(slot.second >= 0);
                    const auto [it, inserted] = slots.emplace(slot, name);
                    CHECK((inserted || it->second == name));
                }
                CHECK(stage->push_constants ==
                      (v.features.object_push_constant ? std::set<std::string>{"LvstObject"}
                                                       : std::set<std::string>{}));
            }
        }
    }
    CHECK(pipelines == 32 + 64 + 32 + 32);
}

TEST_CASE("the SPIR-V stage interface check fails on varyings that differ only by location",
          "[gl][shaders][spirv]") {
    REQUIRE(spirv_tools_present());
    // Different names, so that glslang's link (which pairs varyings by name) lets them pass.
    const std::string vertex =
        "#version 450\nlayout(location = 0) out vec3 a;\n"
        "void main() { a = vec3(1.0); gl_Position = vec4(0.0); }\n";
    const auto fragment = [](int location) {
        return "#version 450\nlayout(location = " + std::to_string(location) +
               ") in vec3 b;\nlayout(location = 0) out vec4 c;\n"
               "void main() { c = vec4(b, 1.0); }\n";
    };
    std::string log;
    SpirvInterface vs, fs_;
    REQUIRE(compile_spirv("mismatch_same", vertex, fragment(0), log, vs, fs_) == 0);
    CHECK(interface_mismatch(vs, fs_).empty());
    REQUIRE(compile_spirv("mismatch_moved", vertex, fragment(1), log, vs, fs_) == 0);
    CHECK(interface_mismatch(vs, fs_) ==
          "vertex output location 0 (%v3float) is not read\n"
          "fragment input location 1 (%v3float) is not written\n");
}

TEST_CASE("Vulkan SPIR-V descriptor sets and bindings default apart and follow Bindings",
          "[gl][shaders][spirv]") {
    REQUIRE(spirv_tools_present());
    const ShaderStageFiles files = shader_entry_files(ShaderEntry::Parallax);
    const auto compile = [&](const std::string& tag, const ShaderFeatures& f, int& rc) {
        std::string log;
        SpirvInterface vs, fs_;
        rc = compile_spirv(tag, assemble_shader(files.vertex, GlslDialect::Glsl450, f),
                           assemble_shader(files.fragment, GlslDialect::Glsl450, f), log, vs, fs_);
        INFO(tag << ":\n" << log);
        return fs_;
    };
    ShaderFeatures f;
    int rc = 0;
    // Defaults: one set, blocks 0-2 and samplers 3-5 (the GL units 0-2 would collide).
    SpirvInterface d = compile("bindings_default", f, rc);
    REQUIRE(rc == 0);
    const std::map<std::string, std::pair<int, int>> defaults = {
        {"LvstView", {0, 0}},    {"LvstObject", {0, 1}},      {"LvstMaterial", {0, 2}},
        {"lvst_layers", {0, 3}}, {"lvst_fin_slices", {0, 4}}, {"lvst_base_color", {0, 5}}};
    for (const auto& [name, slot] : d.descriptors) {
        INFO(name);
        REQUIRE(defaults.count(name) == 1);
        CHECK(defaults.at(name) == slot);
    }
    CHECK(d.descriptors.count("LvstMaterial") == 1);
    CHECK(d.descriptors.count("lvst_layers") == 1);
    // An engine's split by frequency: view in set 0, material and its textures in set 1,
    // the object as push constants.
    f.bindings.material_set = 1;
    f.bindings.layers_set = 1;
    f.bindings.fin_slices_set = 1;
    f.bindings.base_color_set = 1;
    f.bindings.material_block = 0;
    f.bindings.layers_binding = 1;
    f.bindings.fin_slices_binding = 2;
    f.bindings.base_color_binding = 3;
    f.object_push_constant = true;
    SpirvInterface moved = compile("bindings_moved", f, rc);
    REQUIRE(rc == 0);
    CHECK(moved.descriptors.at("LvstView") == std::make_pair(0, 0));
    CHECK(moved.descriptors.at("LvstMaterial") == std::make_pair(1, 0));
    CHECK(moved.descriptors.at("lvst_layers") == std::make_pair(1, 1));
    CHECK(moved.descriptors.count("LvstObject") == 0);
    CHECK(moved.push_constants == std::set<std::string>{"LvstObject"});
    // Two resources on one set and binding do not compile.
    f.bindings.layers_binding = 0;
    compile("bindings_collide", f, rc);
    CHECK(rc != 0);
    CHECK(gl::test::read_text_file(spirv_dir("bindings_collide") / "log.txt")
              .find("share a descriptor set and binding") != std::string::npos);
    // Push constants exist only in the Vulkan dialect.
    ShaderFeatures gl_push;
    gl_push.object_push_constant = true;
    CHECK_THROWS_AS(assemble_shader("lvst_parallax.frag", GlslDialect::Glsl330Core, gl_push),
                    std::invalid_argument);
    CHECK_THROWS_AS(assemble_shader("lvst_parallax.frag", GlslDialect::Essl300, gl_push),
                    std::invalid_argument);
    // The planes (LVST_PLANES) default after the other samplers, 6-11 of set 0, in place of
    // lvst_layers; they follow Bindings, and a block among them is refused.
    ShaderFeatures planes;
    planes.brdf = BrdfModel::Lafortune;
    planes.planes = true;
    SpirvInterface p = compile("bindings_planes", planes, rc);
    REQUIRE(rc == 0);
    const std::map<std::string, std::pair<int, int>> plane_slots = {
        {"lvst_plane_colour", {0, 6}},    {"lvst_plane_attenuation", {0, 7}},
        {"lvst_plane_normal", {0, 8}},    {"lvst_plane_radiance", {0, 9}},
        {"lvst_plane_specular", {0, 10}}, {"lvst_plane_lobe", {0, 11}}};
    for (const auto& [name, slot] : plane_slots) {
        INFO(name);
        REQUIRE(p.descriptors.count(name) == 1);
        CHECK(p.descriptors.at(name) == slot);
    }
    CHECK(p.descriptors.count("lvst_layers") == 0);
    planes.bindings.planes_set = 2;
    planes.bindings.planes_binding = 0;
    p = compile("bindings_planes_moved", planes, rc);
    REQUIRE(rc == 0);
    CHECK(p.descriptors.at("lvst_plane_lobe") == std::make_pair(2, 5));
    planes.bindings.planes_set = 0;
    planes.bindings.planes_binding = 1;  // LvstObject's binding lies among them
    compile("bindings_planes_collide", planes, rc);
    CHECK(rc != 0);
}
