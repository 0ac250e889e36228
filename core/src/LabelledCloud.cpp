#include "pipescan/core/LabelledCloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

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
      bytes_per += type == "double" || type == "float64"                                        ? 8
                   : type == "short" || type == "ushort" || type == "int16" || type == "uint16" ? 2
                   : type == "char" || type == "uchar" || type == "int8" || type == "uint8"     ? 1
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
  const std::string header = pcl::PCDWriter().generateHeaderBinary(c, Eigen::Vector4f::Zero(),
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
  if (ec || size != plyLength(head)) {
    // PLYWriter keeps errno to itself: a folder with no space left says why.
    const auto space = std::filesystem::space(file.tempPath().parent_path(), ec);
    const std::string reason = !ec && space.available == 0 ? std::strerror(ENOSPC)
                                                           : std::string("the file came out short");
    throw std::runtime_error(str(path.string(), ": cannot write PLY (", reason, ")"));
  }
  file.commit();
}

namespace {

// Largest PCD we read: about 150 times a mission scan of the paper's device (~7 MB).
constexpr std::uintmax_t kMaxPcdBytes = std::uintmax_t(1) << 30;

// The points' bytes a PCD header declares (SIZE x COUNT summed, times POINTS or WIDTH x
// HEIGHT), against what the file can hold: binary, the bytes themselves; ASCII, at least 2
// characters per 4-byte field; LZF-compressed, at most ~100 times its size. Only these lines
// are read (PCL parses the header itself afterwards).
void checkDeclaredSize(const std::filesystem::path& path, std::uintmax_t file_bytes) {
  std::string head(std::size_t(1) << 16, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  std::istringstream lines(head);
  std::string line, data;
  std::uintmax_t point_step = 0, width = 1, height = 1, points = 0, offset = 0;
  std::vector<std::uintmax_t> sizes, counts;
  auto number = [&](std::istringstream& words) {
    long double v = -1;
    words >> v;
    if (!words || v < 0 || v > 1e15)
      throw InputError(str("the PCD header has a bad number in '", line.substr(0, 60), "'"),
                       path.string());
    return static_cast<std::uintmax_t>(v);
  };
  while (data.empty() && std::getline(lines, line)) {
    offset += line.size() + 1;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "SIZE" || key == "COUNT") {
      auto& list = key == "SIZE" ? sizes : counts;
      while (words >> std::ws && !words.eof()) list.push_back(number(words));
    } else if (key == "WIDTH") {
      width = number(words);
    } else if (key == "HEIGHT") {
      height = number(words);
    } else if (key == "POINTS") {
      points = number(words);
    } else if (key == "DATA") {
      words >> data;
    }
  }
  // PCL would refuse it too, but only after allocating what WIDTH and POINTS declare.
  if (data.empty()) throw InputError("not a PCD file (no DATA line in its first 64 kB)", path.string());
  for (std::size_t i = 0; i < sizes.size(); ++i)
    point_step +=
        sizes[i] * (i < counts.size() ? std::min<std::uintmax_t>(counts[i], 1u << 20) : 1);
  const long double declared =
      std::max(static_cast<long double>(points), static_cast<long double>(width) * height) *
      point_step;
  const std::uintmax_t body = file_bytes > offset ? file_bytes - offset : 0;
  const long double can_hold = data == "ascii"    ? 2.0L * body
                               : data == "binary" ? body
                                                  : 128.0L * body;
  if (declared > can_hold || declared > static_cast<long double>(kMaxPcdBytes))
    throw InputError(str("the header declares ", static_cast<double>(declared),
                         " bytes of points, more than the file's ", body, " can hold"),
                     path.string());
}

}  // namespace

LabelledCloud readPcd(const std::filesystem::path& path) {
  // A folder or a device would send PCL's header reader into an endless loop, and PCL
  // allocates what the header declares before it reads a point: both are checked first.
  const std::uintmax_t file_bytes = checkInputFile(path, kMaxPcdBytes);
  checkDeclaredSize(path, file_bytes);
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
