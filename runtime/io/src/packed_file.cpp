#include <lvst/io/packed_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <lvst/runtime/error.hpp>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/temporary_names.hpp>

namespace lvst {

namespace fs = std::filesystem;

bool is_packed_material_file(const fs::path& file) {
    std::FILE* f = std::fopen(file.string().c_str(), "rb");
    if (!f) return false;
    char magic[8] = {};
    const bool ok = std::fread(magic, 1, 8, f) == 8 && std::memcmp(magic, "LVSTPACK", 8) == 0;
    std::fclose(f);
    return ok;
}

Material read_packed_material(const fs::path& file) {
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) throw InputError(file, "cannot read: " + ec.message());
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    std::FILE* f = std::fopen(file.string().c_str(), "rb");
    if (!f) throw InputError(file, "cannot open for reading");
    const std::size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    if (got != bytes.size()) throw InputError(file, "read error");
    Material m;
    std::string detail;
    const PackStatus s = unpack_material(bytes, m, &detail);
    if (s != PackStatus::Ok) {
        std::string message(pack_status_text(s));
        if (!detail.empty()) message += ": " + detail;
        throw InputError(file, message);
    }
    return m;
}

void write_packed_material(const Material& m, const fs::path& file, PackScalar scalar) {
    if (scalar == PackScalar::Half)
        if (const std::string problem = half_precision_problem(m); !problem.empty())
            throw InputError(file, problem + ", beyond half precision (65504); not packing it "
                                             "as half floats (pack --float32 keeps it)");
    std::vector<std::uint8_t> bytes;
    try {
        bytes = pack_material(m, scalar);
    } catch (const std::exception& e) {
        throw InputError(file, e.what());
    }
    io::remove_stale_temporaries(file);
    const fs::path temp = io::sibling_temp(file, "tmp");
    std::FILE* f = std::fopen(temp.string().c_str(), "wb");
    if (!f) throw InputError(file, std::string("cannot write: ") + std::strerror(errno));
    const bool written =
        std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    std::error_code ec;
    if (!written || !closed) {
        const std::string why = std::strerror(written ? errno : write_errno);
        fs::remove(temp, ec);
        throw InputError(file, "cannot write: " + why);
    }
    io::replace_with(temp, file);
}

}  // namespace lvst
