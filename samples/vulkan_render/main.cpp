// Vulkan sample: draws an .lvst material on a mesh headless with the GLSL library compiled to
// SPIR-V, the way a Vulkan engine would, and writes the picture as `lvst render` does (same
// camera, light, background and image writer, so the two can be compared pixel by pixel).
//
//   lvst_sample_vulkan_render M.lvst -o OUT.png [--mesh plane|sphere|cylinder|torus]
//       [--tiles U,V] [--light T,P] [--camera T,P[,D]] [--size WxH] [--no-shadows] [--no-lod]
//       [--background B] [--ambient A] [--intensity I]
// (the options of `lvst render` with the same meaning and defaults; MSAA, shells and fins
// are not drawn here)
//
// What it takes from the runtime: the material reader, the meshes and cameras, the layer texels
// and their level-of-detail mip chain (layer_lod_levels, as the GL renderer uploads them), the
// uniform block structs (their bytes go into the buffers unchanged) and the assembled
// GlslDialect::Glsl450 sources, compiled here with glslang's library. Parallax draw only.
//
// Exit status: 0 written, 1 error, 2 no Vulkan device (message "no Vulkan device").
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <vulkan/vulkan.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>
#include <lvst/runtime/gl/uniform_blocks.hpp>
#include <lvst/runtime/image.hpp>

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::gl;

namespace {

// A Vulkan create-info struct: zeroed, with its type set.
template <class T>
T vk_info(VkStructureType type) {
    T v{};
    v.sType = type;
    return v;
}

struct NoDevice : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS)
        throw std::runtime_error(std::string(what) + " failed (VkResult " +
                                 std::to_string(static_cast<int>(r)) + ")");
}

struct Args {
    fs::path material, output;
    std::string mesh = "plane";
    glm::vec2 tiles{0.f, 0.f};  // 0: the mesh's default tiling
    float light_theta = 45.f, light_phi = 30.f;
    float cam_theta = 50.f, cam_phi = -90.f, cam_distance = 0.f;
    int width = 512, height = 512;
    bool shadows = true, lod = true;
    float background = 0.02f, ambient = 0.3f, intensity = 1.f;
};

std::vector<float> numbers(const std::string& s) {
    std::vector<float> v;
    std::size_t at = 0;
    while (at <= s.size()) {
        const std::size_t end = s.find_first_of(",x", at);
        v.push_back(
            std::stof(s.substr(at, end == std::string::npos ? std::string::npos : end - at)));
        if (end == std::string::npos) break;
        at = end + 1;
    }
    return v;
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(s + ": missing value");
            return argv[++i];
        };
        if (s == "-o" || s == "--output") {
            a.output = next();
        } else if (s == "--mesh") {
            a.mesh = next();
        } else if (s == "--tiles") {
            const auto v = numbers(next());
            if (v.size() != 2 || !(v[0] > 0.f && v[1] > 0.f))
                throw std::invalid_argument("--tiles: expected two positive counts U,V");
            a.tiles = {v[0], v[1]};
        } else if (s == "--light") {
            const auto v = numbers(next());
            if (v.size() != 2) throw std::invalid_argument("--light: expected THETA,PHI");
            a.light_theta = v[0];
            a.light_phi = v[1];
        } else if (s == "--camera") {
            const auto v = numbers(next());
            if (v.size() < 2 || v.size() > 3)
                throw std::invalid_argument("--camera: expected THETA,PHI[,D]");
            a.cam_theta = v[0];
            a.cam_phi = v[1];
            a.cam_distance = v.size() == 3 ? v[2] : 0.f;
        } else if (s == "--size") {
            const auto v = numbers(next());
            if (v.size() != 2 || v[0] < 1 || v[1] < 1)
                throw std::invalid_argument("--size: expected WxH");
            a.width = int(v[0]);
            a.height = int(v[1]);
        } else if (s == "--no-shadows") {
            a.shadows = false;
        } else if (s == "--no-lod") {
            a.lod = false;
        } else if (s == "--background") {
            a.background = std::stof(next());
        } else if (s == "--ambient") {
            a.ambient = std::stof(next());
        } else if (s == "--intensity") {
            a.intensity = std::stof(next());
        } else if (!s.empty() && s[0] != '-' && a.material.empty()) {
            a.material = s;
        } else {
            throw std::invalid_argument("unknown argument '" + s + "'");
        }
    }
    if (a.material.empty() || a.output.empty())
        throw std::invalid_argument("usage: lvst_sample_vulkan_render M.lvst -o OUT.png [options]");
    return a;
}

// glslang: one stage of the assembled library to SPIR-V for Vulkan 1.0 (which defines VULKAN).
std::vector<std::uint32_t> compile_spirv(EShLanguage stage, const std::string& source) {
    glslang::TShader shader(stage);
    const char* text = source.c_str();
    shader.setStrings(&text, 1);
    shader.setEnvInput(glslang::EShSourceGlsl, stage, glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
    const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
    if (!shader.parse(GetDefaultResources(), 450, false, messages))
        throw std::runtime_error(std::string("glslang: ") + shader.getInfoLog());
    glslang::TProgram program;
    program.addShader(&shader);
    if (!program.link(messages))
        throw std::runtime_error(std::string("glslang link: ") + program.getInfoLog());
    std::vector<std::uint32_t> spirv;
    glslang::GlslangToSpv(*program.getIntermediate(stage), spirv);
    return spirv;
}

// The few Vulkan objects of one offscreen draw, destroyed in reverse order.
class Context {
public:
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    std::uint32_t family = 0;
    std::string device_name;

    Context() {
        auto app = vk_info<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
        app.pApplicationName = "lvst_sample_vulkan_render";
        app.apiVersion = VK_API_VERSION_1_0;
        auto ici = vk_info<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
        ici.pApplicationInfo = &app;
        if (vkCreateInstance(&ici, nullptr, &instance) != VK_SUCCESS)
            throw NoDevice("no Vulkan device (vkCreateInstance failed: no driver)");
        std::uint32_t n = 0;
        vkEnumeratePhysicalDevices(instance, &n, nullptr);
        std::vector<VkPhysicalDevice> devices(n);
        vkEnumeratePhysicalDevices(instance, &n, devices.data());
        for (VkPhysicalDevice d : devices) {
            std::uint32_t qn = 0;
            vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, nullptr);
            std::vector<VkQueueFamilyProperties> q(qn);
            vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, q.data());
            for (std::uint32_t i = 0; i < qn; ++i) {
                if (q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
                    physical = d;
                    family = i;
                    break;
                }
            }
            if (physical) break;
        }
        if (!physical) throw NoDevice("no Vulkan device with a graphics queue");
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(physical, &props);
        device_name = props.deviceName;
        const float priority = 1.f;
        auto qci = vk_info<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
        qci.queueFamilyIndex = family;
        qci.queueCount = 1;
        qci.pQueuePriorities = &priority;
        auto dci = vk_info<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
        dci.queueCreateInfoCount = 1;
        dci.pQueueCreateInfos = &qci;
        check(vkCreateDevice(physical, &dci, nullptr, &device), "vkCreateDevice");
        vkGetDeviceQueue(device, family, 0, &queue);
    }
    ~Context() {
        if (device) vkDestroyDevice(device, nullptr);
        if (instance) vkDestroyInstance(instance, nullptr);
    }
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    std::uint32_t memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const {
        VkPhysicalDeviceMemoryProperties mp;
        vkGetPhysicalDeviceMemoryProperties(physical, &mp);
        for (std::uint32_t i = 0; i < mp.memoryTypeCount; ++i)
            if ((bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
        throw std::runtime_error("no suitable Vulkan memory type");
    }
};

struct Buffer {
    const Context* ctx;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size;

    Buffer(const Context& c, VkDeviceSize bytes, VkBufferUsageFlags usage) : ctx(&c), size(bytes) {
        auto bci = vk_info<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
        bci.size = bytes;
        bci.usage = usage;
        bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        check(vkCreateBuffer(c.device, &bci, nullptr, &buffer), "vkCreateBuffer");
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(c.device, buffer, &req);
        auto mai = vk_info<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        mai.allocationSize = req.size;
        mai.memoryTypeIndex =
            c.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        check(vkAllocateMemory(c.device, &mai, nullptr, &memory), "vkAllocateMemory");
        check(vkBindBufferMemory(c.device, buffer, memory, 0), "vkBindBufferMemory");
    }
    ~Buffer() {
        vkDestroyBuffer(ctx->device, buffer, nullptr);
        vkFreeMemory(ctx->device, memory, nullptr);
    }
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    void write(const void* data, std::size_t bytes, std::size_t offset = 0) {
        void* p = nullptr;
        check(vkMapMemory(ctx->device, memory, 0, size, 0, &p), "vkMapMemory");
        std::memcpy(static_cast<char*>(p) + offset, data, bytes);
        vkUnmapMemory(ctx->device, memory);
    }
    void read(void* data, std::size_t bytes) {
        void* p = nullptr;
        check(vkMapMemory(ctx->device, memory, 0, size, 0, &p), "vkMapMemory");
        std::memcpy(data, p, bytes);
        vkUnmapMemory(ctx->device, memory);
    }
};

struct Image {
    const Context* ctx;
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;

    Image(const Context& c, VkFormat format, std::uint32_t w, std::uint32_t h, std::uint32_t levels,
          std::uint32_t layers, VkImageUsageFlags usage, VkImageAspectFlags aspect)
        : ctx(&c) {
        auto ici = vk_info<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
        ici.imageType = VK_IMAGE_TYPE_2D;
        ici.format = format;
        ici.extent = {w, h, 1};
        ici.mipLevels = levels;
        ici.arrayLayers = layers;
        ici.samples = VK_SAMPLE_COUNT_1_BIT;
        ici.tiling = VK_IMAGE_TILING_OPTIMAL;
        ici.usage = usage;
        ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        check(vkCreateImage(c.device, &ici, nullptr, &image), "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(c.device, image, &req);
        auto mai = vk_info<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        mai.allocationSize = req.size;
        mai.memoryTypeIndex =
            c.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        check(vkAllocateMemory(c.device, &mai, nullptr, &memory), "vkAllocateMemory");
        check(vkBindImageMemory(c.device, image, memory, 0), "vkBindImageMemory");
        auto vci = vk_info<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
        vci.image = image;
        vci.viewType = layers > 1 || (usage & VK_IMAGE_USAGE_SAMPLED_BIT)
                           ? VK_IMAGE_VIEW_TYPE_2D_ARRAY
                           : VK_IMAGE_VIEW_TYPE_2D;
        vci.format = format;
        vci.subresourceRange = {aspect, 0, levels, 0, layers};
        check(vkCreateImageView(c.device, &vci, nullptr, &view), "vkCreateImageView");
    }
    ~Image() {
        vkDestroyImageView(ctx->device, view, nullptr);
        vkDestroyImage(ctx->device, image, nullptr);
        vkFreeMemory(ctx->device, memory, nullptr);
    }
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;
};

void barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
             VkAccessFlags src_access, VkAccessFlags dst_access, VkPipelineStageFlags src_stage,
             VkPipelineStageFlags dst_stage, std::uint32_t levels, std::uint32_t layers) {
    auto b = vk_info<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, levels, 0, layers};
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

VkShaderModule shader_module(VkDevice device, const std::vector<std::uint32_t>& spirv) {
    auto ci = vk_info<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = spirv.size() * sizeof(std::uint32_t);
    ci.pCode = spirv.data();
    VkShaderModule m;
    check(vkCreateShaderModule(device, &ci, nullptr, &m), "vkCreateShaderModule");
    return m;
}

int run(const Args& a) {
    const Material material = read_material(a.material);
    if (material.layer_count() > kMaxShaderLayers)
        throw std::invalid_argument("the GLSL library draws at most 16 layers");
    const auto mesh_or = make_primitive_mesh(a.mesh, a.tiles);
    if (!mesh_or) throw std::invalid_argument("--mesh: expected plane, sphere, cylinder or torus");
    const MeshData& mesh = *mesh_or;

    // --- The blocks, filled as lvst::gl::Renderer fills them (renderer.cpp).
    const float aspect = float(a.width) / float(a.height);
    const Camera cam =
        orbit_camera(bounding_sphere(mesh), a.cam_theta, a.cam_phi, a.cam_distance, aspect);
    // GL clip space -> Vulkan's: y down, depth 0..1 (column-major: columns are the inputs).
    const glm::mat4 gl_to_vulkan(1.f, 0.f, 0.f, 0.f,   //
                                 0.f, -1.f, 0.f, 0.f,  //
                                 0.f, 0.f, 0.5f, 0.f,  //
                                 0.f, 0.f, 0.5f, 1.f);
    LvstViewBlock view;
    view.view_proj = gl_to_vulkan * cam.view_proj;
    view.camera = cam.eye;
    view.light_dir =
        glm::vec4(glm::normalize(direction_from_degrees(a.light_theta, a.light_phi)), 0.f);
    view.light_radiance = glm::vec4(glm::vec3(a.intensity), 1.f);
    view.ambient = glm::vec4(glm::vec3(a.ambient * a.intensity), 0.f);

    const float texels = std::sqrt(float(material.width) * float(material.height));
    LvstObjectBlock object;
    object.model = glm::mat4(1.f);
    object.normal_matrix = glm::inverseTranspose(object.model);
    object.params = {object_units_per_tile(mesh) / texels, 0.f, 0.25f, 0.55f};

    const TexelRect extent = texture_extent(material);
    // Level of detail with the mip levels alone, as the GL renderer by default (no
    // collapsed layer).
    const LvstMaterialBlock mat =
        material_block(material, extent, 85.f, mesh_surface_height(material), 0.f, 0.f);

    // --- The layer texels and mip levels the GL renderer uploads (material_textures.cpp).
    std::vector<LayerSliceLevel> levels;
    if (a.lod) {
        levels = layer_lod_levels(material, false);
    } else {
        levels.push_back({extent.width, extent.height, pack_layer_slices(material)});
    }
    const auto level_count = static_cast<std::uint32_t>(levels.size());
    const auto slice_count = static_cast<std::uint32_t>(levels.front().slice_count());

    // --- SPIR-V of the parallax entry point for this material.
    ShaderFeatures features = ShaderFeatures::of(material);
    features.shadows = a.shadows;
    features.level_of_detail = a.lod;
    const ShaderStageFiles files = shader_entry_files(ShaderEntry::Parallax);
    glslang::InitializeProcess();
    std::vector<std::uint32_t> vert_spv, frag_spv;
    try {
        vert_spv = compile_spirv(EShLangVertex,
                                 assemble_shader(files.vertex, GlslDialect::Glsl450, features));
        frag_spv = compile_spirv(EShLangFragment,
                                 assemble_shader(files.fragment, GlslDialect::Glsl450, features));
    } catch (...) {
        glslang::FinalizeProcess();
        throw;
    }
    glslang::FinalizeProcess();

    // --- Vulkan.
    Context ctx;
    VkDevice dev = ctx.device;
    const auto W = static_cast<std::uint32_t>(a.width), H = static_cast<std::uint32_t>(a.height);
    constexpr VkFormat color_format = VK_FORMAT_R32G32B32A32_SFLOAT;  // as GL's RGBA32F target
    constexpr VkFormat layer_format = VK_FORMAT_R32G32B32A32_SFLOAT;  // TextureFormat::Float
    constexpr VkFormat depth_format = VK_FORMAT_D32_SFLOAT;
    {
        VkFormatProperties fp;
        vkGetPhysicalDeviceFormatProperties(ctx.physical, layer_format, &fp);
        if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT))
            throw std::runtime_error("the device cannot filter R32G32B32A32_SFLOAT linearly");
    }

    Image color(ctx, color_format, W, H, 1, 1,
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                VK_IMAGE_ASPECT_COLOR_BIT);
    Image depth(ctx, depth_format, W, H, 1, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                VK_IMAGE_ASPECT_DEPTH_BIT);
    Image layers(ctx, layer_format, std::uint32_t(levels.front().width),
                 std::uint32_t(levels.front().height), level_count, slice_count,
                 VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                 VK_IMAGE_ASPECT_COLOR_BIT);

    std::size_t staging_bytes = 0;
    for (const LayerSliceLevel& l : levels) staging_bytes += l.rgba.size() * sizeof(float);
    Buffer staging(ctx, staging_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    std::vector<VkBufferImageCopy> copies;
    {
        std::size_t offset = 0;
        for (std::uint32_t i = 0; i < level_count; ++i) {
            const LayerSliceLevel& l = levels[i];
            staging.write(l.rgba.data(), l.rgba.size() * sizeof(float), offset);
            VkBufferImageCopy c{};
            c.bufferOffset = offset;
            c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, i, 0, slice_count};
            c.imageExtent = {std::uint32_t(l.width), std::uint32_t(l.height), 1};
            copies.push_back(c);
            offset += l.rgba.size() * sizeof(float);
        }
    }
    Buffer readback(ctx, VkDeviceSize(W) * H * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT);

    Buffer view_ubo(ctx, sizeof view, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    Buffer object_ubo(ctx, sizeof object, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    const std::size_t material_bytes = LvstMaterialBlock::upload_size(material.layer_count());
    Buffer material_ubo(ctx, material_bytes, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    view_ubo.write(&view, sizeof view);
    object_ubo.write(&object, sizeof object);
    material_ubo.write(&mat, material_bytes);

    Buffer vbo(ctx, mesh.vertices.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    vbo.write(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vertex));
    Buffer ibo(ctx, mesh.indices.size() * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    ibo.write(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t));

    // Sampler: GL_LINEAR_MIPMAP_LINEAR over the levels with LOD, GL_LINEAR on level 0 without.
    auto sci = vk_info<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
    sci.magFilter = sci.minFilter = VK_FILTER_LINEAR;
    sci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
    const VkSamplerAddressMode wrap =
        material.tileable ? VK_SAMPLER_ADDRESS_MODE_REPEAT : VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sci.addressModeU = sci.addressModeV = wrap;
    sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sci.minLod = 0.f;
    sci.maxLod = a.lod ? float(level_count - 1) : 0.f;
    VkSampler sampler;
    check(vkCreateSampler(dev, &sci, nullptr, &sampler), "vkCreateSampler");

    // Descriptors at the library's default Vulkan bindings (lvst::gl::Bindings, set 0).
    const Bindings bind;
    const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    const VkDescriptorSetLayoutBinding dslb[] = {
        {std::uint32_t(bind.view_block), VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
        {std::uint32_t(bind.object_block), VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
        {std::uint32_t(bind.material_block), VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
        {std::uint32_t(bind.layers_binding), VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages,
         nullptr}};
    auto dslci = vk_info<VkDescriptorSetLayoutCreateInfo>(
        VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    dslci.bindingCount = 4;
    dslci.pBindings = dslb;
    VkDescriptorSetLayout set_layout;
    check(vkCreateDescriptorSetLayout(dev, &dslci, nullptr, &set_layout),
          "vkCreateDescriptorSetLayout");
    const VkDescriptorPoolSize pool_sizes[] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 3},
                                               {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1}};
    auto dpci = vk_info<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dpci.maxSets = 1;
    dpci.poolSizeCount = 2;
    dpci.pPoolSizes = pool_sizes;
    VkDescriptorPool pool;
    check(vkCreateDescriptorPool(dev, &dpci, nullptr, &pool), "vkCreateDescriptorPool");
    auto dsai =
        vk_info<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    dsai.descriptorPool = pool;
    dsai.descriptorSetCount = 1;
    dsai.pSetLayouts = &set_layout;
    VkDescriptorSet set;
    check(vkAllocateDescriptorSets(dev, &dsai, &set), "vkAllocateDescriptorSets");
    const VkDescriptorBufferInfo buffer_infos[] = {{view_ubo.buffer, 0, VK_WHOLE_SIZE},
                                                   {object_ubo.buffer, 0, VK_WHOLE_SIZE},
                                                   {material_ubo.buffer, 0, VK_WHOLE_SIZE}};
    const VkDescriptorImageInfo image_info{sampler, layers.view,
                                           VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet writes[4];
    for (int i = 0; i < 4; ++i) {
        writes[i] = vk_info<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        writes[i].dstSet = set;
        writes[i].dstBinding = dslb[i].binding;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = dslb[i].descriptorType;
        if (i < 3) {
            writes[i].pBufferInfo = &buffer_infos[i];
        } else {
            writes[i].pImageInfo = &image_info;
        }
    }
    vkUpdateDescriptorSets(dev, 4, writes, 0, nullptr);

    auto plci = vk_info<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &set_layout;
    VkPipelineLayout pipeline_layout;
    check(vkCreatePipelineLayout(dev, &plci, nullptr, &pipeline_layout), "vkCreatePipelineLayout");

    // Render pass: colour cleared to the background (alpha 1, as Renderer expects), depth to 1.
    VkAttachmentDescription att[2]{};
    att[0].format = color_format;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    att[1] = att[0];
    att[1].format = depth_format;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    const VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &color_ref;
    subpass.pDepthStencilAttachment = &depth_ref;
    VkSubpassDependency dep{};
    dep.srcSubpass = 0;
    dep.dstSubpass = VK_SUBPASS_EXTERNAL;
    dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dep.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    auto rpci = vk_info<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
    rpci.attachmentCount = 2;
    rpci.pAttachments = att;
    rpci.subpassCount = 1;
    rpci.pSubpasses = &subpass;
    rpci.dependencyCount = 1;
    rpci.pDependencies = &dep;
    VkRenderPass render_pass;
    check(vkCreateRenderPass(dev, &rpci, nullptr, &render_pass), "vkCreateRenderPass");
    const VkImageView fb_views[] = {color.view, depth.view};
    auto fci = vk_info<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
    fci.renderPass = render_pass;
    fci.attachmentCount = 2;
    fci.pAttachments = fb_views;
    fci.width = W;
    fci.height = H;
    fci.layers = 1;
    VkFramebuffer framebuffer;
    check(vkCreateFramebuffer(dev, &fci, nullptr, &framebuffer), "vkCreateFramebuffer");

    // Pipeline: the attributes of section 3 of docs/integration.md, the GL renderer's state.
    const VkShaderModule vs = shader_module(dev, vert_spv),
                         fs_module = shader_module(dev, frag_spv);
    VkPipelineShaderStageCreateInfo stage_ci[2]{};
    for (auto& s : stage_ci) s.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    stage_ci[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stage_ci[0].module = vs;
    stage_ci[0].pName = "main";
    stage_ci[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stage_ci[1].module = fs_module;
    stage_ci[1].pName = "main";
    const VkVertexInputBindingDescription vbind{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription vattr[] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
        {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, tangent)},
        {3, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)}};
    auto vin = vk_info<VkPipelineVertexInputStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
    vin.vertexBindingDescriptionCount = 1;
    vin.pVertexBindingDescriptions = &vbind;
    vin.vertexAttributeDescriptionCount = 4;
    vin.pVertexAttributeDescriptions = vattr;
    auto ia = vk_info<VkPipelineInputAssemblyStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    const VkViewport viewport{0.f, 0.f, float(W), float(H), 0.f, 1.f};
    const VkRect2D scissor{{0, 0}, {W, H}};
    auto vp = vk_info<VkPipelineViewportStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
    vp.viewportCount = 1;
    vp.pViewports = &viewport;
    vp.scissorCount = 1;
    vp.pScissors = &scissor;
    auto rs = vk_info<VkPipelineRasterizationStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_BACK_BIT;
    // The meshes wind counter-clockwise as GL sees them. The y flip of the projection mirrors
    // the triangles in framebuffer coordinates, and Vulkan's framebuffer y points down, which
    // mirrors them back: counter-clockwise stays the front face (as with GL_CCW).
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.f;
    auto ms = vk_info<VkPipelineMultisampleStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    auto ds = vk_info<VkPipelineDepthStencilStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                           VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    auto cb = vk_info<VkPipelineColorBlendStateCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    auto gpci =
        vk_info<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
    gpci.stageCount = 2;
    gpci.pStages = stage_ci;
    gpci.pVertexInputState = &vin;
    gpci.pInputAssemblyState = &ia;
    gpci.pViewportState = &vp;
    gpci.pRasterizationState = &rs;
    gpci.pMultisampleState = &ms;
    gpci.pDepthStencilState = &ds;
    gpci.pColorBlendState = &cb;
    gpci.layout = pipeline_layout;
    gpci.renderPass = render_pass;
    VkPipeline pipeline;
    check(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gpci, nullptr, &pipeline),
          "vkCreateGraphicsPipelines");

    // One command buffer: upload the layers, draw, copy the colour into the readback buffer.
    auto cpci = vk_info<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    cpci.queueFamilyIndex = ctx.family;
    VkCommandPool cmd_pool;
    check(vkCreateCommandPool(dev, &cpci, nullptr, &cmd_pool), "vkCreateCommandPool");
    auto cbai =
        vk_info<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    cbai.commandPool = cmd_pool;
    cbai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cbai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    check(vkAllocateCommandBuffers(dev, &cbai, &cmd), "vkAllocateCommandBuffers");
    auto begin = vk_info<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
    barrier(cmd, layers.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
            VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
            VK_PIPELINE_STAGE_TRANSFER_BIT, level_count, slice_count);
    vkCmdCopyBufferToImage(cmd, staging.buffer, layers.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                           std::uint32_t(copies.size()), copies.data());
    barrier(cmd, layers.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT,
            VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
            VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
            level_count, slice_count);
    VkClearValue clears[2];
    clears[0].color = {{a.background, a.background, a.background, 1.f}};
    clears[1].depthStencil = {1.f, 0};
    auto rpbi = vk_info<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
    rpbi.renderPass = render_pass;
    rpbi.framebuffer = framebuffer;
    rpbi.renderArea = scissor;
    rpbi.clearValueCount = 2;
    rpbi.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &rpbi, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_layout, 0, 1, &set, 0,
                            nullptr);
    const VkDeviceSize zero = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vbo.buffer, &zero);
    vkCmdBindIndexBuffer(cmd, ibo.buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, std::uint32_t(mesh.indices.size()), 1, 0, 0, 0);
    vkCmdEndRenderPass(cmd);
    VkBufferImageCopy out{};
    out.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    out.imageExtent = {W, H, 1};
    vkCmdCopyImageToBuffer(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer,
                           1, &out);
    auto host = vk_info<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    host.srcQueueFamilyIndex = host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    host.buffer = readback.buffer;
    host.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                         nullptr, 1, &host, 0, nullptr);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    auto fenci = vk_info<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    VkFence fence;
    check(vkCreateFence(dev, &fenci, nullptr, &fence), "vkCreateFence");
    auto submit = vk_info<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    check(vkQueueSubmit(ctx.queue, 1, &submit, fence), "vkQueueSubmit");
    check(vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");

    // Rows come top first (the y flip), as Framebuffer::read_rgba(true) gives them under GL.
    std::vector<float> rgba(std::size_t(W) * H * 4);
    readback.read(rgba.data(), rgba.size() * sizeof(float));
    RgbImage img(a.width, a.height);
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = rgba[i * 4 + c];
    write_image(a.output, img);

    vkDestroyFence(dev, fence, nullptr);
    vkDestroyCommandPool(dev, cmd_pool, nullptr);
    vkDestroyPipeline(dev, pipeline, nullptr);
    vkDestroyShaderModule(dev, vs, nullptr);
    vkDestroyShaderModule(dev, fs_module, nullptr);
    vkDestroyFramebuffer(dev, framebuffer, nullptr);
    vkDestroyRenderPass(dev, render_pass, nullptr);
    vkDestroyPipelineLayout(dev, pipeline_layout, nullptr);
    vkDestroyDescriptorPool(dev, pool, nullptr);
    vkDestroyDescriptorSetLayout(dev, set_layout, nullptr);
    vkDestroySampler(dev, sampler, nullptr);
    std::printf("wrote %s: %ux%u, parallax on %s (%s)\n", a.output.string().c_str(), W, H,
                a.mesh.c_str(), ctx.device_name.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const NoDevice& e) {
        std::fprintf(stderr, "lvst_sample_vulkan_render: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lvst_sample_vulkan_render: error: %s\n", e.what());
        return 1;
    }
}
