#pragma once
// A data set on disk, whichever form it takes (a UBO2003 folder, a btf.json manifest, a UBO2014
// .btf file), opened as one SampleSource that owns what it reads: what the commands that read a
// capture (fit, eval, export) would otherwise each spell out.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/btf/ubo2014.hpp>
#include <lvst/io/progress.hpp>

namespace lvst::btf {

struct OpenedDataSet {
    // A UBO2014 file keeps its factors resident and decodes on demand (no store); `set` then
    // carries only its root and size.
    std::optional<Ubo2014File> ubo;
    BtfDataset set;
    SampleStore store;
    SampleSource source;  // reads `ubo` or `store`, so the object stays where it was made
};

// Opens `path` and, for a folder or manifest, decodes every image into the store. `check_size`
// (may be empty) runs on the set's width and height before any image is decoded, so a set of
// the wrong size is refused without the work; it reports by throwing.
std::unique_ptr<OpenedDataSet> open_data_set(
    const std::filesystem::path& path, int threads, Progress* progress,
    const std::function<void(int width, int height)>& check_size = {});

}  // namespace lvst::btf
