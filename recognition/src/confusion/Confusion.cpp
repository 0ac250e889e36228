#include "pipescan/recognition/confusion/Confusion.hpp"

#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"

namespace pipescan::recognition {
namespace {

// Draws again for a test view that cannot be described, at most this often.
constexpr int kMaxAttempts = 20;

Eigen::Vector3d uniformDirection(core::Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
    if (v.norm() > 1e-9) return v.normalized();
  }
}

struct TestOutcome {
  std::vector<int> recognised;  // by requested type
  int redrawn = 0;
};

bool sameSettings(const DatabaseConfig& db, const PreprocessConfig& p, const DescriptorConfig& d) {
  const PreprocessConfig& a = db.preprocess;
  const DescriptorConfig& b = db.descriptors;
  return a.voxel_m == p.voxel_m && a.outlier_neighbours == p.outlier_neighbours &&
         a.outlier_sigma == p.outlier_sigma && a.normal_radius_m == p.normal_radius_m &&
         b.eps_angle_rad == d.eps_angle_rad && b.curvature_threshold == d.curvature_threshold &&
         b.cluster_tolerance_m == d.cluster_tolerance_m && b.normal_radius_m == d.normal_radius_m &&
         b.min_points == d.min_points && b.axis_ratio == d.axis_ratio &&
         b.min_axis_value == d.min_axis_value && b.refine_clusters == d.refine_clusters &&
         b.normalize_bins == d.normalize_bins;
}

}  // namespace

ConfusionConfig confusionDefaults(const ViewDatabase& db, double resolution_m) {
  ConfusionConfig c;
  c.preprocess = atResolution(db.config.preprocess, resolution_m);
  c.descriptors = atResolution(db.config.descriptors, db.config.preprocess.voxel_m, resolution_m);
  return c;
}

std::vector<std::vector<double>> ConfusionMatrix::percent() const {
  std::vector<std::vector<double>> out;
  for (const auto& row : counts) {
    double total = 0;
    for (int c : row) total += c;
    std::vector<double> p;
    for (int c : row) p.push_back(total > 0 ? 100.0 * c / total : 0.0);
    out.push_back(p);
  }
  return out;
}

double meanRecallPercent(const std::vector<std::vector<int>>& counts) {
  double sum = 0;
  int present = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    long total = 0;
    for (int c : counts[i]) total += c;
    if (total == 0) continue;  // a class never observed has no recall
    ++present;
    sum += 100.0 * counts[i][i] / static_cast<double>(total);
  }
  return present ? sum / present : 0.0;
}

double ConfusionMatrix::meanDiagonal() const {
  return meanRecallPercent(counts);
}

std::vector<std::vector<double>> ConfusionMatrix::observationModel() const {
  std::vector<std::vector<double>> out;
  for (const auto& row : counts) {
    double total = 0;
    for (int c : row) total += c + 1;
    std::vector<double> p;
    for (int c : row) p.push_back((c + 1) / total);
    out.push_back(p);
  }
  return out;
}

std::vector<ConfusionMatrix> computeConfusion(const ViewDatabase& db, const ViewRenderer& renderer,
                                              const std::vector<DescriptorType>& types,
                                              const ConfusionConfig& config,
                                              core::Progress& progress) {
  PIPESCAN_CHECK(!types.empty());
  for (DescriptorType t : types) requireDescriptor(db, t);
  PIPESCAN_CHECK(config.views_per_class >= 1);
  PIPESCAN_CHECK(config.min_distance_m > 0 && config.max_distance_m >= config.min_distance_m);
  const PreprocessConfig& preprocess = config.preprocess;
  const DescriptorConfig& descriptors = config.descriptors;
  const bool noisy = config.match_noise && config.noise_m > 0;
  const ViewDatabase described =
      noisy || !sameSettings(db.config, preprocess, descriptors)
          ? redescribe(db, preprocess, descriptors, noisy ? config.noise_m : 0.0, config.seed)
          : db;

  const std::size_t classes = db.config.classes.size();
  const std::size_t per_class = static_cast<std::size_t>(config.views_per_class);
  std::vector<TestOutcome> outcomes(classes * per_class);
  progress.reset("test views", outcomes.size());
  core::parallelFor(outcomes.size(), [&](std::size_t n) {
    const std::size_t c = n / per_class, i = n % per_class;
    const ObjectClass& object = db.config.classes[c];
    const std::string name = core::str(object.slug, " test view ", i);
    core::Rng rng(config.seed, (std::uint64_t{1} << 40) | (c << 24) | i);
    TestOutcome& out = outcomes[n];
    for (int attempt = 0;; ++attempt) {
      if (attempt == kMaxAttempts)
        throw core::InputError(core::str("no describable view in ", kMaxAttempts, " draws"), name);
      Eigen::Vector3d direction;
      bool near_database = true;
      while (near_database) {
        direction = uniformDirection(rng);
        near_database = false;
        for (const auto& v : db.views)
          if (v.class_id == object.id &&
              std::acos(std::clamp(direction.dot(v.direction), -1.0, 1.0)) <
                  config.min_angle_to_database_rad)
            near_database = true;
      }
      const double distance = rng.uniform(config.min_distance_m, config.max_distance_m);
      auto view = renderer.render(
          object.id, direction, distance,
          (std::uint64_t{1} << 40) | (c << 24) | (i << 5) | static_cast<std::uint64_t>(attempt));
      for (auto& p : view.points)
        p += (config.noise_m * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()))
                 .cast<float>();
      try {
        const PreparedCloud prepared = recognition::preprocess(view.points, preprocess, name);
        std::vector<int> recognised;
        for (DescriptorType t : types) {
          const Descriptors d = describe(prepared, t, descriptors, name);
          recognised.push_back(classify(d, described, t, {config.k}).class_id);
        }
        out.recognised = recognised;
        break;
      } catch (const core::InputError&) {
        ++out.redrawn;  // too few points left, or no descriptor: draw another viewpoint
      }
    }
    progress.advance();
  });

  std::vector<ConfusionMatrix> matrices;
  for (std::size_t t = 0; t < types.size(); ++t) {
    ConfusionMatrix m;
    m.descriptor = types[t];
    m.classes = db.config.classes;
    m.counts.assign(classes, std::vector<int>(classes, 0));
    m.noise_m = config.noise_m;
    m.resolution_m = config.preprocess.voxel_m;
    m.views_per_class = config.views_per_class;
    for (std::size_t n = 0; n < outcomes.size(); ++n) {
      const std::size_t row = n / per_class;
      std::size_t column = 0;
      while (db.config.classes[column].id != outcomes[n].recognised[t]) ++column;
      ++m.counts[row][column];
      if (t == 0) m.redrawn += outcomes[n].redrawn;
    }
    if (t > 0) m.redrawn = matrices.front().redrawn;
    matrices.push_back(m);
  }
  return matrices;
}

}  // namespace pipescan::recognition
