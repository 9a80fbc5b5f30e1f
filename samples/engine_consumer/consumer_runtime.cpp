// An engine's CPU side with lvst::runtime alone: the material arrives as bytes (from the
// engine's archive; here a file), is unpacked with a status instead of exceptions, and is
// evaluated on the engine's own threads through the ParallelFor hook.
//   consumer_runtime M.lvstpack
#include <cstdio>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material_pack.hpp>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: consumer_runtime M.lvstpack\n");
        return 2;
    }
    std::ifstream in(argv[1], std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    lvst::Material material;
    std::string detail;
    const lvst::PackStatus status = lvst::unpack_material(bytes, material, &detail);
    if (status != lvst::PackStatus::Ok) {
        std::fprintf(stderr, "consumer_runtime: %s: %s: %s\n", argv[1],
                     std::string(lvst::pack_status_text(status)).c_str(), detail.c_str());
        return 1;
    }
    // Untrusted bytes: a cut-off copy gets a status, and `material` is left as it was.
    lvst::Material untouched;
    const std::span<const std::uint8_t> cut(bytes.data(), bytes.size() / 2);
    if (lvst::unpack_material(cut, untouched) != lvst::PackStatus::Truncated ||
        !untouched.layers.empty()) {
        std::fprintf(stderr, "consumer_runtime: a truncated buffer was not reported\n");
        return 1;
    }

    // The engine's job system, reduced to two std::threads over halves of the rows.
    const lvst::ParallelFor two_threads = [](std::size_t count, std::size_t,
                                             const lvst::RangeBody& body) {
        std::thread other([&] { body(0, count / 2); });
        body(count / 2, count);
        other.join();
    };
    const lvst::DirectionPair dirs{lvst::direction_from_degrees(45.f, 30.f),
                                   lvst::direction_from_degrees(30.f, 210.f)};
    const lvst::RgbImage threaded = lvst::render_rectified(material, dirs, {}, two_threads);
    const lvst::RgbImage serial = lvst::render_rectified(material, dirs, {});
    if (threaded.rgb != serial.rgb) {
        std::fprintf(stderr, "consumer_runtime: the split changed the image\n");
        return 1;
    }
    double mean[3] = {0, 0, 0};
    for (std::size_t i = 0; i < serial.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) mean[c] += serial.rgb[i * 3 + c];
    for (double& v : mean) v /= double(serial.pixel_count());
    std::printf("consumer_runtime: %d x %d, %d layers, %zu bytes; mean radiance %.4f %.4f %.4f\n",
                material.width, material.height, material.layer_count(), bytes.size(), mean[0],
                mean[1], mean[2]);
    return 0;
}
