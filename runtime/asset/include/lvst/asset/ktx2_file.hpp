#pragma once
// A KTX 2.0 file writer and reader (the Khronos KTX File Format Specification, version 2.0):
// one 2D texture array of a GpuFormat with its mip levels, a basic Data Format Descriptor,
// key/value data and no supercompression. Bytes in memory; the caller reads and writes the
// files (docs/format.md, KTX2 containers).
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <lvst/asset/gpu_format.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::asset {

struct Ktx2Texture {
    GpuFormat format = GpuFormat::RGBA16F;
    int width = 0, height = 0;  // level 0
    int layers = 1;             // array layers (layerCount; >= 1: always an array texture)
    // levels[0] is the base level; level l is max(1, width >> l) x max(1, height >> l). Each
    // holds the image of every array layer, layer 0 first, as image_bytes() of that size.
    std::vector<std::vector<std::uint8_t>> levels;
    // Written as key NUL value NUL, sorted by key as the specification requires.
    std::vector<std::pair<std::string, std::string>> key_values;
    bool colour = false;  // BT.709 primaries in the descriptor; false: unspecified (data)
};

// The file. Throws std::invalid_argument when the sizes disagree (a level of the wrong length,
// no level, more levels than the chain has) or a key is empty or holds a NUL.
std::vector<std::uint8_t> encode_ktx2(const Ktx2Texture& t);

// The Data Format Descriptor of `f` as the file stores it: dfdTotalSize, then one basic
// descriptor block (KHR_DF_KHR_DESCRIPTORTYPE_BASICFORMAT, version 2) with its samples.
std::vector<std::uint32_t> data_format_descriptor(GpuFormat f, bool colour);

// What decode_ktx2() throws for a file it refuses: the problem in one line, without a file name
// (the bytes have none), so that the caller names the file: InputError(path, e.what()).
class Ktx2Error : public InputError {
public:
    explicit Ktx2Error(const std::string& problem) : InputError(problem) {}
};

// The inverse of encode_ktx2(): the texture a file of the kind it writes holds. Reads what lvst
// writes and refuses the rest by name: a vkFormat that is not a GpuFormat, a cube map, a 3D
// texture, supercompression, levelCount 0 (levels left for the loader to generate), a
// descriptor other than the one data_format_descriptor() gives for the format (the colour flag
// read from its primaries), a non-linear transfer function. Every offset and length (level
// index, descriptor, key/value entries, each level's bytes against image_bytes()) is checked
// against `file` before it is read or anything is allocated, so a truncated, corrupted or
// hostile file raises Ktx2Error, never a crash, an out-of-bounds read or an allocation beyond
// the file's size. Limits: 65536 texels a side and 65536 layers. layerCount 0 (not an array)
// reads as 1 layer. key_values come in file order; a value's terminating NUL is removed.
Ktx2Texture decode_ktx2(std::span<const std::uint8_t> file);

}  // namespace lvst::asset
