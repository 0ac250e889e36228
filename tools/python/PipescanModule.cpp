// `import pipescan`: the simulator and the recognition stack from Python. Clouds are
// numpy structured arrays with the PCD's fields, handed over without copies (the array owns
// the C++ vector); long calls release the GIL; core::InputError becomes pipescan.InputError
// (a ValueError) with the same one-line message the command prints.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "pipescan/core/Connectivity.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/core/Version.hpp"
#include "pipescan/experiment/ClosedLoopExperiment.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"
#include "pipescan/recognition/database/Classifier.hpp"
#include "pipescan/recognition/database/Preprocess.hpp"
#include "pipescan/recognition/scan/ScanPipeline.hpp"
#include "pipescan/recognition/tracking/Ijcbb.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scanner/ScanOutput.hpp"
#include "pipescan/sim/scanner/SingleScan.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace pipescan;

namespace {

using CloudArray = py::array_t<core::LabelledPoint, py::array::c_style>;

// The vector moves into the array's owner: no copy of the points.
CloudArray toArray(core::LabelledCloud&& cloud) {
  auto* owned = new core::LabelledCloud(std::move(cloud));
  py::capsule owner(owned, [](void* p) { delete static_cast<core::LabelledCloud*>(p); });
  return CloudArray(static_cast<py::ssize_t>(owned->size()), owned->data(), owner);
}

core::LabelledCloud fromArray(const CloudArray& array) {
  if (array.ndim() != 1) throw core::InputError("a cloud is a one-dimensional structured array");
  const auto* p = array.data();
  return core::LabelledCloud(p, p + array.size());
}

// A scene and its Embree assembly (built once, on the first scan).
struct PyScene {
  std::shared_ptr<sim::Scene> scene;
  fs::path models;
  std::shared_ptr<sim::RayScene> rays;
  const sim::RayScene& assembled() {
    if (!rays) rays = std::make_shared<sim::RayScene>(*scene);
    return *rays;
  }
};

fs::path modelsOr(const std::optional<fs::path>& models) {
  return models ? *models : core::dataDir() / "models";
}

sim::ScannerProfile profileOr(const std::optional<fs::path>& file) {
  return sim::loadProfileOrBuiltin(file ? *file : fs::path());
}

recognition::DescriptorType descriptorOf(const std::string& name) {
  const auto t = recognition::parseDescriptor(name);
  if (!t) throw core::InputError("descriptor: '" + name + "' is not cvfh, ourcvfh, vfh or esf");
  return *t;
}

Eigen::Vector3d vec3(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) throw core::InputError(core::str(what, ": expected 3 numbers"));
  return {v[0], v[1], v[2]};
}

std::vector<Eigen::Vector3d> rows3(const Eigen::MatrixXd& m, const char* what) {
  if (m.cols() != 3 && m.size() > 0)
    throw core::InputError(core::str(what, ": expected an N x 3 array"));
  std::vector<Eigen::Vector3d> out;
  for (Eigen::Index i = 0; i < m.rows(); ++i) out.emplace_back(m(i, 0), m(i, 1), m(i, 2));
  return out;
}

py::dict classificationDict(const recognition::Classification& c) {
  py::list ranking;
  for (const auto& r : c.ranking) ranking.append(py::make_tuple(r.class_id, r.distance));
  py::dict d;
  d["class_id"] = c.class_id;
  d["distance"] = c.distance;
  d["view"] = c.view;
  d["ranking"] = ranking;
  return d;
}

std::shared_ptr<recognition::ViewDatabase> loadDb(const fs::path& dir) {
  return std::make_shared<recognition::ViewDatabase>(recognition::loadDatabase(dir));
}

// A Python function as a crop classifier: called from the pipeline's worker threads, each call
// under the GIL; what it raises or returns wrongly becomes a ClassifierError naming the crop.
recognition::CropClassifier pythonClassifier(const std::string& name, py::function fn) {
  auto function = std::make_shared<py::function>(std::move(fn));  // released with the GIL held
  return {name,
          [function, name](const recognition::Points& crop, const std::string& crop_id) {
            py::gil_scoped_acquire gil;
            try {
              py::array_t<float> points({crop.size(), std::size_t{3}});
              auto p = points.mutable_unchecked<2>();
              for (std::size_t i = 0; i < crop.size(); ++i)
                for (int k = 0; k < 3; ++k) p(i, k) = crop[i][k];
              return (*function)(points).cast<std::vector<double>>();
            } catch (py::error_already_set& e) {
              throw recognition::ClassifierError(core::str(
                  "classifier '", name, "' raised on ", crop_id, ": ", core::printable(e.what())));
            } catch (const py::cast_error&) {
              throw recognition::ClassifierError(
                  core::str("classifier '", name, "' on ", crop_id,
                            ": returned something that is not a sequence of numbers"));
            }
          },
          {}};
}

}  // namespace

PYBIND11_MODULE(_pipescan, m) {
  m.doc() = "pipescan: synthetic laser scans of subsea pipe structures and their recognition";
  m.attr("__version__") = core::version();
  core::quietPclConsole();
  PYBIND11_NUMPY_DTYPE(core::LabelledPoint, x, y, z, intensity, label, instance, line, t, gx, gy,
                       gz);
  static py::exception<core::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const core::InputError& e) {
      input_error(e.what());
    }
  });
  m.attr("point_dtype") = py::dtype::of<core::LabelledPoint>();
  m.def("_data_dir", [] { return core::dataDir().string(); });

  py::class_<PyScene>(m, "Scene", "A pipe structure in a tank (scenes/README.md)")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->name; })
      .def_property_readonly("file", [](const PyScene& s) { return s.scene->file; })
      .def_property_readonly("objects",
                             [](const PyScene& s) {
                               py::list out;
                               for (const auto& o : s.scene->objects) {
                                 py::dict d;
                                 d["id"] = o.id;
                                 d["instance"] = o.instance;
                                 d["class_id"] = o.model ? o.model->class_id : 0;
                                 d["model"] = o.source;
                                 d["T_world_object"] = o.T_world_object.matrix();
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("bounds", [](const PyScene& s) {
        const auto b = s.scene->structureBounds();
        return py::make_tuple(Eigen::Vector3d(b.min()), Eigen::Vector3d(b.max()));
      });

  m.def(
      "load_scene",
      [](const fs::path& file, std::optional<fs::path> models) {
        PyScene s{std::make_shared<sim::Scene>(sim::loadScene(file, modelsOr(models))),
                  modelsOr(models), nullptr};
        return s;
      },
      py::arg("file"), py::arg("models") = py::none(), "Loads and validates a scene YAML");
  m.def(
      "random_scene_yaml",
      [](std::uint64_t seed, int objects, std::optional<fs::path> models) {
        sim::RandomSceneConfig config;
        config.objects = objects;
        return sim::randomSceneYaml(seed, config, modelsOr(models));
      },
      py::arg("seed"), py::arg("objects") = 10, py::arg("models") = py::none(),
      "`pipescan scene random`'s YAML text");

  m.def(
      "scan",
      [](PyScene& scene, std::optional<std::vector<double>> from,
         std::optional<std::vector<double>> look_at, std::optional<std::vector<double>> velocity,
         double yaw_rate_deg_s, std::optional<fs::path> profile, double noise_scale,
         const std::string& reconstruction, const std::string& deskew, std::uint64_t seed) {
        sim::SingleScanRequest request;
        if (from) request.from_m = vec3(*from, "from_");
        if (look_at) request.look_at_m = vec3(*look_at, "look_at");
        if (velocity) request.velocity_mps = vec3(*velocity, "velocity");
        request.yaw_rate_rad_s = yaw_rate_deg_s * M_PI / 180.0;
        request.config.noise_scale = noise_scale;
        request.config.reconstruction = sim::parseReconstruction(reconstruction);
        if (deskew == "navigation")
          throw core::InputError("deskew: a single scan has no navigation (none or truth)");
        request.config.deskew = sim::parseDeskew(deskew);
        request.config.seed = seed;
        const sim::ScannerProfile p = profileOr(profile);
        sim::singleScanPose(*scene.scene, request);
        sim::Scan result;
        {
          py::gil_scoped_release release;
          const sim::RayScene& rays = scene.assembled();
          const sim::Scanner scanner(p, scene.scene->water, request.config.reconstruction);
          result = sim::singleScan(*scene.scene, rays, scanner, request);
        }
        py::dict info;
        info["T_world_scanner_true"] = result.T_world_scanner_true.matrix();
        info["T_world_scanner_assumed"] = result.T_world_scanner_assumed.matrix();
        info["laser_rays"] = result.laser_rays;
        return py::make_tuple(toArray(std::move(result.points)), info);
      },
      py::arg("scene"), py::arg("from_") = py::none(), py::arg("look_at") = py::none(),
      py::arg("velocity") = py::none(), py::arg("yaw_rate_deg_s") = 0.0,
      py::arg("profile") = py::none(), py::arg("noise_scale") = 1.0,
      py::arg("reconstruction") = "exact", py::arg("deskew") = "none", py::arg("seed") = 1,
      "One scan, as `pipescan scan`: (cloud, info) with the cloud in the scanner frame");

  m.def(
      "read_pcd",
      [](const fs::path& file) {
        core::LabelledCloud cloud;
        {
          py::gil_scoped_release release;
          cloud = core::readPcd(file);
        }
        return toArray(std::move(cloud));
      },
      py::arg("file"), "A PCD as a structured array (missing fields are 0)");
  m.def(
      "_write_pcd",
      [](const fs::path& file, const CloudArray& cloud) {
        const core::LabelledCloud c = fromArray(cloud);
        py::gil_scoped_release release;
        core::writePcd(c, file);
      },
      py::arg("file"), py::arg("cloud"));

  m.def(
      "run_mission",
      [](PyScene& scene, const fs::path& trajectory, const fs::path& out, std::uint64_t seed,
         int scans, double noise_scale, const std::string& deskew,
         std::optional<fs::path> profile) {
        const sim::MissionSpec spec = sim::loadMission(trajectory);
        const sim::ScannerProfile p = profileOr(profile);
        sim::MissionConfig config;
        config.seed = seed;
        config.max_scans = scans;
        config.noise_scale = noise_scale;
        config.deskew = sim::parseDeskew(deskew);
        config.models_dir = scene.models;
        config.profile_file = profile ? profile->string() : "";
        sim::MissionSummary s;
        {
          py::gil_scoped_release release;
          s = sim::runMission(*scene.scene, spec, p, out, config);
        }
        py::dict d;
        d["scans"] = s.scans;
        d["resumed"] = s.resumed;
        d["points"] = s.points;
        d["jumps"] = s.jumps;
        return d;
      },
      py::arg("scene"), py::arg("trajectory"), py::arg("out"), py::arg("seed") = 1,
      py::arg("scans") = -1, py::arg("noise_scale") = 1.0, py::arg("deskew") = "none",
      py::arg("profile") = py::none(),
      "`pipescan mission`: scans along a trajectory into a folder (resumable)");
  m.def(
      "_mission_scans",
      [](const fs::path& dir) {
        py::list out;
        for (const auto& s : core::readMissionScans(dir))
          out.append(py::make_tuple(s.index, s.stem, s.cloud, s.sidecar));
        return out;
      },
      py::arg("dir"));

  py::class_<recognition::ViewDatabase, std::shared_ptr<recognition::ViewDatabase>>(
      m, "Database", "A view database (`pipescan views`)")
      .def_property_readonly("dir", [](const recognition::ViewDatabase& d) { return d.dir; })
      .def_property_readonly("views",
                             [](const recognition::ViewDatabase& d) { return d.views.size(); })
      .def_property_readonly("classes", [](const recognition::ViewDatabase& d) {
        py::list out;
        for (const auto& c : d.config.classes) out.append(py::make_tuple(c.id, c.name));
        return out;
      });
  m.def("load_database", &loadDb, py::arg("dir"));
  m.def(
      "build_database",
      [](const fs::path& out, const std::string& mode, int level, bool crops, std::uint64_t seed,
         std::optional<fs::path> profile, std::optional<fs::path> models,
         const std::vector<double>& distances) {
        experiment::ViewDatabaseOptions o;
        o.distances_m = distances;
        o.models = modelsOr(models);
        o.mode = mode;
        o.level = level;
        o.crops = crops;
        o.seed = seed;
        experiment::validateViewDatabaseOptions(o);  // raises before the GIL is released
        const sim::ScannerProfile p = profileOr(profile);
        py::gil_scoped_release release;
        return std::make_shared<recognition::ViewDatabase>(
            experiment::buildViewDatabase(o, p, out, core::Progress::silent()));
      },
      py::arg("out"), py::arg("mode") = "ideal", py::arg("level") = 1, py::arg("crops") = false,
      py::arg("seed") = 1, py::arg("profile") = py::none(), py::arg("models") = py::none(),
      py::arg("distances") = std::vector<double>{2.75},
      "`pipescan views`: builds (or resumes) a view database");

  m.def(
      "describe",
      [](const CloudArray& cloud, const recognition::ViewDatabase& db,
         const std::string& descriptor) {
        const auto type = descriptorOf(descriptor);
        const recognition::Points points = recognition::cloudPoints(fromArray(cloud));
        recognition::Descriptors d;
        {
          py::gil_scoped_release release;
          d = recognition::describe(recognition::preprocess(points, db.config.preprocess), type,
                                    db.config.descriptors);
        }
        py::list out;
        for (const auto& h : d) out.append(py::array_t<float>(h.size(), h.data()));
        return out;
      },
      py::arg("cloud"), py::arg("db"), py::arg("descriptor") = "ourcvfh",
      "A view's histograms with the database's own settings (sensor frame)");
  m.def(
      "classify",
      [](const CloudArray& cloud, const recognition::ViewDatabase& db,
         const std::string& descriptor, int k) {
        const auto type = descriptorOf(descriptor);
        const recognition::Points points = recognition::cloudPoints(fromArray(cloud));
        recognition::Classification c;
        {
          py::gil_scoped_release release;
          const auto d = recognition::describe(
              recognition::preprocess(points, db.config.preprocess), type, db.config.descriptors);
          c = recognition::classify(d, db, type, {k});
        }
        return classificationDict(c);
      },
      py::arg("cloud"), py::arg("db"), py::arg("descriptor") = "ourcvfh", py::arg("k") = 1,
      "The class of a view: its nearest database view's (or the k nearest's vote)");
  m.def(
      "recognize",
      [](const CloudArray& cloud, const recognition::ViewDatabase& db,
         const std::vector<std::string>& descriptors) {
        recognition::PipelineConfig config;
        config.descriptors.clear();
        for (const auto& d : descriptors) config.descriptors.push_back(descriptorOf(d));
        const recognition::Points points = recognition::cloudPoints(fromArray(cloud));
        recognition::ScanRecognition r;
        {
          py::gil_scoped_release release;
          r = recognition::recognizeScan(points, db, config, "cloud");
        }
        py::list pipes;
        for (const auto& p : r.pipes.pipes) {
          py::dict d;
          d["point"] = Eigen::Vector3d(p.point.cast<double>());
          d["direction"] = Eigen::Vector3d(p.direction.cast<double>());
          d["radius"] = p.radius;
          d["ends"] = py::make_tuple(Eigen::Vector3d(p.ends[0].cast<double>()),
                                     Eigen::Vector3d(p.ends[1].cast<double>()));
          d["inliers"] = py::array_t<std::size_t>(p.inliers.size(), p.inliers.data());
          pipes.append(d);
        }
        py::list objects;
        for (const auto& o : r.objects) {
          py::dict d;
          d["position"] = Eigen::Vector3d(o.candidate.position.cast<double>());
          d["group"] = core::connectivityName(o.candidate.group);
          d["pipes"] = o.candidate.pipes;
          d["crop"] = py::array_t<std::size_t>(o.candidate.crop.size(), o.candidate.crop.data());
          d["prepared_points"] = o.prepared_points;
          py::dict classes;
          for (std::size_t k = 0; k < config.descriptors.size(); ++k)
            if (k < o.classes.size() && o.classes[k])
              classes[recognition::descriptorName(config.descriptors[k])] =
                  classificationDict(*o.classes[k]);
          d["classes"] = classes;
          objects.append(d);
        }
        py::dict out;
        out["planes"] = r.planes.planes.size();
        out["pipes"] = pipes;
        out["objects"] = objects;
        return out;
      },
      py::arg("cloud"), py::arg("db"),
      py::arg("descriptors") = std::vector<std::string>{"cvfh", "ourcvfh"},
      "The scan pipeline (planes, pipes, semantic segmentation, every crop classified)");

  m.def(
      "ijcbb",
      [](const Eigen::MatrixXd& E, const Eigen::MatrixXd& F, const Eigen::Matrix4d& predicted,
         double distance_tolerance_m, double max_rotation_deg, double max_offset_m) {
        recognition::IjcbbConfig config;
        config.distance_tolerance_m = distance_tolerance_m;
        config.max_rotation_rad = max_rotation_deg * M_PI / 180.0;
        config.max_offset_m = max_offset_m;
        Eigen::Isometry3d T(predicted);
        const auto e = rows3(E, "E"), f = rows3(F, "F");
        recognition::IjcbbResult r;
        {
          py::gil_scoped_release release;
          r = recognition::ijcbb(e, f, T, config);
        }
        py::dict d;
        d["pairing"] = r.pairing;
        d["pairs"] = r.pairs;
        d["T_features_measurements"] = r.T_features_measurements.matrix();
        d["rotation_solved"] = r.rotation_solved;
        d["nodes"] = r.nodes;
        return d;
      },
      py::arg("E"), py::arg("F"), py::arg("predicted") = Eigen::Matrix4d::Identity(),
      py::arg("distance_tolerance_m") = 0.10, py::arg("max_rotation_deg") = 15.0,
      py::arg("max_offset_m") = 1.5,
      "IJCBB (§3.1): pairs objects E (N x 3, measurement frame) with F (M x 3)");

  m.def(
      "closed_loop",
      [](const fs::path& out, std::optional<fs::path> scene, std::optional<fs::path> trajectory,
         const std::string& setup, const std::string& descriptor, const std::string& association,
         std::uint64_t seed, int scans, int calibration_structures, int calibration_scans,
         std::optional<fs::path> db, std::optional<fs::path> confusion, double noise_scale,
         std::optional<fs::path> profile, std::optional<fs::path> models, int threads,
         std::optional<fs::path> mission, std::optional<fs::path> calibration,
         std::optional<py::dict> classifiers) {
        experiment::ClosedLoopExperiment e;
        e.out = out;
        e.mission = mission.value_or(fs::path());
        e.calibration = calibration.value_or(fs::path());
        if (classifiers)
          for (const auto& [name, fn] : *classifiers) {
            if (!py::isinstance<py::function>(fn))
              throw py::type_error("classifiers: '" + py::str(name).cast<std::string>() +
                                   "' is not a function");
            e.classifiers.push_back(
                pythonClassifier(py::str(name).cast<std::string>(), fn.cast<py::function>()));
          }
        e.scene = scene.value_or(fs::path());
        e.trajectory = trajectory.value_or(fs::path());
        e.setup = setup;
        e.descriptor = descriptor;
        e.association = association;
        e.seed = seed;
        e.max_scans = scans;
        e.improved.calibration_structures = calibration_structures;
        e.improved.calibration_scans = calibration_scans;
        e.db = db.value_or(fs::path());
        e.confusion = confusion.value_or(fs::path());
        e.scanner.noise_scale = noise_scale;
        e.scanner.profile = profile.value_or(fs::path());
        e.models = modelsOr(models);
        e.threads = threads;
        experiment::validateExperiment(e);  // before the GIL is released: errors raise here
        {
          py::gil_scoped_release release;
          (void)experiment::runClosedLoopExperiment(e, core::Progress::silent());
        }
        return (out / "metrics.json").string();
      },
      py::arg("out"), py::arg("scene") = py::none(), py::arg("trajectory") = py::none(),
      py::arg("setup") = "improved", py::arg("descriptor") = "all", py::arg("association") = "slam",
      py::arg("seed") = 1, py::arg("scans") = -1, py::arg("calibration_structures") = 5,
      py::arg("calibration_scans") = 30, py::arg("db") = py::none(),
      py::arg("confusion") = py::none(), py::arg("noise_scale") = 1.0,
      py::arg("profile") = py::none(), py::arg("models") = py::none(), py::arg("threads") = 0,
      py::arg("mission") = py::none(), py::arg("calibration") = py::none(),
      py::arg("classifiers") = py::none(),
      "`pipescan closed-loop`: simulate (or take, `mission`) a mission, recognise, track, "
      "estimate and score it into `out` (resumable); returns the path of its metrics.json. "
      "`classifiers`: {name: fn}, fn(points N x 3 float32, scanner frame) -> six scores for "
      "class ids 1..6, run on every crop beside the descriptors and calibrated like them");
}
