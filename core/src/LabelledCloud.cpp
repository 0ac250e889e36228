#include "pipescan/core/LabelledCloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cstring>
#include <stdexcept>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::core {
namespace {

struct Field {
  const char* name;
  std::uint8_t datatype;
  std::size_t offset;
};

const Field kFields[] = {
    {"x", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, x)},
    {"y", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, y)},
    {"z", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, z)},
    {"intensity", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, intensity)},
    {"label", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, label)},
    {"instance", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, instance)},
    {"line", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, line)},
    {"t", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, t)},
    {"gx", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gx)},
    {"gy", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gy)},
    {"gz", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gz)},
};

static_assert(sizeof(LabelledPoint) == 44, "LabelledPoint must be packed 4-byte fields");

pcl::PCLPointCloud2 toCloud2(const LabelledCloud& cloud) {
  pcl::PCLPointCloud2 c;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(cloud.size());
  c.is_bigendian = false;
  c.is_dense = true;
  c.point_step = sizeof(LabelledPoint);
  c.row_step = c.point_step * c.width;
  for (const Field& f : kFields) {
    pcl::PCLPointField field;
    field.name = f.name;
    field.offset = static_cast<std::uint32_t>(f.offset);
    field.datatype = f.datatype;
    field.count = 1;
    c.fields.push_back(field);
  }
  c.data.resize(cloud.size() * sizeof(LabelledPoint));
  if (!cloud.empty()) std::memcpy(c.data.data(), cloud.data(), c.data.size());
  return c;
}

}  // namespace

void writePcd(const LabelledCloud& cloud, const std::filesystem::path& path) {
  AtomicFile file(path);
  pcl::PCDWriter writer;
  if (writer.writeBinary(file.tempPath().string(), toCloud2(cloud)) != 0)
    throw std::runtime_error(str(path.string(), ": cannot write PCD"));
  file.commit();
}

void writePly(const LabelledCloud& cloud, const std::filesystem::path& path) {
  AtomicFile file(path);
  pcl::PLYWriter writer;
  if (writer.writeBinary(file.tempPath().string(), toCloud2(cloud)) != 0)
    throw std::runtime_error(str(path.string(), ": cannot write PLY"));
  file.commit();
}

LabelledCloud readPcd(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError("file not found", path.string());
  // PCL's reader prints its own lines for what InputError says below in one.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  pcl::PCLPointCloud2 c;
  pcl::PCDReader reader;
  // PCL 1.13's read() crashes on a file without a valid header: check the header first.
  {
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_index = 0;
    pcl::PCLPointCloud2 header;
    if (reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                          data_index) != 0 ||
        header.fields.empty())
      throw InputError("not a PCD file (no valid header)", path.string());
  }
  if (reader.read(path.string(), c) != 0 || c.data.size() < std::size_t(c.row_step) * c.height)
    throw InputError("not a readable PCD file", path.string());
  auto find = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : c.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  for (const char* required : {"x", "y", "z"})
    if (!find(required)) throw InputError(str("PCD has no field '", required, "'"), path.string());
  LabelledCloud cloud(static_cast<std::size_t>(c.width) * c.height);
  for (const Field& f : kFields) {
    const pcl::PCLPointField* src = find(f.name);
    if (!src) continue;
    const bool is_float = src->datatype == pcl::PCLPointField::FLOAT32;
    const bool is_uint = src->datatype == pcl::PCLPointField::UINT32;
    if (!(is_float && f.datatype == pcl::PCLPointField::FLOAT32) &&
        !(is_uint && f.datatype == pcl::PCLPointField::UINT32))
      throw InputError(str("PCD field '", f.name, "' has an unexpected type"), path.string());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      std::memcpy(reinterpret_cast<char*>(&cloud[i]) + f.offset,
                  c.data.data() + i * c.point_step + src->offset, 4);
  }
  return cloud;
}

}  // namespace pipescan::core
