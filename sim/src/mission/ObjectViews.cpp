#include "pipescan/sim/mission/ObjectViews.hpp"

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/NameTable.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scene/RayScene.hpp"

namespace pipescan::sim {
namespace {

// The lone object floats this high in a tank this big: no floor or wall within any view.
constexpr double kObjectHeightM = 50.0;
const Eigen::Vector3d kTankSizeM(120.0, 120.0, 100.0);
// Beyond the object's bounding sphere: the facets' tolerance and float rounding (m).
constexpr double kNearMarginM = 0.05;

ScannerProfile idealProfile(ScannerProfile p) {
  for (FlatPort* port : {&p.camera_port, &p.laser_port}) {
    port->n_air = 1.0;
    port->n_glass = 1.0;
    port->n_water = 1.0;
  }
  p.detection_threshold = 0.0;
  return p;
}

}  // namespace

namespace {

constexpr core::Named<ViewMode> kViewModeNames[] = {{ViewMode::kIdeal, "ideal"},
                                                    {ViewMode::kScanner, "scanner"}};

}  // namespace

const char* viewModeName(ViewMode mode) {
  return core::nameOf(kViewModeNames, mode);
}

std::optional<ViewMode> parseViewMode(const std::string& name) {
  return core::valueNamed(kViewModeNames, name);
}

struct ObjectViewRenderer::Impl {
  struct Lone {
    int class_id = 0;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<RayScene> rays;
    Eigen::Vector3d centre_world;
    double radius_m = 0;  ///< the object and its stubs lie within this of centre_world
  };
  ViewMode mode;
  double pipe_stub_m = 0.0;
  ScannerProfile profile;
  std::uint64_t seed;
  std::vector<models::CatalogEntry> catalog;
  std::vector<Lone> objects;
  std::unique_ptr<Scanner> scanner;

  const Lone& find(int class_id) const {
    for (const auto& o : objects)
      if (o.class_id == class_id) return o;
    throw core::InputError(core::str("the model catalog has no class ", class_id));
  }
};

ObjectViewRenderer::ObjectViewRenderer(const std::filesystem::path& models_dir, ViewMode mode,
                                       const ScannerProfile& profile, std::uint64_t seed,
                                       double pipe_stub_m)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (!(pipe_stub_m >= 0.0 && pipe_stub_m <= 2.0))
    throw core::InputError(core::str("pipe stub ", pipe_stub_m, " m is not in 0 to 2 m"));
  m.pipe_stub_m = pipe_stub_m;
  m.mode = mode;
  m.profile = mode == ViewMode::kIdeal ? idealProfile(profile) : profile;
  m.seed = seed;
  validateProfile(m.profile, "view profile");
  ModelLibrary library(models_dir);
  m.catalog = models::readCatalog(models_dir);
  Water water;
  if (mode == ViewMode::kIdeal) water = Water{1.0, 0.0};
  for (const auto& entry : m.catalog) {
    Impl::Lone lone;
    lone.class_id = entry.class_id;
    lone.scene = std::make_unique<Scene>();
    Scene& s = *lone.scene;
    s.name = "lone " + entry.slug;
    s.tank.size_m = kTankSizeM;
    s.tank.walls = false;
    s.water = water;
    SceneObject o;
    o.id = entry.slug;
    o.instance = 1;
    o.model = library.catalogModel(entry.slug);
    o.source = entry.slug;
    o.T_world_object.translation() = Eigen::Vector3d(0, 0, kObjectHeightM);
    const models::Bounds b = models::bounds(o.model->mesh);
    lone.centre_world = o.T_world_object * (0.5 * (b.min + b.max));
    lone.radius_m = 0.5 * (b.max - b.min).norm();
    s.objects.push_back(o);
    if (pipe_stub_m > 0)
      for (std::size_t k = 0; k < o.model->ports.size(); ++k) {
        ScenePipe pipe;
        pipe.name = core::str("stub-", k);
        pipe.instance = 2 + static_cast<int>(k);
        pipe.start_m = o.portPosition(k);
        pipe.end_m = pipe.start_m + pipe_stub_m * o.portAxis(k);
        pipe.from = {0, static_cast<int>(k)};
        lone.radius_m = std::max(lone.radius_m, (pipe.end_m - lone.centre_world).norm() +
                                                    o.model->ports[k].pipe_diameter_m);
        s.pipes.push_back(pipe);
      }
    lone.rays = std::make_unique<RayScene>(s);
    m.objects.push_back(std::move(lone));
  }
  m.scanner = std::make_unique<Scanner>(m.profile, water, ReconstructionModel::kExact);
}

ObjectViewRenderer::~ObjectViewRenderer() = default;

ObjectView ObjectViewRenderer::render(int class_id, const Eigen::Vector3d& direction,
                                      double distance_m, std::uint64_t stream) const {
  return renderLines(class_id, direction, distance_m, stream, false);
}

ObjectView ObjectViewRenderer::renderEveryLine(int class_id, const Eigen::Vector3d& direction,
                                               double distance_m, std::uint64_t stream) const {
  return renderLines(class_id, direction, distance_m, stream, true);
}

ObjectView ObjectViewRenderer::renderLines(int class_id, const Eigen::Vector3d& direction,
                                           double distance_m, std::uint64_t stream,
                                           bool every_line) const {
  // The distance comes from options and database manifests: bad values are input errors.
  if (!(std::isfinite(distance_m) && distance_m > 0 && distance_m <= 100))
    throw core::InputError(
        core::str("a view distance must be in (0, 100] m (got ", distance_m, ")"));
  PIPESCAN_CHECK(direction.norm() > 0.5);
  const Impl& m = *impl_;
  const Impl::Lone& lone = m.find(class_id);
  const Eigen::Vector3d eye = lone.centre_world + direction.normalized() * distance_m;
  const Eigen::Isometry3d T_world_scanner = lookAtScanner(eye, lone.centre_world);
  const ConstantMotion still(T_world_scanner, Eigen::Vector3d::Zero(), 0.0);
  ScanConfig config;
  config.noise_scale = m.mode == ViewMode::kIdeal ? 0.0 : 1.0;
  config.seed = m.seed;
  config.scan_index = stream;
  // Only lines whose fan passes near the object are traced: the others could return only water
  // or the tank's floor 50 m away, whose points the view drops (the same cloud, bit for bit).
  config.only_near_world = lone.centre_world;
  config.only_near_radius_m = every_line ? 0.0 : lone.radius_m + kNearMarginM;
  const Scan scan = m.scanner->scan(*lone.rays, still, Eigen::Isometry3d::Identity(), 0.0, config);
  ObjectView view;
  for (const auto& q : scan.points)
    if (q.instance == 1 || (m.pipe_stub_m > 0 && q.label == core::kLabelPipe))
      view.cloud.push_back(q);
  view.T_sensor_object = T_world_scanner.inverse() * lone.scene->objects.front().T_world_object;
  return view;
}

const std::vector<models::CatalogEntry>& ObjectViewRenderer::catalog() const {
  return impl_->catalog;
}
ViewMode ObjectViewRenderer::mode() const {
  return impl_->mode;
}
double ObjectViewRenderer::pipeStub() const {
  return impl_->pipe_stub_m;
}
const ScannerProfile& ObjectViewRenderer::profile() const {
  return impl_->profile;
}

}  // namespace pipescan::sim
