#include "pipescan/core/LabelledCloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cstring>
#include <fstream>
#include <sstream>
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

// The length of a binary PLY file as its header declares it (0 if the header is not whole).
std::uintmax_t plyLength(const std::string& head) {
  const std::size_t end = head.find("end_header\n");
  if (end == std::string::npos) return 0;
  std::istringstream lines(head.substr(0, end));
  std::uintmax_t total = end + 11, count = 0, bytes_per = 0;
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word, type;
    words >> word >> type;
    if (word == "element") {
      total += count * bytes_per;
      words >> count;
      bytes_per = 0;
    } else if (word == "property") {
      bytes_per += type == "double" || type == "float64"                      ? 8
                   : type == "short" || type == "ushort" || type == "int16" ||
                           type == "uint16"                                    ? 2
                   : type == "char" || type == "uchar" || type == "int8" || type == "uint8" ? 1
                                                                                          : 4;
    }
  }
  return total + count * bytes_per;
}

}  // namespace

void writePcd(const LabelledCloud& cloud, const std::filesystem::path& path) {
  // PCL's header, then the points as PCL's writeBinary lays them (the blob as it is), written
  // by writeFileAtomic: writeBinary maps the file into memory, and a full disk then kills the
  // process with SIGBUS instead of returning an error.
  const pcl::PCLPointCloud2 c = toCloud2(cloud);
  const std::string header =
      pcl::PCDWriter().generateHeaderBinary(c, Eigen::Vector4f::Zero(),
                                            Eigen::Quaternionf::Identity()) +
      "DATA binary\n";
  writeFileAtomic(path, {header, std::string_view(reinterpret_cast<const char*>(c.data.data()),
                                                  c.data.size())});
}

void writePly(const LabelledCloud& cloud, const std::filesystem::path& path) {
  AtomicFile file(path);
  pcl::PLYWriter writer;
  if (writer.writeBinary(file.tempPath().string(), toCloud2(cloud)) != 0)
    throw std::runtime_error(str(path.string(), ": cannot write PLY"));
  // PLYWriter does not check its stream: a full disk leaves a short file and success. Its
  // header declares every element and property, so the file is whole when it is exactly as
  // long as the header says.
  std::string head(8192, '\0');
  {
    std::ifstream in(file.tempPath(), std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file.tempPath(), ec);
  if (ec || size != plyLength(head))
    throw std::runtime_error(str(path.string(), ": cannot write PLY (the file came out short: ",
                                 ec ? ec.message() : std::string("is the disk full?"), ")"));
  file.commit();
}

namespace {
// Largest PCD we read: 50 times a mission scan of the paper's device (~8 MB).
constexpr std::uintmax_t kMaxPcdBytes = std::uintmax_t(1) << 30;
}  // namespace

LabelledCloud readPcd(const std::filesystem::path& path) {
  // A folder or a device would send PCL's header reader into an endless loop.
  const std::uintmax_t file_bytes = checkInputFile(path, kMaxPcdBytes);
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
    // PCL allocates what the header declares before it reads a byte: bound it by what the file
    // can hold (binary: the bytes themselves; ASCII: at least 2 characters per 4-byte field;
    // LZF-compressed: LZF expands a run at most ~100 times).
    const std::uintmax_t declared = std::uintmax_t(header.width) * header.height *
                                    std::uintmax_t(header.point_step);
    const std::uintmax_t body = file_bytes > data_index ? file_bytes - data_index : 0;
    const std::uintmax_t can_hold = data_type == 0 ? 2 * body : data_type == 1 ? body : 128 * body;
    if (declared > can_hold || declared > kMaxPcdBytes)
      throw InputError(str("the header declares ", header.width, " x ", header.height,
                           " points of ", header.point_step, " bytes, more than the file holds"),
                       path.string());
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
