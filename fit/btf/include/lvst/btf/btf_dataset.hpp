#pragma once
// BTF data sets (docs/datasets.md): the UBO2003 layout (a folder per view, or the same names
// flat; .jpg, .png or .exr; angles parsed from the names) and the toolkit's own btf.json manifest.
// Opening a data set parses and validates everything but decodes no pixels; SampleStore keeps
// all images resident in their compact form (8-bit or half) so a paper-scale set (192x192,
// 10,000 images) fits in ~1.1 GB, and decodes one sample to linear floats on demand.
// Layouts, validation rules and measured loading speed: docs/datasets.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/image.hpp>

namespace lvst::btf {

enum class ColorSpace { Srgb, Linear };

struct BtfSample {
    std::filesystem::path file;  // relative to the data set root (generic '/' separators)
    float light_theta = 0.f, light_phi = 0.f;  // degrees
    float view_theta = 0.f, view_phi = 0.f;    // degrees
    float incident_radiance = 1.f;             // Li; images are divided by it when decoded

    DirectionPair directions() const {
        return DirectionPair::from_degrees(light_theta, light_phi, view_theta, view_phi);
    }
};

// One data set. All samples share one size and one storage kind: either all 8-bit (.png/.jpg,
// decoded in `color_space`) or all OpenEXR (always linear; color_space is then Linear).
// Samples are in manifest order, or sorted by relative path for a UBO2003 scan.
struct BtfDataset {
    std::filesystem::path root;
    int width = 0;
    int height = 0;
    ColorSpace color_space = ColorSpace::Srgb;
    bool tileable = false;
    std::vector<BtfSample> samples;
};

struct OpenOptions {
    bool check_image_sizes = true;  // read every image header (cheap) to check sizes agree
    int threads = 0;                // for header checks; <= 0: all hardware threads
};

// Opens `root`: btf.json if present (or `root` may name a .json manifest itself), else a
// UBO2003 scan of `root` and its direct subfolders (.jpg/.jpeg/.png/.exr; other files and
// leftover "*.tmp-*" files of interrupted writes are ignored). Throws InputError naming the file
// and the problem for: unparsable names, angles out of range (theta in [0, 90), phi in
// [0, 360]), duplicate (light, view) pairs (naming both files; phi 360 = 0 and any phi at
// theta 0 count as the same direction), images of different sizes (naming the file and both
// sizes), unreadable image headers, missing files, a malformed manifest (naming the field),
// EXR mixed with 8-bit images, an empty folder. Pixel data is not decoded here, so a truncated
// image body is reported by load_sample_linear / SampleStore::load.
BtfDataset open_dataset(const std::filesystem::path& root, const OpenOptions& options = {},
                        Progress* progress = nullptr);

// Decodes one sample to linear RGB divided by Li (sRGB decode unless the set is linear; EXR
// values are read as half, the precision SampleStore keeps), bit-identical to
// SampleStore::decode_linear. Throws InputError naming the file for a corrupt or truncated
// image (never returns a partly decoded one), a size other than the set's, or non-finite EXR
// values.
RgbImage load_sample_linear(const BtfDataset& set, std::size_t index);

// All samples of a data set resident in memory in compact form.
class SampleStore {
public:
    // Decodes every image (in parallel, progress on `progress`). Throws InputError for the
    // first corrupt image, naming it.
    static SampleStore load(const BtfDataset& set, int threads = 0, Progress* progress = nullptr);

    std::size_t size() const { return count_; }
    int width() const { return width_; }
    int height() const { return height_; }
    // Linear RGB / Li of sample k into `rgb` (width*height*3 floats).
    void decode_linear(std::size_t k, std::span<float> rgb) const;
    // Linear RGB / Li of one pixel of sample k (k < size(), 0 <= x < width, 0 <= y < height;
    // not checked: this is the fitter's inner loop).
    void pixel_linear(std::size_t k, int x, int y, float rgb[3]) const;
    // Memory held by the store: pixel data (1 byte per channel for 8-bit inputs, 2 for EXR)
    // plus 4 bytes per sample.
    std::size_t bytes() const;

private:
    int width_ = 0, height_ = 0;
    std::size_t count_ = 0;
    bool half_ = false;  // true: stored as half floats (EXR input), else sRGB/linear 8-bit
    bool srgb_ = true;
    std::vector<float> inv_li_;  // 1 / Li per sample
    std::vector<std::uint8_t> bytes8_;
    std::vector<std::uint16_t> halfs_;
};

// ----- writing (used by `lvst gen` and `lvst render-btf`) -----

// The 81 directions of the UBO2003 sampling as (theta, phi) degrees: theta 0,15,...,75 with
// 1,6,12,18,20,24 evenly spaced phis starting at 0; ordered by theta, then phi.
std::vector<std::pair<float, float>> ubo2003_directions();

// "tvTTT_pvPPP/NNNNN tlTTT plPPP tvTTT pvPPP.<ext>", angles rounded to integer degrees.
std::filesystem::path ubo2003_file_name(std::size_t index, const BtfSample& s,
                                        const std::string& extension);

// Writes a linear image to `file` (format from the extension: .png/.jpg 8-bit encoded in
// `space` -- sRGB via linear_to_srgb8, or round(v * 255) clamped for Linear --, JPEG quality 95;
// .exr half linear, zip), atomically: "<stem>.tmp-XXXXXXXX<ext>" in the same folder, then
// renamed. Creates missing parent folders. Throws InputError naming the file if it cannot.
void write_sample_image(const std::filesystem::path& file, const RgbImage& linear,
                        ColorSpace space);

// Writes <root>/btf.json describing `set` (atomically), file paths relative to root with '/'
// separators (absolute paths under root are made relative).
void write_manifest(const BtfDataset& set);

}  // namespace lvst::btf
