#include <lvst/btf/opened_data_set.hpp>

namespace lvst::btf {

std::unique_ptr<OpenedDataSet> open_data_set(
    const std::filesystem::path& path, int threads, Progress* progress,
    const std::function<void(int width, int height)>& check_size) {
    auto opened = std::make_unique<OpenedDataSet>();
    if (is_ubo2014_file(path)) {
        opened->ubo = Ubo2014File::open(path);
        opened->set.root = path;
        opened->set.width = opened->ubo->width();
        opened->set.height = opened->ubo->height();
        if (check_size) check_size(opened->set.width, opened->set.height);
        opened->source = make_sample_source(*opened->ubo);
        return opened;
    }
    OpenOptions options;
    options.threads = threads;
    opened->set = open_dataset(path, options, progress);
    if (check_size) check_size(opened->set.width, opened->set.height);
    opened->store = SampleStore::load(opened->set, threads, progress);
    opened->source = make_sample_source(opened->set, opened->store);
    return opened;
}

}  // namespace lvst::btf
