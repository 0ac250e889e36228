#include "pipescan/core/LabelledCloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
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

// The points' bytes a PCD header can make PCL allocate (SIZE x COUNT summed over the fields,
// times POINTS or WIDTH x HEIGHT), against what the file can hold: binary, its bytes; LZF-
// compressed, ~100 times them; anything else is read as ASCII, at least 2 characters per
// 4-byte field. PCL matches keys by prefix and reads on after odd lines, so the bound takes
// the largest value any such line of the first 64 kB gives (PCL parses the header itself).
void checkDeclaredSize(const std::filesystem::path& path, std::uintmax_t file_bytes) {
  std::string head(std::size_t(1) << 16, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  std::istringstream lines(head);
  std::string line, data;
  long double width = 0, height = 1, points = 0;
  std::size_t fields = 0;
  std::vector<long double> sizes, counts;
  auto numbers = [](std::istringstream& words) {
    std::vector<long double> out;
    std::string word;
    while (words >> word) {
      char* end = nullptr;
      const long double v = std::strtold(word.c_str(), &end);
      out.push_back(end != word.c_str() && std::isfinite(static_cast<double>(v)) && v > 0 ? v : 0);
    }
    return out;
  };
  auto largest = [](const std::vector<long double>& v) {
    return v.empty() ? 0.0L : *std::max_element(v.begin(), v.end());
  };
  bool any_data = false;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    auto is = [&](const char* prefix) { return key.rfind(prefix, 0) == 0; };
    if (is("FIELDS")) {
      std::size_t n = 0;
      for (std::string w; words >> w;) ++n;
      fields = std::max(fields, n);
    } else if (is("SIZE") || is("COUNT")) {
      auto& list = is("SIZE") ? sizes : counts;
      const auto v = numbers(words);
      if (v.size() > list.size()) list.resize(v.size(), 0);
      for (std::size_t i = 0; i < v.size(); ++i) list[i] = std::max(list[i], v[i]);
    } else if (is("WIDTH")) {
      width = std::max(width, largest(numbers(words)));
    } else if (is("HEIGHT")) {
      height = std::max(height, largest(numbers(words)));
    } else if (is("POINTS")) {
      points = std::max(points, largest(numbers(words)));
    } else if (is("DATA") && !any_data) {
      any_data = true;
      words >> data;
    }
  }
  // PCL refuses a header without DATA too, but only after allocating what it declares.
  if (!any_data)
    throw InputError("not a PCD file (no DATA line in its first 64 kB)", path.string());
  long double point_step = 0;
  for (std::size_t i = 0; i < std::max({fields, sizes.size(), counts.size()}); ++i)
    point_step += (i < sizes.size() && sizes[i] > 0 ? sizes[i] : 8.0L) *
                  (i < counts.size() && counts[i] > 0 ? counts[i] : 1.0L);
  const long double declared = std::max(points, width * height) * point_step;
  const long double can_hold = data == "binary"              ? file_bytes
                               : data == "binary_compressed" ? 128.0L * file_bytes
                                                             : 2.0L * file_bytes;
  if (declared > can_hold || declared > static_cast<long double>(kMaxPcdBytes))
    throw InputError(str("the header declares ", static_cast<double>(declared),
                         " bytes of points, more than the file's ", file_bytes, " can hold"),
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
    // PCL's reader throws on some malformed headers (std::out_of_range from a FIELDS line
    // longer than its SIZE line): what it says goes into the input error.
    try {
      if (reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                            data_index) != 0 ||
          header.fields.empty())
        throw InputError("not a PCD file (no valid header)", path.string());
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(str("not a PCD file (PCL: ", e.what(), ")"), path.string());
    }
  }
  try {
    if (reader.read(path.string(), c) != 0 || c.data.size() < std::size_t(c.row_step) * c.height)
      throw InputError("not a readable PCD file", path.string());
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(str("not a readable PCD file (PCL: ", e.what(), ")"), path.string());
  }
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
    // The header's SIZE line can make a field overrun its point or the data (a fuzz finding).
    if (std::uintmax_t(src->offset) + 4 > c.point_step ||
        (!cloud.empty() && std::uintmax_t(cloud.size() - 1) * c.point_step + src->offset + 4 >
                               c.data.size()))
      throw InputError(str("PCD field '", f.name, "' lies outside its points (check SIZE)"),
                       path.string());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      std::memcpy(reinterpret_cast<char*>(&cloud[i]) + f.offset,
                  c.data.data() + i * c.point_step + src->offset, 4);
  }
  return cloud;
}

}  // namespace pipescan::core
