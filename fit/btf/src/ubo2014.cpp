#include <lvst/btf/ubo2014.hpp>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <tuple>
#include <fstream>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include <lvst/runtime/error.hpp>

namespace lvst::btf {

namespace fs = std::filesystem;

namespace {

constexpr char kSignature[] = "!DFMF08FC";  // 9 characters, then an optional 'R'
constexpr float kYuvEps = 1e-5f;
// Upper bounds that no real measurement reaches; they keep a corrupt count from turning into an
// absurd allocation even before the file-size checks (which are the real guard).
constexpr std::uint64_t kMaxCount = 1u << 30;

// Reads little-endian fields from a file whose size is known, checking every read against the
// bytes left so that a truncated or corrupt file ends in InputError, never a short read or a
// huge allocation.
class Reader {
public:
    explicit Reader(const fs::path& file) : file_(file) {
        std::error_code ec;
        size_ = fs::file_size(file, ec);
        if (ec) throw InputError(file, "cannot read: " + ec.message());
        in_.open(file, std::ios::binary);
        if (!in_) throw InputError(file, "cannot open");
    }

    std::uint64_t pos() const { return pos_; }
    std::uint64_t size() const { return size_; }
    std::uint64_t left() const { return size_ - pos_; }

    [[noreturn]] void fail(const std::string& problem) const { throw InputError(file_, problem); }

    void need(std::uint64_t bytes, const std::string& what) const {
        if (bytes > left())
            fail("truncated: " + what + " needs " + std::to_string(bytes) + " bytes at offset " +
                 std::to_string(pos_) + ", the file has " + std::to_string(size_) + " bytes");
    }

    void read(void* dst, std::uint64_t bytes, const std::string& what) {
        need(bytes, what);
        in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(bytes));
        if (!in_) fail("read error in " + what + " at offset " + std::to_string(pos_));
        pos_ += bytes;
    }

    void seek(std::uint64_t to, const std::string& what) {
        if (to > size_)
            fail("truncated: " + what + " ends at offset " + std::to_string(to) +
                 ", the file has " + std::to_string(size_) + " bytes");
        in_.seekg(static_cast<std::streamoff>(to));
        if (!in_) fail("seek error to offset " + std::to_string(to));
        pos_ = to;
    }

    // The format is little-endian; so is every platform this toolkit builds for.
    template <class T>
    T get(const std::string& what) {
        static_assert(std::endian::native == std::endian::little);
        T v;
        read(&v, sizeof v, what);
        return v;
    }

    std::string chars(std::uint64_t n, const std::string& what) {
        need(n, what);
        std::string s(n, '\0');
        read(s.data(), n, what);
        return s;
    }

private:
    fs::path file_;
    std::ifstream in_;
    std::uint64_t size_ = 0, pos_ = 0;
};

// a * b, or fail when it does not fit in 64 bits (only corrupt headers get there).
std::uint64_t mul(const Reader& r, std::uint64_t a, std::uint64_t b, const std::string& what) {
    if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
        r.fail("inconsistent sizes: " + what + " overflows");
    return a * b;
}

float half_to_float(std::uint16_t h) {
    const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
    std::uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu, bits;
    if (exp == 0x1f) {
        bits = sign | 0x7f800000u | (mant << 13);  // Inf / NaN
    } else if (exp != 0) {
        bits = sign | ((exp + 112u) << 23) | (mant << 13);
    } else if (mant == 0) {
        bits = sign;
    } else {  // subnormal: normalise
        exp = 113u;
        while (!(mant & 0x400u)) mant <<= 1, --exp;
        bits = sign | (exp << 23) | ((mant & 0x3ffu) << 13);
    }
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// Reads `count` scalars of `scalar_size` bytes as floats, in chunks (the file's half/double
// buffer never exceeds 1 MiB). Non-finite values are rejected: they would poison every sample.
std::vector<float> read_scalars(Reader& r, std::uint64_t count, int scalar_size,
                                const std::string& what) {
    r.need(mul(r, count, static_cast<std::uint64_t>(scalar_size), what), what);
    std::vector<float> out(count);
    constexpr std::uint64_t kChunk = 1u << 20;
    std::vector<unsigned char> buf;
    for (std::uint64_t done = 0; done < count;) {
        const std::uint64_t n = std::min<std::uint64_t>(kChunk / 8, count - done);
        if (scalar_size == 4) {
            r.read(out.data() + done, n * 4, what);
        } else {
            buf.resize(n * static_cast<std::uint64_t>(scalar_size));
            r.read(buf.data(), buf.size(), what);
            for (std::uint64_t i = 0; i < n; ++i) {
                if (scalar_size == 2) {
                    std::uint16_t h;
                    std::memcpy(&h, buf.data() + 2 * i, 2);
                    out[done + i] = half_to_float(h);
                } else {
                    double d;
                    std::memcpy(&d, buf.data() + 8 * i, 8);
                    out[done + i] = static_cast<float>(d);
                }
            }
        }
        for (std::uint64_t i = done; i < done + n; ++i)
            if (!std::isfinite(out[i]))
                r.fail(what + " holds a non-finite value (element " + std::to_string(i) + ")");
        done += n;
    }
    return out;
}

// radians -> the toolkit's degrees: theta in [0, 90), phi wrapped into [0, 360).
std::pair<float, float> to_degrees(const Reader& r, float theta, float phi,
                                   const std::string& what) {
    constexpr double k = 180.0 / std::numbers::pi;
    const double t = double(theta) * k;
    double p = double(phi) * k;
    if (!std::isfinite(t) || !std::isfinite(p) || t < -1e-4 || t >= 90.0)
        r.fail(what + ": theta " + std::to_string(t) + " deg (phi " + std::to_string(p) +
               " deg) is outside [0, 90)");
    p = std::fmod(p, 360.0);
    if (p < 0) p += 360.0;
    float pf = static_cast<float>(p);
    if (pf >= 360.f) pf = 0.f;
    return {std::max(0.f, static_cast<float>(t)), pf};
}

std::string trim_c_string(const std::string& s) {
    std::string t = s.substr(0, s.find('\0'));
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
    return t;
}

// 1. The signature, longest match first as the Bonn readers do: a tenth byte 'R' means a
// rotations block follows the texture size. Gives whether it does.
bool read_signature(Reader& r) {
    const std::string sig = r.chars(9, "signature");
    if (sig != kSignature) {
        if (sig.starts_with("!FMF") || sig.starts_with("!PVF") || sig.starts_with("!BDI"))
            r.fail("UBO BTF variant '" + trim_c_string(sig) +
                   "' is not supported (only DFMF, signature !DFMF08FC)");
        r.fail("not a UBO2014 DFMF file (signature must be !DFMF08FC)");
    }
    if (r.left() >= 1) {
        char c = 0;
        r.read(&c, 1, "signature");
        if (c == 'R') return true;
        r.seek(9, "signature");
    }
    return false;
}

// 2. The meta block; it ends at its start plus its size, whatever the version wrote.
struct MetaBlock {
    std::uint32_t version = 0;
    std::string setup;
    float ppmm = 0.f;
    bool cosine_flag = false;
};

MetaBlock read_meta_block(Reader& r) {
    MetaBlock m;
    const std::uint64_t meta_start = r.pos();
    const std::uint32_t meta_size = r.get<std::uint32_t>("meta block size");
    const std::uint64_t meta_end = meta_start + meta_size;
    if (meta_end > r.size())
        r.fail("truncated: meta block of " + std::to_string(meta_size) + " bytes at offset " +
               std::to_string(meta_start) + " runs past the end of the file (" +
               std::to_string(r.size()) + " bytes)");
    m.version = r.get<std::uint32_t>("meta block version");
    m.setup = trim_c_string(r.chars(80, "meta block (measurement setup)"));
    r.chars(80, "meta block (sensor)");
    r.chars(80, "meta block (light source)");
    m.ppmm = r.get<float>("meta block (ppmm)");
    float rgb_scale[3];
    r.read(rgb_scale, sizeof rgb_scale, "meta block (rgb scale factor)");
    std::uint32_t channel_count = 3;
    if (m.version > 1) m.cosine_flag = r.get<std::uint32_t>("meta block (cosine flag)") != 0;
    if (m.version > 2) {
        const auto xml_len = r.get<std::uint32_t>("meta block (XML length)");
        if (r.pos() + xml_len > meta_end)
            r.fail("inconsistent sizes: XML of " + std::to_string(xml_len) +
                   " bytes runs past the meta block");
        r.seek(r.pos() + xml_len, "meta block (XML)");
    }
    if (m.version > 3) {
        channel_count = r.get<std::uint32_t>("meta block (channel count)");
        for (std::uint32_t c = 0; c < channel_count && c < 1024; ++c) {
            const auto len = r.get<std::uint32_t>("meta block (channel name length)");
            if (r.pos() + len > meta_end)
                r.fail("inconsistent sizes: channel name runs past the meta block");
            r.seek(r.pos() + len, "meta block (channel name)");
        }
    }
    if (r.pos() > meta_end)
        r.fail("inconsistent sizes: meta block says " + std::to_string(meta_size) +
               " bytes but its fields take " + std::to_string(r.pos() - meta_start));
    r.seek(meta_end, "meta block");
    if (channel_count != 3)
        r.fail("has " + std::to_string(channel_count) + " colour channels; 3 expected");
    return m;
}

// 3. The sampling: views, each with the same light list. Gives both lists in degrees.
struct Sampling {
    std::vector<std::pair<float, float>> views, lights;
};

Sampling read_sampling(Reader& r) {
    Sampling s;
    const auto nv = r.get<std::uint32_t>("number of views");
    if (nv == 0) r.fail("no views");
    r.need(mul(r, nv, 12, "view table"), "view table");  // at least (theta, phi, nL) per view
    std::uint32_t nl = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
        const std::string vname = "view " + std::to_string(v);
        const float vt = r.get<float>(vname), vp = r.get<float>(vname);
        s.views.push_back(to_degrees(r, vt, vp, vname));
        const auto n = r.get<std::uint32_t>(vname + " light count");
        if (v == 0) {
            if (n == 0) r.fail("no light directions");
            nl = n;
        } else if (n != nl) {
            r.fail("inconsistent sizes: view " + std::to_string(v) + " has " + std::to_string(n) +
                   " lights, view 0 has " + std::to_string(nl));
        }
        const std::uint64_t bytes = mul(r, n, 8, vname + " lights");
        r.need(bytes, vname + " light directions");
        std::vector<float> dirs(2 * static_cast<std::size_t>(n));
        r.read(dirs.data(), bytes, vname + " light directions");
        if (v == 0)
            for (std::uint32_t l = 0; l < n; ++l)
                s.lights.push_back(
                    to_degrees(r, dirs[2 * l], dirs[2 * l + 1], "light " + std::to_string(l)));
    }
    return s;
}

// 4. The texture size, then the rotations when the signature announced them (skipped: the
// images are rectified).
std::pair<int, int> read_texture_size(Reader& r, bool rotations) {
    const auto w = r.get<std::uint32_t>("width"), h = r.get<std::uint32_t>("height");
    if (w == 0 || h == 0 || w > 65536 || h > 65536 || std::uint64_t(w) * h > kMaxCount)
        r.fail("bad texture size " + std::to_string(w) + "x" + std::to_string(h));
    if (rotations) {
        const auto nrot = r.get<std::uint32_t>("rotation count");
        r.seek(r.pos() + mul(r, nrot, 36, "rotations"), "rotations");
    }
    return {static_cast<int>(w), static_cast<int>(h)};
}

// 5. The DFMF header. Gives the colour model.
Ubo2014ColorModel read_dfmf_header(Reader& r) {
    r.get<std::uint32_t>("component count");
    const auto model = r.get<std::int32_t>("colour model");
    if (model != 0 && model != 11)
        r.fail("colour model " + std::to_string(model) +
               " is not supported (only 0 = RGB and 11 = Ylog-U/Y-V/Y)");
    float mean_and_transform[12];
    r.read(mean_and_transform, sizeof mean_and_transform, "colour mean and transform");
    return static_cast<Ubo2014ColorModel>(model);
}

// 6. Channel c's factors U (rows x rank) and S x V (cols x rank), checked against the
// sampling and the texture size before anything is allocated for them.
Ubo2014Channel read_channel(Reader& r, int c, std::uint64_t rows, std::uint64_t cols) {
    const std::string cname = "channel " + std::to_string(c);
    Ubo2014Channel ch;
    ch.scalar_size = r.get<std::uint8_t>(cname + " scalar size");
    if (ch.scalar_size != 2 && ch.scalar_size != 4 && ch.scalar_size != 8)
        r.fail(cname + ": unknown scalar size " + std::to_string(ch.scalar_size) +
               " (2, 4 or 8 expected)");
    const auto kc = r.get<std::uint32_t>(cname + " rank");
    const auto frows = r.get<std::uint32_t>(cname + " rows");
    const auto fcols = r.get<std::uint32_t>(cname + " columns");
    if (kc == 0 || kc > 65536) r.fail(cname + ": bad rank " + std::to_string(kc));
    if (frows != rows)
        r.fail("inconsistent sizes: " + cname + " has " + std::to_string(frows) +
               " rows, lights x views = " + std::to_string(rows));
    if (fcols != cols)
        r.fail("inconsistent sizes: " + cname + " has " + std::to_string(fcols) +
               " columns, width x height = " + std::to_string(cols));
    const std::uint64_t elems = kc + mul(r, rows + cols, kc, cname);
    r.need(mul(r, elems, ch.scalar_size, cname), cname + " factors");
    ch.rank = static_cast<int>(kc);
    r.seek(r.pos() + std::uint64_t(kc) * ch.scalar_size, cname + " S");  // folded into SxV
    ch.u = read_scalars(r, rows * kc, ch.scalar_size, cname + " U");
    ch.sxv = read_scalars(r, cols * kc, ch.scalar_size, cname + " SxV");
    return ch;
}

}  // namespace

Ubo2014File Ubo2014File::open(const fs::path& file) {
    Reader r(file);
    Ubo2014File f;
    f.file_ = file;
    f.rotations_ = read_signature(r);
    MetaBlock meta = read_meta_block(r);
    f.meta_version_ = meta.version;
    f.setup_ = std::move(meta.setup);
    f.ppmm_ = meta.ppmm;
    f.cosine_flag_ = meta.cosine_flag;
    Sampling sampling = read_sampling(r);
    f.view_dirs_ = std::move(sampling.views);
    f.light_dirs_ = std::move(sampling.lights);
    std::tie(f.width_, f.height_) = read_texture_size(r, f.rotations_);
    f.color_model_ = read_dfmf_header(r);
    const std::uint64_t rows = std::uint64_t(f.view_dirs_.size()) * f.light_dirs_.size();
    const std::uint64_t cols = std::uint64_t(f.width_) * std::uint64_t(f.height_);
    for (int c = 0; c < 3; ++c) f.channels_.push_back(read_channel(r, c, rows, cols));
    f.inv_cos_light_.assign(f.light_dirs_.size(), 1.f);
    if (f.cosine_flag_)
        for (std::size_t l = 0; l < f.light_dirs_.size(); ++l)
            f.inv_cos_light_[l] = static_cast<float>(
                1.0 / std::cos(double(f.light_dirs_[l].first) * std::numbers::pi / 180.0));
    return f;
}

DirectionPair Ubo2014File::directions(std::size_t k) const {
    const auto [l, v] = light_view(k);
    return DirectionPair::from_degrees(light_dirs_[l].first, light_dirs_[l].second,
                                       view_dirs_[v].first, view_dirs_[v].second);
}

void Ubo2014File::undo_color_model(std::size_t k, std::span<float> rgb) const {
    const float scale = inv_cos_light_[k % light_dirs_.size()];
    if (color_model_ == Ubo2014ColorModel::YlogUVoverY) {
        for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
            float* p = rgb.data() + i;
            const float ye = std::exp(p[0]);  // Y + eps
            const float y = ye - kYuvEps, u = p[1] * ye, v = p[2] * ye;
            p[0] = (y + 1.13983f * v) * scale;
            p[1] = (y - 0.39465f * u - 0.5806f * v) * scale;
            p[2] = (y + 2.03211f * u) * scale;
        }
    } else if (scale != 1.f) {
        for (float& x : rgb) x *= scale;
    }
    // Finite factors can still multiply out past any radiance (or a float): refused here,
    // where the sample is named, rather than fitted into an RMSE that prints as 37 digits or
    // is written as null.
    constexpr float kMaxRadiance = 1e30f;
    for (std::size_t i = 0; i < rgb.size(); ++i)
        if (!(std::fabs(rgb[i]) <= kMaxRadiance)) {
            char value[32];
            std::snprintf(value, sizeof value, "%.6g", double(rgb[i]));
            throw InputError(file_, "sample " + std::to_string(k) + " decodes to " + value +
                                        " at texel " + std::to_string(i / 3) +
                                        ": its factors overflow (beyond 1e30)");
        }
}

void Ubo2014File::check_decode(std::span<const std::size_t> ids, std::size_t floats) const {
    const std::size_t texels = static_cast<std::size_t>(width_) * height_;
    for (std::size_t k : ids)
        if (k >= sample_count())
            throw InputError(file_, "sample " + std::to_string(k) + " out of range");
    if (floats != ids.size() * texels * 3)
        throw InputError(file_, "decode: destination has " + std::to_string(floats) +
                                    " floats, " + std::to_string(ids.size() * texels * 3) +
                                    " needed");
}

void Ubo2014File::decode(std::size_t k, std::span<float> rgb) const {
    check_decode(std::span<const std::size_t>(&k, 1), rgb.size());
    const std::size_t texels = static_cast<std::size_t>(width_) * height_;
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    // One matrix-vector product per channel (SxV: texels x rank, times row k of U), written
    // straight into the interleaved destination.
    for (int c = 0; c < 3; ++c) {
        const Ubo2014Channel& ch = channels_[static_cast<std::size_t>(c)];
        const Eigen::Map<const RowMajor> sxv(ch.sxv.data(), static_cast<Eigen::Index>(texels),
                                             ch.rank);
        const Eigen::Map<const Eigen::VectorXf> u(ch.u.data() + k * ch.rank, ch.rank);
        Eigen::Map<Eigen::VectorXf, 0, Eigen::InnerStride<3>> out(
            rgb.data() + c, static_cast<Eigen::Index>(texels));
        out.noalias() = sxv * u;
    }
    undo_color_model(k, rgb);
}

void Ubo2014File::decode_many(std::span<const std::size_t> ids, std::span<float> rgb) const {
    check_decode(ids, rgb.size());
    if (ids.empty()) return;
    const std::size_t texels = static_cast<std::size_t>(width_) * height_;
    const auto n = static_cast<Eigen::Index>(ids.size());
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    // Per channel: the batch's rows of U (n x rank), then SxV * U_batch^T (texels x n, one
    // column per sample), scattered into the interleaved images. The product is computed in
    // slices of texels so that its temporary stays small (a few MB) whatever the texture size.
    constexpr Eigen::Index kSlice = 4096;
    Eigen::MatrixXf slice;
    for (int c = 0; c < 3; ++c) {
        const Ubo2014Channel& ch = channels_[static_cast<std::size_t>(c)];
        RowMajor u_batch(n, ch.rank);
        for (Eigen::Index i = 0; i < n; ++i)
            u_batch.row(i) = Eigen::Map<const Eigen::RowVectorXf>(
                ch.u.data() + ids[static_cast<std::size_t>(i)] * ch.rank, ch.rank);
        const Eigen::Map<const RowMajor> sxv(ch.sxv.data(), static_cast<Eigen::Index>(texels),
                                             ch.rank);
        for (Eigen::Index t0 = 0; t0 < static_cast<Eigen::Index>(texels); t0 += kSlice) {
            const Eigen::Index rows = std::min(kSlice, static_cast<Eigen::Index>(texels) - t0);
            slice.noalias() = sxv.middleRows(t0, rows) * u_batch.transpose();
            for (Eigen::Index i = 0; i < n; ++i) {
                float* image = rgb.data() + static_cast<std::size_t>(i) * texels * 3;
                const float* col = slice.col(i).data();
                for (Eigen::Index t = 0; t < rows; ++t)
                    image[static_cast<std::size_t>(t0 + t) * 3 + static_cast<std::size_t>(c)] =
                        col[t];
            }
        }
    }
    for (std::size_t i = 0; i < ids.size(); ++i)
        undo_color_model(ids[i], rgb.subspan(i * texels * 3, texels * 3));
}

RgbImage Ubo2014File::decode(std::size_t k) const {
    RgbImage im(width_, height_);
    decode(k, im.rgb);
    return im;
}

std::size_t Ubo2014File::bytes() const {
    std::size_t b = 0;
    for (const Ubo2014Channel& ch : channels_) b += (ch.u.size() + ch.sxv.size()) * sizeof(float);
    return b;
}

bool is_ubo2014_file(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".btf" && !fs::is_directory(path);
}

SampleSource make_sample_source(const Ubo2014File& file) {
    SampleSource s;
    s.width = file.width();
    s.height = file.height();
    s.tileable = false;
    s.name = file.file().string();
    s.directions.reserve(file.sample_count());
    s.view_theta_deg.reserve(file.sample_count());
    for (std::size_t k = 0; k < file.sample_count(); ++k) {
        s.directions.push_back(file.directions(k));
        s.view_theta_deg.push_back(file.view_directions_deg()[file.light_view(k).second].first);
    }
    const Ubo2014File* f = &file;
    s.decode = [f](std::size_t k, std::span<float> rgb) { f->decode(k, rgb); };
    s.decode_batch = [f](std::span<const std::size_t> ids, std::span<float> rgb) {
        f->decode_many(ids, rgb);
    };
    return s;
}

BtfDataset describe_as_dataset(const Ubo2014File& file, const std::string& extension) {
    BtfDataset set;
    set.root = file.file().parent_path();
    set.width = file.width();
    set.height = file.height();
    set.color_space = ColorSpace::Linear;  // the factors decode to linear radiance
    set.tileable = false;
    set.samples.reserve(file.sample_count());
    for (std::size_t k = 0; k < file.sample_count(); ++k) {
        const auto [light, view] = file.light_view(k);
        BtfSample s;
        s.light_theta = file.light_directions_deg()[static_cast<std::size_t>(light)].first;
        s.light_phi = file.light_directions_deg()[static_cast<std::size_t>(light)].second;
        s.view_theta = file.view_directions_deg()[static_cast<std::size_t>(view)].first;
        s.view_phi = file.view_directions_deg()[static_cast<std::size_t>(view)].second;
        s.file = ubo2003_file_name(k, s, extension);
        set.samples.push_back(s);
    }
    return set;
}

}  // namespace lvst::btf
