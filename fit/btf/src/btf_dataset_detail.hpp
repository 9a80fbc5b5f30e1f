#pragma once
// Shared internals of the BTF data set layer: how a sample file is decoded into its compact
// resident form, and how that form expands to linear floats. open_dataset, load_sample_linear
// and SampleStore all go through these functions so that they agree bit for bit.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <lvst/btf/btf_dataset.hpp>

namespace lvst::btf::detail {

// The compact form a sample is kept in: 8-bit codes for PNG/JPEG (decoded through the sRGB
// table or /255 when the set is linear), IEEE half floats for OpenEXR (always linear).
enum class Storage { Bytes8, Half };

// Lower-case extension with the dot (".png"); "" when there is none.
std::string lower_extension(const std::filesystem::path& file);
// Why `file` cannot be read as an image file, or empty when it is a readable regular file:
// "missing image file", "is a folder, not an image file", "is not a regular file (a FIFO,
// socket or device), not an image file" or "cannot be read: <errno text>".
std::string image_file_problem(const std::filesystem::path& file);
// True for the extensions a data set may hold: .jpg .jpeg .png .exr (any case).
bool is_image_extension(const std::filesystem::path& file);
// Storage for one file, from its extension.
Storage storage_of(const std::filesystem::path& file);
// The storage of a whole data set (open_dataset guarantees all samples agree).
Storage storage_of(const BtfDataset& set);

// Reads the image header of `file` (no pixels). Throws InputError naming the file.
void read_image_size(const std::filesystem::path& file, int& width, int& height);

// Decodes `file` into `dst` (width*height*3 values, RGB interleaved, row 0 first). The decoded
// image must be exactly width x height. Throws InputError naming the file for a missing,
// truncated or corrupt image, a size mismatch, or (EXR) values that are not finite in half.
void decode_bytes8(const std::filesystem::path& file, int width, int height, std::uint8_t* dst);
void decode_half(const std::filesystem::path& file, int width, int height, std::uint16_t* dst);

// Expands `count` compact values to linear floats multiplied by `scale` (= 1 / Li).
void expand_bytes8(const std::uint8_t* src, std::size_t count, bool srgb, float scale, float* dst);
void expand_half(const std::uint16_t* src, std::size_t count, float scale, float* dst);

// 1 / Li, computed in one place so that every decoder multiplies by the same float.
inline float inverse_radiance(float li) { return 1.f / li; }

// A temporary name next to `file` for atomic writes: "<stem>.tmp-XXXXXXXX<ext>", so that the
// image encoders still see the real extension.
std::filesystem::path temporary_sibling(const std::filesystem::path& file);
// True for names made by temporary_sibling (left behind by a killed writer; scans skip them).
bool is_temporary_name(const std::filesystem::path& file);

}  // namespace lvst::btf::detail
