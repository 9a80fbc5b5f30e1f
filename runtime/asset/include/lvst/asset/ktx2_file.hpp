#pragma once
// A KTX 2.0 file writer (the Khronos KTX File Format Specification, version 2.0): one 2D
// texture array of a GpuFormat with its mip levels, a basic Data Format Descriptor, key/value
// data and no supercompression. Bytes in memory; the caller writes them (docs/format.md, KTX2
// containers).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <lvst/asset/gpu_format.hpp>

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

}  // namespace lvst::asset
