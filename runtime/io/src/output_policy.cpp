#include <lvst/io/output_policy.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <lvst/io/packed_file.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::io {

namespace fs = std::filesystem;

fs::path resolved_path(const fs::path& p) {
    std::error_code ec;
    fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
    if (ec) r = fs::absolute(p).lexically_normal();
    // "out/" and "out" are one folder.
    if (!r.has_filename() && r.has_relative_path()) r = r.parent_path();
    return r;
}

bool path_is_within(const fs::path& inner, const fs::path& outer) {
    const fs::path i = resolved_path(inner), o = resolved_path(outer);
    auto a = i.begin(), b = o.begin();
    for (; b != o.end(); ++a, ++b)
        if (a == i.end() || *a != *b) return false;
    return true;
}

namespace {

bool starts_with_lvst(const std::string& s) { return s.rfind(kWrittenBy, 0) == 0; }

// The "written_by" of a JSON object file, or empty.
std::string written_by(const fs::path& file, bool also_render_btf) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return {};
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) return {};
    if (const auto it = j.find("written_by"); it != j.end() && it->is_string())
        return it->get<std::string>();
    // Data sets made before "written_by": render-btf's "rendered_from", gen's "truth".
    if (also_render_btf && (j.contains("rendered_from") || j.contains("truth"))) return kWrittenBy;
    return {};
}

// The title lvst demo gives its report.md (cmd_demo.cpp), the mark of its output folder.
constexpr std::string_view kDemoTitle = "# lvst demo";

bool starts_with_demo_title(const fs::path& report) {
    std::ifstream in(report, std::ios::binary);
    std::string first;
    if (!in || !std::getline(in, first)) return false;
    return first.rfind(kDemoTitle, 0) == 0;
}

const char* kind_name(OutputKind kind) {
    switch (kind) {
        case OutputKind::Image: return "an image written by lvst";
        case OutputKind::PackedMaterial: return "a packed material (.lvstpack)";
        case OutputKind::MaterialFolder: return "an .lvst material folder";
        case OutputKind::DataSet: return "a data set written by lvst (btf.json with \"written_by\")";
        case OutputKind::Report: return "a report written by lvst (JSON with \"written_by\")";
        case OutputKind::CoordinateMap: return "a coordinate map written by lvst synth";
        case OutputKind::AssetFolder: return "a KTX2 export folder (colour.ktx2 or material.glb)";
        case OutputKind::DemoFolder: return "the output of lvst demo (report.md)";
        case OutputKind::WebScene: return "a web scene written by lvst (scene.json)";
    }
    return "";
}

bool is_folder_kind(OutputKind kind) {
    return kind == OutputKind::MaterialFolder || kind == OutputKind::DataSet ||
           kind == OutputKind::AssetFolder || kind == OutputKind::DemoFolder ||
           kind == OutputKind::WebScene;
}

}  // namespace

bool is_replaceable_output(const fs::path& output, OutputKind kind) {
    std::error_code ec;
    switch (kind) {
        case OutputKind::Image:
        case OutputKind::CoordinateMap: {
            if (!fs::is_regular_file(output, ec)) return false;
            auto in = OIIO::ImageInput::open(output.string());
            if (!in) {
                (void)OIIO::geterror();  // not kept for the next reader
                return false;
            }
            const OIIO::ImageSpec& spec = in->spec();
            if (kind == OutputKind::CoordinateMap)
                return spec.nchannels == 2 && spec.channelnames.size() == 2 &&
                       spec.channelnames[0] == "x" && spec.channelnames[1] == "y";
            return starts_with_lvst(spec.get_string_attribute("Software"));
        }
        case OutputKind::PackedMaterial:
            return fs::is_regular_file(output, ec) && is_packed_material_file(output);
        case OutputKind::MaterialFolder:
            return fs::is_directory(output, ec) && fs::is_regular_file(output / "material.json", ec);
        case OutputKind::DataSet:
            return fs::is_directory(output, ec) &&
                   (fs::is_empty(output, ec) ||
                    starts_with_lvst(written_by(output / "btf.json", /*also_render_btf=*/true)));
        case OutputKind::AssetFolder:
            return fs::is_directory(output, ec) &&
                   (fs::is_empty(output, ec) || fs::is_regular_file(output / "colour.ktx2", ec) ||
                    fs::is_regular_file(output / "material.glb", ec));
        case OutputKind::Report:
            return fs::is_regular_file(output, ec) && starts_with_lvst(written_by(output, false));
        case OutputKind::DemoFolder:
            return fs::is_directory(output, ec) &&
                   (fs::is_empty(output, ec) || starts_with_demo_title(output / "report.md"));
        case OutputKind::WebScene:
            return fs::is_directory(output, ec) &&
                   (fs::is_empty(output, ec) ||
                    starts_with_lvst(written_by(output / "scene.json", false)));
    }
    return false;
}

void check_output(const fs::path& output, OutputKind kind, const std::vector<OutputInput>& inputs) {
    if (output.empty()) throw InputError("the output path is empty");
    const fs::path out = resolved_path(output);
    for (const OutputInput& input : inputs) {
        if (input.path.empty()) continue;
        const fs::path in = resolved_path(input.path);
        if (in == out)
            throw InputError(output, "is the " + input.what + " " + input.path.string() +
                                         "; not overwriting an input");
        if (path_is_within(out, in))
            throw InputError(output, "lies inside the " + input.what + " " +
                                         input.path.string() + "; not writing into an input");
        if (path_is_within(in, out))
            throw InputError(output, "holds the " + input.what + " " + input.path.string() +
                                         "; not replacing an input");
    }
    if (!out.has_parent_path() || out.parent_path() == out)
        throw InputError(output, "cannot be a root folder");
    std::error_code ec;
    const fs::file_status st = fs::status(out, ec);
    // ENOTDIR: a file where a folder of the path should be; the parent check names it.
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
        throw InputError(output, "cannot be examined: " + ec.message());
    if (fs::exists(st)) {
        if (is_folder_kind(kind) && !fs::is_directory(st))
            throw InputError(output, "exists and is not a folder; not replacing it");
        if (!is_folder_kind(kind) && fs::is_directory(st))
            throw InputError(output, "is a folder; give a file name");
        if (!is_replaceable_output(out, kind))
            throw InputError(output, std::string("exists and is not ") + kind_name(kind) +
                                         "; not replacing it (remove it first, or choose "
                                         "another name)");
    }
    const fs::path parent = out.parent_path();
    const fs::file_status pst = fs::status(parent, ec);
    if (!fs::exists(pst))
        throw InputError(output, "its folder " + parent.string() + " does not exist");
    if (!fs::is_directory(pst))
        throw InputError(output, "its parent " + parent.string() + " is not a folder");
    // The writer puts a temporary sibling there first: try one, so that a read-only mount, a
    // folder of another user or /proc is refused now rather than after the work.
    const fs::path probe = sibling_temp(out, "probe");
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0)
        throw InputError(output, "cannot be written: no new file can be made in " +
                                     parent.string() + ": " + std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
}

}  // namespace lvst::io
