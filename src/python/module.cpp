// `import focustune` (README "Python"): the engine from Python over the same layers as the
// command. Devices, maps, localization of ndarray images, backbone features, and mapping a scene
// folder with the command's settings as keyword arguments (the settings table parses them, so
// names, ranges and messages are the command's). Every error is a focustune.Error whose message
// is the one the command and the C API give, and whose `code` names the kind ("io", "format",
// "invalid_argument", ...).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "backbone/backbone.h"
#include "backbone/features.h"
#include "common/error.h"
#include "common/version.h"
#include "gpu/context.h"
#include "image/image.h"
#include "io/backbone_weights_file.h"
#include "jobs/head_sources.h"
#include "jobs/map_job.h"
#include "localize/localizer.h"
#include "mapping/map_settings.h"

namespace py = pybind11;

namespace focustune::python {
namespace {

using ContextPtr = std::shared_ptr<gpu::Context>;

// focustune.Error.code: the C API's status names (FT_ERROR_IO -> "io") in lower case.
const char* code_word(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid_argument";
    case ErrorCode::Io: return "io";
    case ErrorCode::Format: return "format";
    case ErrorCode::NoDevice: return "no_device";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::OutOfMemory: return "out_of_memory";
    case ErrorCode::DeviceLost: return "device_lost";
    case ErrorCode::Vulkan: return "vulkan";
    case ErrorCode::Internal: return "internal";
    case ErrorCode::Interrupted: return "interrupted";
  }
  return "internal";
}

// One Vulkan context for every object made without one: the device of $FOCUSTUNE_DEVICE, else
// the best, with validation as $FOCUSTUNE_VALIDATION says.
ContextPtr default_context() {
  static std::weak_ptr<gpu::Context> shared;
  ContextPtr c = shared.lock();
  if (!c) {
    c = std::make_shared<gpu::Context>(gpu::ContextOptions{});
    shared = c;
  }
  return c;
}

ContextPtr context_or_default(const ContextPtr& c) { return c ? c : default_context(); }

// The image as focustune holds it: H x W x 3 (RGB) or x 4 (RGBA) or H x W (gray) uint8, any
// strides (a view of a larger array is fine).
image::RgbaImage image_from_array(const py::array& a) {
  if (!py::isinstance<py::array_t<uint8_t>>(a))
    fail(ErrorCode::InvalidArgument, "image: expected a uint8 array, got dtype " + std::string(py::str(a.dtype())));
  const py::ssize_t nd = a.ndim();
  if (nd != 2 && nd != 3) fail(ErrorCode::InvalidArgument, "image: expected H x W x 3, H x W x 4 or H x W, got " +
                                                               std::to_string(nd) + " dimensions");
  const uint32_t channels = nd == 2 ? 1u : uint32_t(a.shape(2));
  if (channels != 1 && channels != 3 && channels != 4)
    fail(ErrorCode::InvalidArgument, "image: expected 1, 3 or 4 channels, got " + std::to_string(channels));
  if (a.shape(0) == 0 || a.shape(1) == 0) fail(ErrorCode::InvalidArgument, "image: the image is empty");
  // Packed rows: a contiguous copy when the array is a strided view.
  const py::array_t<uint8_t, py::array::c_style | py::array::forcecast> packed(a);
  return image::image_from_pixels(packed.data(), uint32_t(a.shape(1)), uint32_t(a.shape(0)), channels,
                                  size_t(a.shape(1)) * channels);
}

geometry::Intrinsics intrinsics_from(const std::vector<double>& k) {
  if (k.size() != 4) fail(ErrorCode::InvalidArgument, "intrinsics: expected (fx, fy, cx, cy)");
  return {k[0], k[1], k[2], k[3]};
}

py::array_t<double> matrix_array(const geometry::Pose& p) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = p(r, c);
  return out;
}

struct Map {
  std::string path;
  localize::HeadSource source;
};

struct Pose {
  bool success = false;
  py::array_t<double> camera_to_world;
  uint32_t inliers = 0, head = 0;
  double ms_backbone = 0, ms_head = 0, ms_ransac = 0;
};

class Localizer {
 public:
  Localizer(const Map& map, const std::string& weights, const std::string& shared, uint32_t height, ContextPtr ctx,
            uint32_t top_clusters)
      : ctx_(context_or_default(ctx)) {
    localize::HeadSource source = map.source;
    jobs::choose_backbone_weights(source, weights,
                                  [&] { return jobs::backbone_weights_file(source.backbone.name, "", shared, "weights="); });
    localize::LocalizerOptions o;
    o.height = height;
    o.top_clusters = top_clusters;
    localizer_ = std::make_unique<localize::Localizer>(*ctx_, source, o);
  }

  Pose localize(const py::array& image, const std::vector<double>& intrinsics) {
    const image::RgbaImage img = image_from_array(image);
    const localize::Localization loc = localizer_->localize(img, intrinsics_from(intrinsics));
    return {loc.success, matrix_array(loc.camera_to_world), loc.inliers, loc.head,
            loc.backbone_ms, loc.head_ms, loc.ransac_ms};
  }

 private:
  ContextPtr ctx_;
  std::unique_ptr<localize::Localizer> localizer_;
};

py::array_t<float> features(const py::array& image, uint32_t height, const std::string& backbone_name,
                            const std::string& weights, const std::string& shared, ContextPtr ctx) {
  const image::RgbaImage img = image_from_array(image);
  const ContextPtr c = context_or_default(ctx);
  backbone::BackboneOptions bo;
  bo.name = backbone_name;
  bo.weights = jobs::backbone_weights_file(backbone_name, weights, shared, "weights=");
  bo.in_memory = io::load_backbone_weights(bo.name, bo.weights);
  const std::unique_ptr<backbone::Backbone> net = backbone::create_backbone(*c, bo);
  const backbone::FeatureMap f = backbone::compute_features(*c, *net, img, height);
  py::array_t<float> out({py::ssize_t(f.channels), py::ssize_t(f.height), py::ssize_t(f.width)});
  std::copy(f.values.begin(), f.values.end(), out.mutable_data());
  return out;
}

// focustune.map_scene(scene, out, sfm=None, progress=None, **settings): `focustune map` with the
// settings as keyword arguments (the flag names with '_': samples_per_image=1024); values as
// Python numbers, bools or strings.
py::dict map_scene(const std::string& scene, const std::string& out, const std::string& sfm, const std::string& shared,
                   const std::function<void(const std::string&, uint64_t, uint64_t)>& progress, ContextPtr ctx,
                   const py::kwargs& settings) {
  mapping::MapOptions o;
  o.input.scene = scene;
  o.out = out;
  o.input.sfm = sfm;
  if (sfm.empty()) o.sampling.mode = mapping::SamplingMode::Uniform;
  for (const auto& [key, value] : settings) {
    const std::string name = py::str(key);
    std::string text = py::isinstance<py::bool_>(value) ? (value.cast<bool>() ? "true" : "false")
                                                        : std::string(py::str(value));
    const mapping::MapSetting* s = mapping::find_map_setting(name);
    if (!s)
      fail(ErrorCode::InvalidArgument, "map_scene: no setting named '" + name + "' (`focustune map --help` lists them)");
    s->parse(o, text);
  }
  o.backbone.weights = jobs::backbone_weights_file(o.backbone.name, o.backbone.weights, shared, "weights=");
  if (progress)
    o.progress = [&progress](const mapping::MapProgress& p) {
      py::gil_scoped_acquire gil;
      progress(p.phase == mapping::MapProgress::Phase::Fill ? "fill" : "train", p.done, p.total);
    };
  o.stop_requested = [] {
    py::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;  // Ctrl-C stops the run (KeyboardInterrupt once it returns)
  };
  const ContextPtr c = context_or_default(ctx);
  jobs::MapJobStats st;
  {
    py::gil_scoped_release release;
    st = jobs::map_scene(*c, o);
  }
  py::dict d;
  d["images"] = st.mapping.images;
  d["visits"] = st.mapping.visits;
  d["instances"] = st.mapping.instances;
  d["iterations"] = st.mapping.iterations;
  d["fill_seconds"] = st.mapping.fill_seconds;
  d["train_seconds"] = st.mapping.train_seconds;
  d["final_loss"] = st.mapping.final_loss;
  d["map_bytes"] = st.mapping.map_bytes;
  d["diverged"] = st.mapping.diverged;
  return d;
}

}  // namespace
}  // namespace focustune::python

PYBIND11_MODULE(focustune, m) {
  using namespace focustune;
  using namespace focustune::python;
  m.doc() = "focustune: visual relocalization on any Vulkan GPU (FocusTune on ACE)";

  static py::exception<Error> error(m, "Error");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      py::object value = py::reinterpret_borrow<py::object>(error.ptr())(std::string(e.what()));
      value.attr("code") = code_word(e.code());
      PyErr_SetObject(error.ptr(), value.ptr());
    }
  });

  m.def("version", [] { return std::string(version_string()); }, "focustune's version and git revision");

  m.def(
      "devices",
      [] {
        py::list out;
        for (const gpu::DeviceInfo& d : gpu::list_devices()) {
          py::dict e;
          e["index"] = d.index;
          e["name"] = d.name;
          e["type"] = d.type_name();
          e["driver"] = d.driver_name;
          e["api_version"] = gpu::format_api_version(d.api_version);
          e["device_local_bytes"] = d.device_local_bytes;
          e["fp16_storage"] = d.storage_16bit;
          out.append(e);
        }
        return out;
      },
      "Every Vulkan device, as `focustune devices` lists them");

  py::class_<gpu::Context, ContextPtr>(m, "Context", "A Vulkan device to run on (one per thread at a time)")
      .def(py::init([](const std::string& device, bool validation, const std::string& pipeline_cache_dir) {
             gpu::ContextOptions o;
             o.device = device;
             o.validation = validation;
             o.pipeline_cache_dir = pipeline_cache_dir;
             return std::make_shared<gpu::Context>(o);
           }),
           py::arg("device") = "", py::arg("validation") = false, py::arg("pipeline_cache_dir") = "",
           "pipeline_cache_dir: a folder where the driver's compiled pipelines are kept between runs "
           "(\"\": $FOCUSTUNE_PIPELINE_CACHE when set, else none; \"off\": none)")
      .def_property_readonly("device_name", [](const gpu::Context& c) { return c.info().name; })
      .def_property_readonly(
          "pipeline_cache_status", [](gpu::Context& c) { return c.pipelines().persist_status(); },
          "What became of the pipeline cache file when the context was made (\"\" without a folder)")
      .def(
          "save_pipeline_cache", [](gpu::Context& c) { c.pipelines().save(); },
          "Write the pipeline cache file now (also done when the context goes away)")
      .def("validation_messages", &gpu::Context::validation_messages);

  py::class_<Map>(m, "Map", "A focustune map file")
      .def_static(
          "load", [](const std::string& path) { return Map{path, localize::head_source_from_map(path)}; },
          py::arg("path"))
      .def_readonly("path", &Map::path)
      .def_property_readonly("heads", [](const Map& map) { return map.source.heads.size(); })
      .def_property_readonly("image_height", [](const Map& map) { return map.source.height; })
      .def_property_readonly("backbone", [](const Map& map) { return map.source.backbone.name; })
      .def_property_readonly("embedded_backbone", [](const Map& map) { return map.source.embedded_weights; });

  py::class_<Pose>(m, "Pose", "A localization: camera_to_world (4x4, OpenCV axes), inliers, success")
      .def_readonly("success", &Pose::success)
      .def_readonly("camera_to_world", &Pose::camera_to_world)
      .def_readonly("inliers", &Pose::inliers)
      .def_readonly("head", &Pose::head)
      .def_readonly("ms_backbone", &Pose::ms_backbone)
      .def_readonly("ms_head", &Pose::ms_head)
      .def_readonly("ms_ransac", &Pose::ms_ransac)
      .def("__repr__", [](const Pose& p) {
        return "<focustune.Pose success=" + std::string(p.success ? "True" : "False") +
               " inliers=" + std::to_string(p.inliers) + ">";
      });

  py::class_<Localizer>(m, "Localizer", "Localizes images against a map")
      .def(py::init<const Map&, const std::string&, const std::string&, uint32_t, ContextPtr, uint32_t>(),
           py::arg("map"), py::arg("weights") = "", py::arg("shared") = "", py::arg("height") = 0,
           py::arg("context") = nullptr, py::arg("top_clusters") = localize::kDefaultTopClusters,
           "top_clusters: run the heads of only this many clusters per query (those whose mapping views look "
           "most like it; 0: every head)")
      .def("localize", &Localizer::localize, py::arg("image"), py::arg("intrinsics"),
           "image: H x W x 3 uint8 (RGB), intrinsics: (fx, fy, cx, cy) of that image");

  m.def("features", &features, py::arg("image"), py::arg("height") = 480, py::arg("backbone") = "xfeat",
        py::arg("weights") = "", py::arg("shared") = "", py::arg("context") = nullptr,
        "The backbone's C x H/8 x W/8 float32 descriptors of an H x W x 3 uint8 image resized to `height` rows");

  m.def("map_scene", &map_scene, py::arg("scene"), py::arg("out"), py::arg("sfm") = "", py::arg("shared") = "",
        py::arg("progress") = nullptr, py::arg("context") = nullptr,
        "`focustune map SCENE OUT --sfm SFM` with the command's settings as keyword arguments; returns the stats");
}
