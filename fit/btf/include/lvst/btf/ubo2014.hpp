#pragma once
// The Bonn UBO2014 `.btf` container, DFMF variant ("decorrelated full matrix factorization",
// signature "!DFMF08FC[R]"): per colour channel an SVD of the (light x view) by texel matrix.
// Opening keeps the factors resident as floats (a 400x400, 151x151-direction, rank-128 file is
// ~281 MB) and decodes one (light, view) sample on demand (K dot products per texel and
// channel), because the decoded BTF would be ~6 GB. Format, validation and the direction
// mapping: docs/datasets.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/runtime/image.hpp>

namespace lvst::btf {

// Colour decorrelations this reader undoes; others are refused when opening.
enum class Ubo2014ColorModel : std::int32_t { Rgb = 0, YlogUVoverY = 11 };

// One colour channel's factors:
// value(row, texel) = sum_k u[row * rank + k] * sxv[texel * rank + k].
struct Ubo2014Channel {
    int rank = 0;
    int scalar_size = 4;     // as stored in the file: 2 half, 4 float, 8 double
    std::vector<float> u;    // rows x rank, row = view * lights + light
    std::vector<float> sxv;  // texels x rank (singular values folded in), texel = y * width + x
};

class Ubo2014File {
public:
    // Parses and validates `file` and reads the factors. Every size is checked against the file
    // size before anything is allocated or read; throws InputError("<file>: <problem>") for a
    // bad signature, a truncated file, inconsistent sizes, an unknown scalar size, non-finite
    // factors, angles out of range or a colour model other than 0 and 11.
    static Ubo2014File open(const std::filesystem::path& file);

    const std::filesystem::path& file() const { return file_; }
    int width() const { return width_; }
    int height() const { return height_; }
    int views() const { return static_cast<int>(view_dirs_.size()); }
    int lights() const { return static_cast<int>(light_dirs_.size()); }
    std::size_t sample_count() const { return view_dirs_.size() * light_dirs_.size(); }
    Ubo2014ColorModel color_model() const { return color_model_; }
    bool cosine_flag() const { return cosine_flag_; }
    bool has_rotations() const { return rotations_; }
    const std::vector<Ubo2014Channel>& channels() const { return channels_; }
    std::uint32_t meta_version() const { return meta_version_; }
    const std::string& measurement_setup() const { return setup_; }
    float pixels_per_mm() const { return ppmm_; }

    // Directions in the toolkit's degrees (docs/model.md, Conventions): theta from Z in [0, 90),
    // phi in [0, 360).
    // The same light directions serve every view (the file stores them once per view; they
    // must agree in count, and the first view's list is used).
    const std::vector<std::pair<float, float>>& view_directions_deg() const { return view_dirs_; }
    const std::vector<std::pair<float, float>>& light_directions_deg() const {
        return light_dirs_;
    }
    // Sample k = view * lights() + light (the file's row order).
    std::pair<int, int> light_view(std::size_t k) const {
        return {static_cast<int>(k % light_dirs_.size()), static_cast<int>(k / light_dirs_.size())};
    }
    DirectionPair directions(std::size_t k) const;

    // Linear RGB of sample k (width*height*3 floats, row 0 = the file's first texel row), colour
    // decorrelation undone and, with the cosine flag, divided by cos(light theta). HDR values
    // are kept (no clamping). Thread-safe; k < sample_count() and rgb.size() checked.
    void decode(std::size_t k, std::span<float> rgb) const;
    RgbImage decode(std::size_t k) const;
    // Samples ids[0], ids[1], ... one image after another (ids.size()*width*height*3 floats),
    // the same values as decode() per sample (to float rounding: the sums run in another
    // order). One matrix-matrix product per channel: decode() streams all of SxV through the
    // cache for 2 flops per value read, which leaves it memory-bound at rank 128; a batch reuses
    // each SxV row for every sample of the batch (bench/bench_ubo2014.cpp measures both).
    void decode_many(std::span<const std::size_t> ids, std::span<float> rgb) const;

    // Memory held by the factors (floats).
    std::size_t bytes() const;

private:
    // Colour decorrelation and cosine flag, in place on one decoded sample.
    void undo_color_model(std::size_t k, std::span<float> rgb) const;
    void check_decode(std::span<const std::size_t> ids, std::size_t floats) const;

    std::filesystem::path file_;
    int width_ = 0, height_ = 0;
    bool rotations_ = false;
    bool cosine_flag_ = false;
    std::uint32_t meta_version_ = 0;
    std::string setup_;
    float ppmm_ = 0.f;
    Ubo2014ColorModel color_model_ = Ubo2014ColorModel::Rgb;
    std::vector<std::pair<float, float>> view_dirs_, light_dirs_;
    std::vector<float> inv_cos_light_;  // 1 / cos(theta) per light, or 1 without cosine flag
    std::vector<Ubo2014Channel> channels_;
};

// True for a path whose extension is ".btf" (any case): the CLI's test for this container.
bool is_ubo2014_file(const std::filesystem::path& path);

// A source over an opened file (which must outlive it); decode and decode_batch (decode_many)
// are callable from several threads.
SampleSource make_sample_source(const Ubo2014File& file);

// The file's samples as a data set description without images: its size, linear colour, not
// tileable, and per sample k (the file's order) its directions and a UBO2003 name
// (ubo2003_file_name(k, ..., extension)). What tools that write one image per sample of a data
// set (`lvst render-btf --like file.btf`) need of it.
BtfDataset describe_as_dataset(const Ubo2014File& file, const std::string& extension = ".exr");

}  // namespace lvst::btf
